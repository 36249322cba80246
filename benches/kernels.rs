//! Criterion benches of the map kernels: one tile of M3 and D3 per backend, on the bundled part
//! and on a sampled ellipsoid (SPEC §5). Run with `cargo bench`; `gaitmap bench` gives whole-map
//! figures.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gaitmap::backend::{Backend, Cpu, Reference};
use gaitmap::index::MapId;
use gaitmap::model::solid::{SolidParams, SolidProblem};
use gaitmap::model::solid_shape::SolidShape;
use gaitmap::model::{shape::Shape, AdhesionModel, ModelRef, Params, Problem};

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

/// The same on a solid: an ellipsoid of N = 400 contacts, m = 8 pyramid edges.
fn bench_solid_maps(c: &mut Criterion) {
    let set = SolidShape::parse("ellipsoid:10,7,5").unwrap().sample(400, 1.0).unwrap();
    let origin = set.frame(None).unwrap().0;
    let backends: [(&str, &dyn Backend, u64); 2] = [("cpu", &Cpu::new(), 1 << 10), ("reference", &Reference, 1 << 6)];
    for (label, pull_off) in [("no adhesion", 0.0), ("adhesion", 1.5)] {
        let params = SolidParams {
            mu: 0.5,
            pull_off,
            adhesion_model: AdhesionModel::Exact,
            wext: [0.0; 6],
            radius: 1.0,
            edges: 8,
            torsion: 0.0,
        };
        let problem = SolidProblem::new(&set.contacts, params, origin);
        let mut group = c.benchmark_group(format!("ellipsoid N=400 {label}"));
        group.sample_size(10);
        for (name, backend, words) in backends {
            let filler = backend.prepare(ModelRef::Space(&problem)).unwrap();
            for id in [MapId::m(3), MapId::d(3)] {
                let mut out = vec![0u32; words as usize];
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

criterion_group!(benches, bench_maps, bench_solid_maps);
criterion_main!(benches);
