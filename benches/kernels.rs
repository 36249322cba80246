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
        tiles(c, &format!("N=400 {label}"), &backends, (&problem).into());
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
        tiles(c, &format!("ellipsoid N=400 {label}"), &backends, ModelRef::Space(&problem));
    }
}

/// One tile from the middle of M3 and of D3 (where rows are long) per backend, `words` words
/// each, in group `name`.
fn tiles(c: &mut Criterion, name: &str, backends: &[(&str, &dyn Backend, u64)], model: ModelRef) {
    let mut group = c.benchmark_group(name);
    group.sample_size(10);
    for &(backend_name, backend, words) in backends {
        let filler = backend.prepare(model).unwrap();
        for id in [MapId::m(3), MapId::d(3)] {
            let mut out = vec![0u32; words as usize];
            let first = id.word_count(model.n()).unwrap() / 2;
            group.throughput(Throughput::Elements(words * 32));
            group.bench_function(format!("{backend_name} {id}"), |b| {
                b.iter(|| {
                    out.fill(0);
                    filler.fill(id, first, &mut out).unwrap();
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_maps, bench_solid_maps);
criterion_main!(benches);
