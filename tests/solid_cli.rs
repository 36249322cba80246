//! Solids through the whole pipeline (SPEC §5): `sample` writes the solid CSV, `generate`
//! tells the dimension from the header or the shape name and writes maps whose every bit is the
//! spatial model's answer, the readers accept them, planar-only commands and flags refuse
//! them clearly, and bad solid inputs or map files that lie about themselves are rejected.

use crate::cli_util::{fails, ok, s};
use gaitmap::index::{MapId, MapKind};
use gaitmap::model::solid::{SolidParams, SolidProblem, Vec3};
use gaitmap::model::{contacts_csv, AdhesionModel, Object, Physics};
use gaitmap::store::{Columns, MapFile, MapWriter, Meta, Output};
use std::path::Path;

/// Every bit of every map of `file` against the model built here from its own contacts.
fn check_every_bit(file: &MapFile, problem: &SolidProblem) {
    for e in file.entries() {
        let view = file.map(e.id).unwrap();
        let mut t = vec![0u32; e.id.k];
        for bit in 0..e.bit_count {
            file_tuple(file, e.id, bit, &mut t);
            let want = match e.id.kind {
                MapKind::Equilibrium => problem.equilibrium(&t),
                MapKind::Regrasp => problem.regrasp(&t[..e.id.k - 1], t[e.id.k - 1]),
            };
            assert_eq!(view.bit(bit), Some(want), "{} bit {bit} {t:?}", e.id);
        }
    }
}

fn file_tuple(file: &MapFile, id: MapId, bit: u64, t: &mut [u32]) {
    let b = gaitmap::index::Binomials::new(file.meta().n);
    b.tuple_of(id, bit, t);
}

#[test]
fn sampled_solids_generate_maps_the_model_agrees_with() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, gmap) = (dir.path().join("e.csv"), dir.path().join("e.gmap"));
    ok(&["sample", "--shape", "ellipsoid:10,7,5", "--samples", "24", "--radius", "1", "-o", s(&csv)]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("x,y,z,nx,ny,nz,reachable\n"), "{}", &text[..40]);
    let Object::Space(set) = contacts_csv::read_any(&csv).unwrap() else { panic!("a solid's CSV reads as planar") };
    assert_eq!(set.len(), 24);
    // From the CSV: o = the given origin, w_ext with every component, adhesion.
    let args = ["--fingers", "3", "--mu", "0.4", "--adhesion", "0.7", "--radius", "1", "--cone-edges", "6"];
    let wext = ["--wext", "0.1,-0.2,0.3,0.5,-0.4,0.2", "--origin", "0.5,-1,0.25"];
    ok(&[&["generate", "--contacts", s(&csv)], &args[..], &wext, &["-o", s(&gmap)]].concat());
    let file = MapFile::open(&gmap, true).unwrap();
    assert!(matches!(file.meta().contacts, Columns::Space(_)));
    assert_eq!(file.meta().origin, [0.5, -1.0, 0.25]);
    let params = SolidParams {
        mu: 0.4,
        pull_off: 0.7,
        adhesion_model: AdhesionModel::Exact,
        wext: [0.1, -0.2, 0.3, 0.5, -0.4, 0.2],
        radius: 1.0,
        edges: 6,
        torsion: 0.0,
    };
    assert_eq!(file.meta().params, Physics::Space(params));
    let problem = SolidProblem::new(&set.contacts, params, Vec3::new(0.5, -1.0, 0.25));
    check_every_bit(&file, &problem);
    let counts: serde_json::Value = serde_json::from_str(&ok(&["stats", s(&gmap), "--json"])).unwrap();
    assert_eq!(counts["params"]["cone_edges"], 6);
    assert!(counts["counts"]["M3"].as_u64().unwrap() > 0, "{counts}");
    // From the shape: o = the volume centroid, the origin.
    let sampled = dir.path().join("s.gmap");
    ok(&[
        "generate",
        "--shape",
        "ellipsoid:10,7,5",
        "--samples",
        "24",
        "--fingers",
        "2",
        "--mu",
        "0.4",
        "--radius",
        "1",
        "-o",
        s(&sampled),
    ]);
    let file = MapFile::open(&sampled, true).unwrap();
    assert_eq!(file.meta().origin, [0.0; 3]);
    assert_eq!(file.meta().shape.as_deref(), Some("ellipsoid:10,7,5"));
    let problem = SolidProblem::new(
        &set.contacts,
        SolidParams { pull_off: 0.0, wext: [0.0; 6], edges: 8, ..params },
        Vec3::zeros(),
    );
    check_every_bit(&file, &problem);
}

/// Maps of `fingers` fingers on `samples` contacts of a sphere of radius 10 (µ = 0.5, r = 1).
fn sphere_map(dir: &Path, samples: &str, fingers: &str) -> std::path::PathBuf {
    let gmap = dir.join("s.gmap");
    let args = ["--shape", "sphere:10", "--samples", samples, "--fingers", fingers, "--mu", "0.5", "--radius", "1"];
    ok(&[&["generate"], &args[..], &["-o", s(&gmap)]].concat());
    gmap
}

#[test]
fn readers_take_solid_files_and_planar_tools_refuse_them() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = sphere_map(dir.path(), "30", "3");
    let stats = ok(&["stats", s(&gmap)]);
    assert!(stats.contains("m = 8 pyramid edges, torque about o = [") && stats.contains("], solid"), "{stats}");
    let json: serde_json::Value = serde_json::from_str(&ok(&["stats", s(&gmap), "--json"])).unwrap();
    assert_eq!(json["origin"].as_array().map(Vec::len), Some(3), "{json}");
    let m2 = ok(&["list", s(&gmap), "--map", "M2"]);
    assert!(!m2.is_empty() && m2.lines().all(|l| l.split(' ').count() == 2), "{m2}");
    let png = dir.path().join("m2.png");
    ok(&["render", s(&gmap), "--map", "M2", "-o", s(&png)]);
    assert!(std::fs::metadata(&png).unwrap().len() > 0);
    let surface = dir.path().join("surface.png");
    let m3 = ok(&["list", s(&gmap), "--map", "M3"]);
    let grasp = m3.lines().next().unwrap().replace(' ', ",");
    ok(&["render", s(&gmap), "--surface", "--grasp", &grasp, "-o", s(&surface)]);
    let img = image::open(&surface).unwrap().to_rgb8();
    assert!(img.height() == 2 * 764 && img.width() > 2 * 720, "{:?}", img.dimensions());
    let red = img.pixels().filter(|p| p.0 == [213, 94, 0]).count();
    let blue = img.pixels().filter(|p| i32::from(p.0[2]) > i32::from(p.0[0]) + 40).count();
    assert!(red > 100 && blue > 1000, "grasp {red} and contact {blue} pixels");
    fails(&["render", s(&gmap), "--surface", "--grasp", "1,1", "-o", s(&surface)], &["--grasp", "distinct"]);
    fails(&["render", s(&gmap), "--surface", "--grasp", "0,30", "-o", s(&surface)], &["--grasp", "0..29"]);
    fails(&["plan", s(&gmap), "--rotate", "90"], &["planar maps only"]);
    let (disc, plan) = (dir.path().join("disc.gmap"), dir.path().join("plan.json"));
    ok(&[
        "generate",
        "--shape",
        "ellipse:20,12",
        "--samples",
        "40",
        "--fingers",
        "3",
        "--mu",
        "0.5",
        "--radius",
        "3",
        "-o",
        s(&disc),
    ]);
    ok(&["plan", s(&disc), "--rotate", "20", "-o", s(&plan)]);
    fails(&["validate-plan", s(&plan), s(&gmap)], &["planar maps only"]);
    fails(&["render", s(&disc), "--surface", "-o", s(&surface)], &["--surface", "solids"]);
    let base = ["--shape", "sphere:10", "--samples", "30", "--fingers", "3", "--mu", "0.5", "--radius", "1"];
    let out = dir.path().join("x.gmap");
    // Every backend, and auto, writes the reference's file.
    let reference = dir.path().join("ref.gmap");
    ok(&[&["generate"], &base[..], &["--backend", "reference", "-o", s(&reference)]].concat());
    for backend in ["cpu", "auto"] {
        ok(&[&["generate"], &base[..], &["--backend", backend, "-o", s(&out)]].concat());
        assert!(std::fs::read(&out).unwrap() == std::fs::read(&reference).unwrap(), "{backend}");
    }
    std::fs::remove_file(&out).unwrap();
    let run = crate::cli_util::gaitmap(&[&["generate"], &base[..], &["--backend", "gpu", "-o", s(&out)]].concat());
    let msg = String::from_utf8_lossy(&run.stderr);
    if run.status.success() {
        assert!(std::fs::read(&out).unwrap() == std::fs::read(&reference).unwrap(), "gpu");
        std::fs::remove_file(&out).unwrap();
    } else {
        // No adapter on this machine: a clear error, and never where CI requires a GPU.
        assert!(msg.contains("adapter") && !msg.contains("panicked"), "{msg}");
        assert!(std::env::var_os("GAITMAP_REQUIRE_GPU").is_none(), "GAITMAP_REQUIRE_GPU is set but {msg}");
    }
    fails(&[&["generate"], &base[..], &["--wext", "1,2,3", "-o", s(&out)]].concat(), &["--wext", "6 values"]);
    fails(&[&["generate"], &base[..], &["--cone-edges", "2", "-o", s(&out)]].concat(), &["--cone-edges", "3..=64"]);
    fails(&[&["generate"], &base[..], &["--origin", "1,nan,0", "-o", s(&out)]].concat(), &["--origin", "finite"]);
    fails(&[&["generate"], &base[..], &["--origin", "1e300,0,0", "-o", s(&out)]].concat(), &["torque reference"]);
    // Far outside the solid, but within the coordinate limits: refused as --origin's fault,
    // while a point near the solid is fine with a small finger (sizes are the solid's own).
    fails(
        &[&["generate"], &base[..], &["--origin", "2e4,0,0", "-o", s(&out)]].concat(),
        &["--origin", "over 1000 times the solid's size"],
    );
    let near = ["--shape", "sphere:10", "--samples", "30", "--fingers", "2", "--mu", "0.5", "--radius", "0.0001"];
    ok(&[&["generate"], &near[..], &["--origin", "30,0,0", "-o", s(&out)]].concat());
    std::fs::remove_file(&out).unwrap();
    let five =
        ["generate", "--shape", "sphere:10", "--samples", "30", "--fingers", "5", "--mu", "0.5", "--radius", "1"];
    fails(&[&five[..], &["-o", s(&out)]].concat(), &["--fingers", "1..=4"]);
    let planar = ["--shape", "circle:10", "--samples", "30", "--fingers", "3", "--mu", "0.5", "--radius", "1"];
    fails(
        &[&["generate"], &planar[..], &["--cone-edges", "8", "-o", s(&out)]].concat(),
        &["--cone-edges", "solids only"],
    );
    fails(&[&["generate"], &planar[..], &["--origin", "0,0,0", "-o", s(&out)]].concat(), &["--origin", "solids only"]);
    fails(&["sample", "--shape", "sphere:10", "--samples", "3", "--radius", "1", "-o", s(&out)], &["--samples", "4.."]);
    fails(
        &["sample", "--shape", "ellipsoid:1000,1,1", "--samples", "100000", "--radius", "1", "-o", s(&out)],
        &["lattice"],
    );
    assert!(!out.exists());
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_solid_contact_files_get_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let tetra = "x,y,z,nx,ny,nz\n1,1,1,0.57735027,0.57735027,0.57735027\n-1,-1,1,-0.57735027,-0.57735027,0.57735027\n\
                 -1,1,-1,-0.57735027,0.57735027,-0.57735027\n1,-1,-1,0.57735027,-0.57735027,-0.57735027\n";
    let good = write(dir.path(), "good.csv", tetra);
    assert!(matches!(contacts_csv::read_any(&good).unwrap(), Object::Space(s) if s.len() == 4));
    let cases: [(&str, String, &[&str]); 9] = [
        ("nz.csv", tetra.replace(",nz", ""), &["header lacks column 'nz'"]),
        ("long.csv", tetra.replace("1,1,1,0.57735027", "1,1,1,0.9"), &[":2:", "length"]),
        ("repeat.csv", tetra.replace("1,-1,-1,", "1,1,1,"), &[":5:", "repeats contact 0"]),
        ("few.csv", tetra.lines().take(4).collect::<Vec<_>>().join("\n"), &["at least 4 contacts"]),
        (
            "flat.csv",
            "x,y,z,nx,ny,nz\n0,0,0,0,0,1\n1,0,0,0,0,1\n0,1,0,0,0,1\n1,1,0,0,0,1\n2,3,0,0,0,1\n".into(),
            &["lie in a plane"],
        ),
        (
            "inward.csv",
            tetra
                .lines()
                .map(|l| l.replace("0.57735027", "-0.57735027").replace("--", ""))
                .collect::<Vec<_>>()
                .join("\n"),
            &["point into the solid"],
        ),
        ("inf.csv", tetra.replace("-1,-1,1,", "-1,-1,inf,"), &[":3:", "not finite"]),
        ("twice.csv", tetra.replace("x,y,z,nx,ny,nz", "x,y,z,nx,ny,nz,x"), &[":1:", "repeats column 'x'"]),
        ("mesh.obj", "v 0 0 0\n".into(), &["is a mesh", "--shape"]),
    ];
    for (name, text, needles) in cases {
        let path = write(dir.path(), name, &text);
        let msg = contacts_csv::read_any(&path).unwrap_err().to_string();
        assert!(msg.contains(name), "{name}: {msg}");
        for n in needles {
            assert!(msg.contains(n), "{name}: '{n}' not in {msg}");
        }
    }
}

/// A copy of `src` with its metadata changed by `edit` (checksums made right again).
fn forged(src: &Path, dir: &Path, edit: impl FnOnce(&mut Meta)) -> std::path::PathBuf {
    let file = MapFile::open(src, true).unwrap();
    let mut meta = file.meta().clone();
    edit(&mut meta);
    let maps: Vec<_> = file.entries().iter().map(|e| (e.id, e.first_word..e.first_word + e.word_count)).collect();
    let path = dir.join("forged.gmap");
    let out = Output::new(&path, &[], true).unwrap();
    let mut w = MapWriter::create(&out, &meta, &maps).unwrap();
    for e in file.entries() {
        w.write_words(file.map(e.id).unwrap().words).unwrap();
    }
    w.finish().unwrap();
    path
}

#[test]
fn solid_files_that_lie_about_themselves_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = sphere_map(dir.path(), "12", "2");
    let planar_params = gaitmap::model::Params {
        mu: 0.5,
        pull_off: 0.0,
        adhesion_model: AdhesionModel::Exact,
        wext: [0.0; 3],
        radius: 1.0,
    };
    type Lie = Box<dyn FnOnce(&mut Meta)>;
    let space = |m: &mut Meta| match &mut m.contacts {
        Columns::Space(c) => c.clone(),
        Columns::Plane(_) => unreachable!("a solid's file"),
    };
    let set = |m: &mut Meta, c| m.contacts = Columns::Space(c);
    let lies: [(&str, Lie); 10] = [
        ("hash", Box::new(|m| m.contacts_hash = "0000000000000000".into())),
        ("K = 3 fingers", Box::new(|m| m.fingers = 3)),
        (
            "normal",
            Box::new(move |m| {
                let mut c = space(m);
                c.nx[0] = 0.9;
                set(m, c)
            }),
        ),
        (
            "reachable = 2",
            Box::new(move |m| {
                let mut c = space(m);
                c.reachable[1] = 2;
                set(m, c)
            }),
        ),
        (
            "repeats",
            Box::new(move |m| {
                let mut c = space(m);
                (c.x[1], c.y[1], c.z[1]) = (c.x[0], c.y[0], c.z[0]);
                set(m, c)
            }),
        ),
        ("different dimensions", Box::new(move |m| m.params = Physics::Plane(planar_params))),
        ("different dimensions", Box::new(|m| m.origin = vec![0.0, 0.0])),
        ("do not match", Box::new(|m| m.torque_scale *= 2.0)),
        (
            "--cone-edges",
            Box::new(|m| {
                if let Physics::Space(p) = &mut m.params {
                    p.edges = 2
                }
            }),
        ),
        (
            "inconsistent",
            Box::new(|m| {
                if let Columns::Space(c) = &mut m.contacts {
                    c.nz.pop();
                }
            }),
        ),
    ];
    for (needle, edit) in lies {
        let path = forged(&gmap, dir.path(), edit);
        let err = MapFile::open(&path, true).err().expect("a lying file must not open").to_string();
        assert!(err.contains(needle) && err.contains("forged.gmap"), "'{needle}' not in {err}");
        fails(&["stats", s(&path)], &[needle]);
    }
}

/// `bench` compares backends whose tile sizes share no factor of the old block size (a solid's
/// CPU tile is 2¹⁵ / m words): with 16 cone edges every overlap must still be compared and agree.
#[test]
fn bench_compares_solid_backends_whatever_their_tile_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sphere.csv");
    ok(&["sample", "--shape", "sphere:1", "--samples", "120", "--radius", "0.1", "-o", s(&csv)]);
    for edges in ["12", "16"] {
        let args = ["bench", "--contacts", s(&csv), "--fingers", "3", "--mu", "0.5", "--radius", "0.1"];
        let extra =
            ["--cone-edges", edges, "--backends", "reference,cpu", "--maps", "M3", "--seconds", "0.3", "--json"];
        let json: serde_json::Value = serde_json::from_str(&ok(&[&args[..], &extra[..]].concat())).unwrap();
        let runs = json["maps"]["M3"].as_array().unwrap();
        assert_eq!(runs.len(), 2);
        // Each backend covers what its time budget allows (the CPU often all of it, not on a
        // loaded machine); the tiles both covered are compared.
        assert!(runs.iter().all(|r| r["coverage"].as_f64().unwrap() > 0.0), "{json}");
        for run in runs {
            assert_eq!(run["identical_to_others"], true, "m = {edges}: {json}");
            assert!(run["blocks_compared"].as_u64().unwrap() > 0, "m = {edges}: nothing compared: {json}");
        }
    }
}
