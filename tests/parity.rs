//! One test body, every backend: each backend's words must equal the reference's, bit for bit,
//! on random parts and on adversarial inputs.

use crate::common::{all_maps, all_maps_with, random_params, random_part};
use gaitmap::backend::Backend;
use gaitmap::model::{shape::Shape, AdhesionModel, Contact, ContactSet, Params, Problem, Vec2};

/// Compare `backend` with the reference on one problem; returns the number of bits compared.
pub(crate) fn check(backend: &dyn Backend, contacts: &ContactSet, params: Params, fingers: usize, what: &str) -> u64 {
    let problem = Problem::new(contacts, params);
    let want = all_maps(&problem, fingers);
    let got = all_maps_with(backend, &problem, fingers);
    for (id, words) in &want {
        let g = &got[id];
        if g != words {
            let i = g.iter().zip(words).position(|(a, b)| a != b).unwrap();
            panic!(
                "{}: {what}: {id} differs at word {i}: {:#034b} vs reference {:#034b} ({params:?})",
                backend.name(),
                g[i],
                words[i]
            );
        }
    }
    want.keys().map(|id| id.bit_count(contacts.len()).unwrap()).sum()
}

fn params(mu: f64, pull_off: f64, wext: [f64; 3], radius: f64) -> Params {
    Params { mu, pull_off, adhesion_model: AdhesionModel::Exact, wext, radius }
}

fn scaled(set: &ContactSet, k: f64) -> ContactSet {
    let contacts = set.contacts.iter().map(|c| Contact { p: c.p * k, s: c.s * k, ..*c }).collect();
    ContactSet { contacts, perimeter: set.perimeter * k }
}

/// Random parts, random parameters, both adhesion models, with and without w_ext, k = 2..4.
pub(crate) fn random_inputs(backend: &dyn Backend) {
    let mut rng = fastrand::Rng::with_seed(99);
    let mut bits = 0;
    for case in 0..40 {
        let n = 20 + rng.usize(..50);
        let r = 2.0 + 5.0 * rng.f64();
        let contacts = random_part(&mut rng, n, r);
        let mut p = random_params(&mut rng, case % 3 != 0, case % 4 == 1);
        p.radius = r;
        let fingers = if n < 30 { 4 } else { 3 };
        bits += check(backend, &contacts, p, fingers, &format!("random case {case}"));
    }
    assert!(bits > 1_000_000, "{bits}");
}

/// Degenerate and extreme inputs: symmetric shapes, µ = 0, tiny and huge µ, straight edges
/// (repeated normals, collinear contacts), tiny and huge scales, boundary external wrenches.
pub(crate) fn adversarial_inputs(backend: &dyn Backend) {
    let circle = Shape::parse("circle:50").unwrap().sample(48, 5.0).unwrap();
    let square = Shape::parse("tests/data/square.csv").unwrap().sample(40, 2.0).unwrap();
    let ellipse = Shape::parse("ellipse:40,10").unwrap().sample(44, 2.0).unwrap();
    let mut part = Shape::parse("data/part.csv").unwrap().sample(36, 7.0).unwrap();
    part.contacts[5].normal = part.contacts[4].normal; // an exactly repeated normal
    for (name, set, r) in
        [("circle", &circle, 5.0), ("square", &square, 2.0), ("ellipse", &ellipse, 2.0), ("part", &part, 7.0)]
    {
        for mu in [0.0, 1e-6, 0.05, 0.3, 1.0, 1e3] {
            for (fpo, wext) in [
                (0.0, [0.0; 3]),
                (1.5, [0.0; 3]),
                (0.0, [0.0, -1.0, 0.0]),
                (1.0, [0.0, -1.0, 0.0]),
                (1.0, [3.0, 0.0, 0.0]),
            ] {
                for model in [AdhesionModel::Exact, AdhesionModel::Eq7] {
                    let mut p = params(mu, fpo, wext, r);
                    p.adhesion_model = model;
                    check(backend, set, p, 3, &format!("{name} µ={mu} f_po={fpo} w={wext:?} {model:?}"));
                }
            }
        }
    }
    // The same circle at wildly different scales, and a circle whose centroid is far away.
    for k in [1e-6, 1e6] {
        let big = scaled(&circle, k);
        check(backend, &big, params(0.3, 1.0, [0.0; 3], 5.0 * k), 3, &format!("circle ×{k}"));
        check(backend, &big, params(0.3, 0.0, [0.0; 3], 5.0 * k), 3, &format!("circle ×{k} no adhesion"));
    }
    let far = ContactSet {
        contacts: circle.contacts.iter().map(|c| Contact { p: c.p + Vec2::new(1e5, -3e4), ..*c }).collect(),
        perimeter: circle.perimeter,
    };
    check(backend, &far, params(0.3, 1.0, [0.1, 0.0, 0.0], 5.0), 3, "far circle");
    // w_ext exactly balanced by the pull-off of one contact: b_M = 0 on M_1 there.
    let p0 = Problem::new(&circle, params(0.3, 1.0, [0.0; 3], 5.0));
    let g = p0.records[0].push;
    check(backend, &circle, params(0.3, 1.0, [g.x, g.y, g.z * p0.torque_scale], 5.0), 3, "w_ext = f_po G_0 n_0");
}

macro_rules! parity {
    ($name:ident, $backend:expr) => {
        mod $name {
            #[test]
            fn random_inputs() {
                super::random_inputs(&$backend);
            }
            #[test]
            fn adversarial_inputs() {
                super::adversarial_inputs(&$backend);
            }
        }
    };
}

/// The GPU backend on whatever adapter exists (lavapipe in CI). Without one the tests skip
/// loudly, and fail instead when GAITMAP_REQUIRE_GPU is set (as `.ci/run` sets it).
pub(crate) fn gpu() -> Option<gaitmap::backend::Gpu> {
    match gaitmap::backend::Gpu::open(None, false) {
        Ok(g) => Some(g),
        Err(e) if std::env::var_os("GAITMAP_REQUIRE_GPU").is_some() => panic!("GAITMAP_REQUIRE_GPU is set but {e}"),
        Err(e) => {
            eprintln!("\n*** SKIPPING GPU TEST: {e} ***\n");
            None
        }
    }
}

parity!(cpu, gaitmap::backend::Cpu::new());

/// The fast path does the work: on the bundled part the backend certifies at least 99 % of
/// the tuples of every map itself (a certificate that always says "unsure" would pass every
/// parity test, handing all work to the reference).
pub(crate) fn certifies_almost_every_tuple(backend: &dyn Backend) {
    use gaitmap::generate::{drive, total_bits};
    use gaitmap::index::{MapId, TileIter};
    let contacts = Shape::parse("data/part.csv").unwrap().sample(90, 7.0).unwrap();
    for (fpo, wext) in [(0.0, [0.0; 3]), (1.5, [0.0; 3]), (0.0, [0.0, -1.0, 0.0])] {
        let problem = Problem::new(&contacts, params(0.3, fpo, wext, 7.0));
        let filler = backend.prepare((&problem).into()).unwrap();
        let stop = std::sync::atomic::AtomicBool::new(false);
        for id in MapId::all_for(3) {
            let tiles =
                TileIter::new(0..id.word_count(90).unwrap(), gaitmap::backend::tile_words(backend, filler.as_ref()));
            drive(filler.as_ref(), id, tiles, &stop, |_, _| Ok(std::ops::ControlFlow::Continue(()))).unwrap();
        }
        let unsure = filler.report().unwrap()["unsure"].as_u64().unwrap();
        let bits = total_bits(90, 3);
        assert!(unsure * 100 <= bits, "{}: {unsure} of {bits} tuples left to the reference", backend.name());
        assert!(fpo == 0.0 || unsure > 0, "no tuple was ever unsure: is the count wired?");
    }
}

#[test]
fn cpu_certifies_almost_every_tuple() {
    certifies_almost_every_tuple(&gaitmap::backend::Cpu::new());
}

/// The certificate band is what makes the fast path exact: without it the adversarial inputs
/// (exact zeros, repeated normals, µ = 0) get wrong bits.
#[test]
fn a_band_of_zero_breaks_parity() {
    let zero = gaitmap::backend::Cpu::with_band(0.0);
    let result = std::panic::catch_unwind(|| adversarial_inputs(&zero));
    let msg = result.expect_err("a zero band gave the reference's bits on every adversarial input");
    let msg = msg.downcast_ref::<String>().expect("a formatted panic");
    assert!(msg.contains("differs at word"), "{msg}");
}

/// Maps past 2³² bits: tiles far into M3 and D3 of N = 4096 (1.1·10¹⁰ and 3.4·10¹⁰ bits), where
/// ranks need 64 bits, equal the CPU backend's.
pub(crate) fn beyond_32_bits(backend: &dyn Backend) {
    use gaitmap::index::MapId;
    let contacts = Shape::parse("ellipse:50,35").unwrap().sample(4096, 7.0).unwrap();
    let problem = Problem::new(&contacts, params(0.3, 1.0, [0.0; 3], 7.0));
    let (a, b) =
        (backend.prepare((&problem).into()).unwrap(), gaitmap::backend::Cpu::new().prepare((&problem).into()).unwrap());
    for id in [MapId::m(3), MapId::d(3)] {
        let words = id.word_count(4096).unwrap();
        assert!(words * 32 > 1 << 33);
        for first in [(1u64 << 28) + 5, words / 4 * 3 + 7] {
            let (mut x, mut y) = (vec![0u32; 256], vec![0u32; 256]);
            a.fill(id, first, &mut x).unwrap();
            b.fill(id, first, &mut y).unwrap();
            assert_eq!(x, y, "{id} at word {first}");
            assert!(y.iter().any(|&w| w != 0), "{id} at word {first}: an all-zero tile proves little");
        }
    }
}

mod gpu {
    #[test]
    fn certifies_almost_every_tuple() {
        if let Some(g) = super::gpu() {
            super::certifies_almost_every_tuple(&g);
        }
    }
    #[test]
    fn beyond_32_bits() {
        if let Some(g) = super::gpu() {
            super::beyond_32_bits(&g);
        }
    }
    #[test]
    fn random_inputs() {
        if let Some(g) = super::gpu() {
            super::random_inputs(&g);
        }
    }
    #[test]
    fn adversarial_inputs() {
        if let Some(g) = super::gpu() {
            super::adversarial_inputs(&g);
        }
    }
}

/// Without an adapter the GPU tests fail when GAITMAP_REQUIRE_GPU is set (as in CI), and
/// otherwise pass with a visible skip line — checked by running one of them again with the
/// Vulkan drivers hidden.
#[test]
fn gpu_tests_fail_without_an_adapter_only_when_required() {
    let run = |require: bool| {
        let mut c = std::process::Command::new(std::env::current_exe().unwrap());
        c.args(["parity::gpu::certifies_almost_every_tuple", "--exact", "--nocapture"])
            .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
            .env("VK_DRIVER_FILES", "/nonexistent/icd.json");
        if require {
            c.env("GAITMAP_REQUIRE_GPU", "1");
        } else {
            c.env_remove("GAITMAP_REQUIRE_GPU");
        }
        c.output().unwrap()
    };
    let required = run(true);
    assert!(!required.status.success(), "a required GPU test passed without an adapter");
    let optional = run(false);
    let err = String::from_utf8_lossy(&optional.stderr);
    assert!(optional.status.success(), "{err}");
    assert!(err.contains("SKIPPING GPU TEST"), "no skip line: {err}");
}
