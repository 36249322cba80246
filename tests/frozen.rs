//! Planar map files stay byte-identical across refactors: files generated before the
//! dimension-generic layer (issue 10), and adhesive files without w_ext generated before the
//! adhesion witness replaced the planar M_k tests there (issue 13, by d48dfab), are committed
//! under tests/data and regenerated here by every backend. A deliberate format or version
//! change regenerates them (commands below).

use crate::cli_util::{ok, s};

/// (file, generate arguments): the dry bundled part at K = 3, an ellipse at K = 4 with
/// adhesion under the eq7 model and an external wrench, and two witnessed problems (f_po > 0,
/// w_ext = 0): a circle at µ = 0, K = 4, whose antipodal pairs make b_M = 0, and the part.
const FROZEN: [(&str, &[&str]); 4] = [
    (
        "tests/data/part60-dry.gmap",
        &["--shape", "data/part.csv", "--samples", "60", "--fingers", "3", "--mu", "0.3", "--radius", "7"],
    ),
    (
        "tests/data/ellipse32-eq7.gmap",
        &[
            "--shape",
            "ellipse:20,12",
            "--samples",
            "32",
            "--fingers",
            "4",
            "--mu",
            "0.4",
            "--adhesion",
            "1.5",
            "--adhesion-model",
            "eq7",
            "--wext",
            "0.2,-0.5,1",
            "--radius",
            "3",
        ],
    ),
    (
        "tests/data/circle24-witness.gmap",
        &[
            "--shape",
            "circle:10",
            "--samples",
            "24",
            "--fingers",
            "4",
            "--mu",
            "0",
            "--adhesion",
            "1.5",
            "--radius",
            "1",
        ],
    ),
    (
        "tests/data/part40-witness.gmap",
        &[
            "--shape",
            "data/part.csv",
            "--samples",
            "40",
            "--fingers",
            "3",
            "--mu",
            "0.2",
            "--adhesion",
            "1.5",
            "--radius",
            "1",
        ],
    ),
];

fn regenerates(backend: &str) {
    let dir = tempfile::tempdir().unwrap();
    for (file, args) in FROZEN {
        let out = dir.path().join("m.gmap");
        ok(&[&["generate"], args, &["--backend", backend, "-o", s(&out)]].concat());
        let want = std::fs::read(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
        assert!(std::fs::read(&out).unwrap() == want, "{backend}: {file} is no longer byte-identical");
    }
}

#[test]
fn planar_files_are_unchanged_reference() {
    regenerates("reference");
}

#[test]
fn planar_files_are_unchanged_cpu() {
    regenerates("cpu");
}

#[test]
fn planar_files_are_unchanged_gpu() {
    if crate::parity::gpu().is_some() {
        regenerates("gpu");
    }
}
