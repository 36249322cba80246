//! Meshes and superquadrics as solids: malformed meshes are refused with the reason, samples lie
//! on the surface close to uniform by area and spread apart (blue noise), reachability agrees
//! with a brute-force distance to every triangle, and a superquadric with unit exponents is the
//! ellipsoid.

use crate::cli_util::{fails, ok, s};
use gaitmap::model::mesh::{Mesh, CUT_TOL};
use gaitmap::model::solid::Vec3;
use gaitmap::model::solid_shape::SolidShape;
use std::path::{Path, PathBuf};

const PEANUT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/data/peanut.obj");

/// The closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
fn closest(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(&ap), ac.dot(&ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(&bp), ac.dot(&bp));
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(&cp), ac.dot(&cp));
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = 1.0 / (va + vb + vc);
    a + ab * (vb * denom) + ac * (vc * denom)
}

fn distance(mesh: &Mesh, p: Vec3) -> f64 {
    mesh.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
            (closest(p, a, b, c) - p).norm()
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn peanut_samples_lie_on_the_surface_spread_by_area() {
    let mesh = Mesh::read(Path::new(PEANUT)).unwrap();
    let set = mesh.sample(1500, 1.0).unwrap();
    assert_eq!(set.contacts, mesh.sample(1500, 1.0).unwrap().contacts, "deterministic");
    assert_eq!(set.centroid, Some(mesh.centroid()));
    for c in &set.contacts {
        assert!(distance(&mesh, c.p) < 1e-9, "{:?} off the surface", c.p);
        assert!((c.normal.norm() - 1.0).abs() < 1e-12);
    }
    // Area share of the half x > 0 (by triangle centroids, summed here) against the samples'.
    let (mut right, mut total) = (0.0, 0.0);
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| mesh.vertices[i as usize]);
        let area = (b - a).cross(&(c - a)).norm() / 2.0;
        total += area;
        if (a + b + c).x > 0.0 {
            right += area;
        }
    }
    let share = set.contacts.iter().filter(|c| c.p.x > 0.0).count() as f64 / set.len() as f64;
    assert!((share - right / total).abs() < 0.02, "{share} of the samples, {} of the area", right / total);
    // Blue noise: no two samples closer than half the radius of n disks packed on the area
    // (independent uniform samples would have many far closer).
    let disk = (total / (2.0 * 3f64.sqrt() * set.len() as f64)).sqrt();
    let nearest = (0..set.len())
        .map(|i| {
            (0..set.len())
                .filter(|&j| j != i)
                .map(|j| (set.contacts[i].p - set.contacts[j].p).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(f64::INFINITY, f64::min);
    assert!(nearest > 0.5 * disk, "closest pair {nearest}, disk radius {disk}");
}

#[test]
fn reachability_agrees_with_the_distance_to_every_triangle() {
    let mesh = Mesh::read(Path::new(PEANUT)).unwrap();
    let mut last = 0;
    for r in [0.5, 2.0, 5.0] {
        let set = mesh.sample(300, r).unwrap();
        let unreachable = set.contacts.iter().filter(|c| !c.reachable).count();
        assert!(unreachable >= last, "a larger finger reaches more: {unreachable} < {last} at r = {r}");
        last = unreachable;
        for c in &set.contacts {
            let d = distance(&mesh, c.p + c.normal * r);
            assert_eq!(c.reachable, d >= r * (1.0 - CUT_TOL), "r = {r}: distance {d} at {:?}", c.p);
        }
    }
    assert!(last > 10, "a 5 µm finger cannot reach the peanut's waist: {last} unreachable");
    let sphere = SolidShape::parse("superquadric:10,10,10,1,1").unwrap().sample(200, 8.0).unwrap();
    assert!(sphere.contacts.iter().all(|c| c.reachable), "a convex solid is reachable everywhere");
}

#[test]
fn a_superquadric_with_unit_exponents_is_the_ellipsoid() {
    let set = SolidShape::parse("superquadric:10,7,5,1,1").unwrap().sample(400, 1.0).unwrap();
    for c in &set.contacts {
        let q = c.p.component_div(&Vec3::new(10.0, 7.0, 5.0));
        assert!((q.norm() - 1.0).abs() < 2e-3, "{:?} is {} off the surface", c.p, q.norm() - 1.0);
        let analytic = c.p.component_div(&Vec3::new(100.0, 49.0, 25.0)).normalize();
        assert!(analytic.dot(&c.normal) > 0.995, "{:?}: normal {:?} against {analytic:?}", c.p, c.normal);
    }
    assert!(set.centroid.unwrap().norm() < 1e-9);
    let huge = SolidShape::parse("superquadric:10,7,5,1,1").unwrap().sample(2_000_000, 1.0).unwrap_err().to_string();
    assert!(huge.contains("a superquadric takes 4..=1048576"), "refused before tessellating: {huge}");
    for bad in ["superquadric:1,1,1,1", "superquadric:1,1,1,0.05,1", "superquadric:1,1,1,1,4", "superquadric:1,1,0,1,1"]
    {
        assert!(SolidShape::parse(bad).is_err(), "{bad}");
    }
    // An exponent of 0 or below is named as an exponent, not as a size.
    for bad in ["superquadric:1,1,1,0,1", "superquadric:1,1,1,1,-2"] {
        let msg = SolidShape::parse(bad).unwrap_err().to_string();
        assert!(msg.contains("exponents E1, E2 must lie in"), "{bad}: {msg}");
    }
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn malformed_meshes_are_refused_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
    let tetra = format!("{v}f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n");
    let good = write(dir.path(), "good.obj", &tetra);
    let mesh = Mesh::read(&good).unwrap();
    assert!((mesh.centroid() - Vec3::new(0.25, 0.25, 0.25)).norm() < 1e-12);
    // Inside out is turned the right way: the same samples, outward normals.
    let inverted = write(dir.path(), "inv.obj", &format!("{v}f 1 2 3\nf 1 4 2\nf 2 4 3\nf 1 3 4\n"));
    assert_eq!(Mesh::read(&inverted).unwrap().sample(20, 0.1).unwrap().contacts.len(), 20);
    let set = mesh.sample(20, 0.1).unwrap();
    assert!(set.contacts.iter().all(|c| c.normal.dot(&(c.p - mesh.centroid())) > 0.0), "normals point out");
    let cases = [
        ("open.obj", format!("{v}f 1 3 2\nf 1 2 4\nf 2 3 4\n"), "3 triangles"),
        ("hole.obj", format!("{v}v 5 5 5\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 5\n"), "not closed"),
        ("flip.obj", format!("{v}f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 3 4\n"), "consistently oriented"),
        ("index.obj", format!("{v}f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 9\n"), "OBJ"),
        ("flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\nf 2 1 4\nf 2 4 3\n".into(), "no volume"),
        ("huge.obj", tetra.replace("v 1 0 0", "v 1e300 0 0"), "outside"),
        ("junk.obj", "hello\nv 1 2\n".into(), "OBJ"),
        ("empty.stl", String::new(), "STL"),
    ];
    for (name, text, needle) in cases {
        let path = write(dir.path(), name, &text);
        let msg = Mesh::read(&path).err().unwrap_or_else(|| panic!("{name} read")).to_string();
        assert!(msg.contains(name) && msg.contains(needle), "{name}: '{needle}' not in {msg}");
    }
    // Groups index their own copies of shared corners; equal positions are one vertex.
    let grouped = write(dir.path(), "grouped.obj", &format!("{v}g a\nf 1 3 2\nf 1 2 4\ng b\n{v}f 6 7 8\nf 5 8 7\n"));
    assert_eq!(Mesh::read(&grouped).unwrap().sample(20, 0.1).unwrap(), set);
    // An STL of the same tetrahedron reads as the OBJ does.
    let stl = dir.path().join("t.stl");
    let tri = |a: [f32; 3], b: [f32; 3], c: [f32; 3]| stl_io::Triangle {
        normal: stl_io::Normal::new([0.0; 3]),
        vertices: [stl_io::Vertex::new(a), stl_io::Vertex::new(b), stl_io::Vertex::new(c)],
    };
    let (o, x, y, z) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let faces = [tri(o, y, x), tri(o, x, z), tri(x, y, z), tri(o, z, y)];
    stl_io::write_stl(&mut std::fs::File::create(&stl).unwrap(), faces.iter()).unwrap();
    assert_eq!(Mesh::read(&stl).unwrap().sample(20, 0.1).unwrap(), set);
}

#[test]
fn meshes_and_superquadrics_on_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, gmap) = (dir.path().join("p.csv"), dir.path().join("p.gmap"));
    ok(&["sample", "--shape", "data/peanut.obj", "--samples", "40", "--radius", "4", "-o", s(&csv)]);
    assert!(std::fs::read_to_string(&csv).unwrap().lines().skip(1).any(|l| l.ends_with(",0")), "the waist");
    ok(&[
        "generate",
        "--shape",
        "data/peanut.obj",
        "--samples",
        "40",
        "--fingers",
        "2",
        "--mu",
        "0.5",
        "--radius",
        "4",
        "-o",
        s(&gmap),
    ]);
    let meta = gaitmap::store::MapFile::open(&gmap, true).unwrap().meta().clone();
    let centroid = Mesh::read(Path::new(PEANUT)).unwrap().centroid();
    assert_eq!(meta.origin, centroid.iter().copied().collect::<Vec<_>>());
    ok(&[
        "generate",
        "--shape",
        "superquadric:10,8,6,0.5,2.5",
        "--samples",
        "30",
        "--fingers",
        "2",
        "--mu",
        "0.5",
        "--radius",
        "1",
        "-o",
        s(&gmap),
    ]);
    fails(
        &["sample", "--shape", "data/peanut.obj", "--samples", "40", "--radius", "4", "-o", "data/peanut.obj"],
        &["same file"],
    );
    fails(&["sample", "--shape", "missing.stl", "--samples", "40", "--radius", "4", "-o", s(&csv)], &["missing.stl"]);
    fails(&["sample", "--shape", "data/peanut.obj", "--samples", "40", "--radius", "0", "-o", s(&csv)], &["--radius"]);
}
