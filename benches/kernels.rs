//! Criterion benches of the map kernels: one tile of M3 and D3 per backend, on the bundled part.
//! Run with `cargo bench`; `gaitmap bench` gives whole-map figures.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gaitmap::backend::{Backend, Cpu, Reference};
use gaitmap::index::MapId;
use gaitmap::model::{shape::Shape, AdhesionModel, Params, Problem};

fn bench_maps(c: &mut Criterion) {
    let contacts = Shape::parse("data/part.csv").unwrap().sample(400, 7.0).unwrap();
    let backends: [(&str, &dyn Backend, u64); 2] = [("cpu", &Cpu::new(), 1 << 16), ("reference", &Reference, 1 << 8)];
    for (label, pull_off) in [("no adhesion", 0.0), ("adhesion", 1.5)] {
        let params = Params { mu: 0.3, pull_off, adhesion_model: AdhesionModel::Exact, wext: [0.0; 3], radius: 7.0 };
        let problem = Problem::new(&contacts, params);
        let mut group = c.benchmark_group(format!("N=400 {label}"));
        group.sample_size(10);
        for (name, backend, words) in backends {
            let filler = backend.prepare((&problem).into()).unwrap();
            for id in [MapId::m(3), MapId::d(3)] {
                let mut out = vec![0u32; words as usize];
                // A tile from the middle of the map, where rows are long.
                let first = id.word_count(400).unwrap() / 2;
                group.throughput(Throughput::Elements(words * 32));
                group.bench_function(format!("{name} {id}"), |b| {
                    b.iter(|| {
                        out.fill(0);
                        filler.fill(id, first, &mut out).unwrap();
                    })
                });
            }
        }
        group.finish();
    }
}

criterion_group!(benches, bench_maps);
criterion_main!(benches);
