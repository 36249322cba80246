//! The CPU and GPU backends on solids write the reference's bits, on random and adversarial inputs:
//! analytic solids, the bundled mesh, a box-like superquadric (flat faces: coplanar contacts and
//! repeated normals), antipodal pairs, every adhesion model, external wrenches and K up to 4.

use gaitmap::backend::{Backend, Cpu, Reference};
use gaitmap::index::MapId;
use gaitmap::model::mesh::Mesh;
use gaitmap::model::solid::{SolidContact, SolidParams, SolidProblem, SolidSet, Vec3};
use gaitmap::model::solid_shape::SolidShape;
use gaitmap::model::{AdhesionModel, ModelRef};

fn words(backend: &dyn Backend, problem: &SolidProblem, id: MapId) -> Vec<u32> {
    let filler = backend.prepare(ModelRef::Space(problem)).unwrap();
    let mut out = vec![0u32; id.word_count(problem.records.len()).unwrap() as usize];
    filler.fill(id, 0, &mut out).unwrap();
    out
}

fn same_bits(backend: &dyn Backend, name: &str, set: &SolidSet, params: SolidParams, fingers: usize) -> u64 {
    let origin = set.frame(None).unwrap().0;
    let problem = SolidProblem::new(&set.contacts, params, origin);
    let mut members = 0;
    for id in MapId::all_for(fingers) {
        let (a, b) = (words(&Reference, &problem, id), words(backend, &problem, id));
        let differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
        assert_eq!(differ, 0, "{} on {name} {params:?} {id}: {differ} words differ", backend.name());
        members += a.iter().map(|w| w.count_ones() as u64).sum::<u64>();
    }
    members
}

/// Antipodal pairs on a sphere of radius 5 with their normals, plus a few other points.
fn antipodal() -> SolidSet {
    let mut contacts = Vec::new();
    for u in
        [Vec3::x(), Vec3::y(), Vec3::z(), Vec3::new(1.0, 1.0, 0.0).normalize(), Vec3::new(0.0, 1.0, -1.0).normalize()]
    {
        for s in [1.0, -1.0] {
            contacts.push(SolidContact { p: u * (5.0 * s), normal: u * s, reachable: true });
        }
    }
    contacts.push(SolidContact { p: Vec3::new(3.0, 4.0, 0.0), normal: Vec3::new(0.6, 0.8, 0.0), reachable: false });
    SolidSet { contacts, centroid: Some(Vec3::zeros()) }
}

#[test]
fn cpu_matches_the_reference_on_solids() {
    every_case(&Cpu::new());
}

#[test]
fn gpu_matches_the_reference_on_solids() {
    if let Some(gpu) = crate::parity::gpu() {
        every_case(&gpu);
    }
}

/// Six solids, four parameter sets each, every map of K = 3 or 4.
fn every_case(backend: &dyn Backend) {
    let mut rng = fastrand::Rng::with_seed(10);
    let shapes: Vec<(&str, SolidSet, usize)> = vec![
        ("sphere", SolidShape::parse("sphere:10").unwrap().sample(18, 1.0).unwrap(), 4),
        ("ellipsoid", SolidShape::parse("ellipsoid:10,6,4").unwrap().sample(24, 1.0).unwrap(), 3),
        ("box", SolidShape::parse("superquadric:8,6,5,0.1,0.1").unwrap().sample(24, 0.5).unwrap(), 3),
        ("pinched", SolidShape::parse("superquadric:8,8,6,2.5,2.5").unwrap().sample(22, 0.5).unwrap(), 3),
        (
            "peanut",
            Mesh::read(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/peanut.obj")))
                .unwrap()
                .sample(22, 3.0)
                .unwrap(),
            3,
        ),
        ("antipodal", antipodal(), 4),
    ];
    let mut total = 0;
    for (name, set, fingers) in &shapes {
        for round in 0..4 {
            let params = SolidParams {
                mu: [0.1, 0.4, 0.8, 1.5][round] * (0.5 + rng.f64()),
                pull_off: if round % 2 == 1 { 0.3 + 2.0 * rng.f64() } else { 0.0 },
                adhesion_model: if round == 3 { AdhesionModel::Eq7 } else { AdhesionModel::Exact },
                wext: if round >= 2 { std::array::from_fn(|_| rng.f64() - 0.5) } else { [0.0; 6] },
                radius: 0.5,
                edges: [4, 8, 6, 12][round],
                torsion: [0.0, 0.5, 0.0, 0.2][round],
            };
            total += same_bits(backend, name, set, params, *fingers);
        }
    }
    assert!(total > 50_000, "the cases have members: {total}");
}

/// The GPU decides a good share of the feasible non-members itself (at least a third), by its
/// own certificates, dry (hull tests) and under
/// an external wrench (cone tests): a kernel that left everything to the CPU would pass the
/// parity test too.
#[test]
fn gpu_separates_most_non_members_itself() {
    let Some(gpu) = crate::parity::gpu() else { return };
    let set = SolidShape::parse("ellipsoid:10,7,5").unwrap().sample(40, 1.0).unwrap();
    let origin = set.frame(None).unwrap().0;
    for wext in [[0.0; 6], [0.3, -0.2, 0.5, 0.0, 0.1, 0.0]] {
        let params = SolidParams {
            mu: 0.5,
            pull_off: 0.0,
            adhesion_model: AdhesionModel::Exact,
            wext,
            radius: 1.0,
            edges: 8,
            torsion: 0.0,
        };
        let problem = SolidProblem::new(&set.contacts, params, origin);
        let id = MapId::m(3);
        let filler = gpu.prepare(ModelRef::Space(&problem)).unwrap();
        let mut out = vec![0u32; id.word_count(40).unwrap() as usize];
        filler.fill(id, 0, &mut out).unwrap();
        let members: u64 = out.iter().map(|w| w.count_ones() as u64).sum();
        let unsure = filler.report().unwrap()["unsure"].as_u64().unwrap();
        // Feasible tuples only: the GPU's "no" to an infeasible one is no certificate.
        let bn = gaitmap::index::Binomials::new(40);
        let mut t = [0u32; 3];
        let feasible = (0..id.bit_count(40).unwrap())
            .filter(|&bit| {
                bn.unrank(bit, 3, &mut t);
                problem.feasible(&t)
            })
            .count() as u64;
        let separated = feasible - unsure;
        assert!(
            3 * separated >= feasible - members && unsure >= members,
            "w_ext {wext:?}: {unsure} of {feasible} feasible tuples left to the CPU ({members} members)"
        );
    }
}
