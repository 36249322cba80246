//! The command line end to end, on the bundled data and on bad input.

use crate::cli_util::{fails, ok, s};

#[test]
fn sample_generate_stats_list_render_export() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("part.csv");
    let gmap = dir.path().join("part.gmap");
    ok(&["sample", "--shape", "data/part.csv", "--samples", "60", "--radius", "7", "-o", s(&csv)]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("s,x,y,nx,ny,reachable"));
    assert!(
        text.lines().skip(1).any(|l| l.split(',').nth(5) == Some("0")),
        "the bundled part has unreachable contacts"
    );
    ok(&[
        "generate",
        "--contacts",
        s(&csv),
        "--fingers",
        "3",
        "--mu",
        "0.3",
        "--adhesion",
        "1.5",
        "--radius",
        "7",
        "--backend",
        "reference",
        "-o",
        s(&gmap),
    ]);
    let stats: serde_json::Value = serde_json::from_str(&ok(&["stats", s(&gmap), "--json"])).unwrap();
    assert_eq!(stats["n"], 60);
    assert_eq!(stats["fingers"], 3);
    assert_eq!(stats["params"]["mu"], 0.3);
    for m in ["M1", "M2", "M3", "D2", "D3"] {
        assert!(stats["counts"][m].is_u64(), "{m}");
    }
    let m3 = stats["counts"]["M3"].as_u64().unwrap();
    assert!(m3 > 0);
    let listed = ok(&["list", s(&gmap), "--map", "M3"]);
    assert_eq!(listed.lines().count() as u64, m3);
    for line in listed.lines().take(50) {
        let v: Vec<u32> = line.split(' ').map(|x| x.parse().unwrap()).collect();
        assert!(v.len() == 3 && v[0] < v[1] && v[1] < v[2], "{line}");
    }
    let d3 = ok(&["list", s(&gmap), "--map", "D3"]);
    assert_eq!(d3.lines().count() as u64, stats["counts"]["D3"].as_u64().unwrap());
    let png = dir.path().join("m2.png");
    ok(&["render", s(&gmap), "--map", "M2", "-o", s(&png)]);
    assert_eq!(&std::fs::read(&png).unwrap()[1..4], b"PNG");
    ok(&["render", s(&gmap), "--map", "D3", "--removed", "5", "-o", s(&png)]);
    ok(&["export", s(&gmap), "--npy", s(&dir.path().join("npy"))]);
    assert!(dir.path().join("npy/D3.npy").exists());
    // --shape directly, and the analytic shapes.
    ok(&[
        "generate",
        "--shape",
        "ellipse:40,25",
        "--samples",
        "40",
        "--fingers",
        "2",
        "--mu",
        "0.5",
        "--radius",
        "5",
        "--backend",
        "reference",
        "-o",
        s(&gmap),
    ]);
    ok(&[
        "generate",
        "--contacts",
        "data/circle.csv",
        "--fingers",
        "2",
        "--mu",
        "0.3",
        "--wext",
        "0.1,-0.2,0",
        "--adhesion",
        "1",
        "--adhesion-model",
        "eq7",
        "--radius",
        "7",
        "-o",
        s(&gmap),
    ]);
    let stats = ok(&["stats", s(&gmap)]);
    assert!(stats.contains("w_ext = [0.1, -0.2, 0], r = 7"), "{stats}");
    ok(&["sample", "--shape", "data/part.svg", "--samples", "50", "--radius", "7", "-o", s(&csv)]);
}

#[test]
fn plan_validate_render_and_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = dir.path().join("p.gmap");
    let plan = dir.path().join("plan.json");
    ok(&[
        "generate",
        "--shape",
        "data/part.csv",
        "--samples",
        "72",
        "--fingers",
        "3",
        "--mu",
        "0.3",
        "--radius",
        "7",
        "-o",
        s(&gmap),
    ]);
    let json: serde_json::Value = serde_json::from_str(&ok(&[
        "plan",
        s(&gmap),
        "--rotate",
        "400",
        "--json",
        "-o",
        s(&plan),
        "--render",
        s(&dir.path().join("pics")),
    ]))
    .unwrap();
    assert_eq!(json["n"], 72);
    assert!(json["totals"]["regrasps"].as_u64().unwrap() >= 1, "{json}");
    assert!(json["achieved_deg"].as_f64().unwrap() >= 400.0);
    let cost: f64 = json["steps"].as_array().unwrap().iter().map(|st| st["cost"].as_f64().unwrap()).sum();
    assert!((cost - json["totals"]["cost"].as_f64().unwrap()).abs() < 1e-6);
    assert!(dir.path().join("pics/sheet.png").exists() && dir.path().join("pics/start.png").exists());
    assert!(ok(&["validate-plan", s(&plan), s(&gmap)]).starts_with("valid"));
    // The same plan against maps with much less friction fails validation, with a clear error.
    let low = dir.path().join("low.gmap");
    ok(&[
        "generate",
        "--shape",
        "data/part.csv",
        "--samples",
        "72",
        "--fingers",
        "3",
        "--mu",
        "0.05",
        "--radius",
        "7",
        "-o",
        s(&low),
    ]);
    fails(&["validate-plan", s(&plan), s(&low)], &["plan.json", "invalid against"]);
    fails(&["plan", s(&gmap), "--rotate", "90", "--start", "0,1"], &["--start", "not an equilibrium grasp"]);
    fails(&["validate-plan", "Cargo.toml", s(&gmap)], &["Cargo.toml", "not a gaitmap plan"]);
    let csv = dir.path().join("sweep.csv");
    ok(&[
        "sweep",
        "--shape",
        "data/part.csv",
        "--samples",
        "48",
        "--radius",
        "7",
        "--mu",
        "0.1:1:3",
        "-o",
        s(&csv),
        "--plot",
        s(&dir.path().join("sweep.png")),
    ]);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 4, "{text}");
    assert!(text.starts_with("mu,adhesion,M1,M2,M3,D2,D3"));
}

#[test]
fn bad_input_is_rejected_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let out = dir.path().join("o.gmap");
    let out = s(&out);
    // generate with defaults, `extra` flag/value pairs replacing or adding to them.
    let gen = |contacts: &str, extra: &[&str], needles: &[&str]| {
        let mut flags: Vec<(&str, &str)> =
            vec![("--contacts", contacts), ("--fingers", "2"), ("--mu", "0.3"), ("--radius", "1"), ("-o", out)];
        for pair in extra.chunks(2) {
            match flags.iter_mut().find(|(f, _)| *f == pair[0]) {
                Some(slot) => slot.1 = pair[1],
                None => flags.push((pair[0], pair[1])),
            }
        }
        let mut args = vec!["generate"];
        for (f, v) in flags {
            args.push(f);
            args.push(v);
        }
        fails(&args, needles);
    };
    let rows = "s,x,y,nx,ny\n0,1,0,1,0\n1.57,0,1,0,1\n3.14,-1,0,-1,0\n4.71,0,-1,0,-1\n";
    let good = write("good.csv", rows);
    gen(
        &write("malformed.csv", "s,x,y,nx,ny\n0,1,0,1,0\n1,abc,0,1,0\n"),
        &[],
        &["malformed.csv:3", "'abc' is not a number"],
    );
    gen(&write("nan.csv", "s,x,y,nx,ny\n0,1,0,1,0\n1,NaN,0,1,0\n"), &[], &["nan.csv:3", "not finite"]);
    gen(&write("inf.csv", "s,x,y,nx,ny\n0,1,0,1,0\n1,inf,0,1,0\n"), &[], &["inf.csv:3", "not finite"]);
    gen(&write("cols.csv", "s,x,y,nx\n0,1,0,1\n"), &[], &["cols.csv:1", "lacks column 'ny'"]);
    gen(&write("short.csv", "s,x,y,nx,ny\n0,1,0,1,0\n1,0,1\n"), &[], &["short.csv:3", "columns"]);
    gen(
        &write("dup.csv", "s,x,y,nx,ny\n0,1,0,1,0\n1,0,1,0,1\n2,1,0,1,0\n3,0,-1,0,-1\n"),
        &[],
        &["dup.csv:4", "repeats contact 0"],
    );
    gen(&write("normal.csv", "s,x,y,nx,ny\n0,1,0,2,0\n1,0,1,0,1\n2,-1,0,-1,0\n"), &[], &["normal.csv:2", "length 2"]);
    gen(&write("empty.csv", ""), &[], &["empty.csv", "header"]);
    gen(&good, &["--fingers", "5"], &["--fingers", "1..=4"]);
    gen(&good, &["--fingers", "0"], &["--fingers", "1..=4"]);
    let three = write("three.csv", "s,x,y,nx,ny\n0,1,0,1,0\n2,-0.5,0.8660254037844386,-0.5,0.8660254037844386\n4,-0.5,-0.8660254037844386,-0.5,-0.8660254037844386\n");
    gen(&three, &["--fingers", "4", "--radius", "0.1"], &["at least as many contacts", "has 3"]);
    gen(&good, &["--mu", "-0.1"], &["--mu"]);
    gen(&good, &["--adhesion", "-1"], &["--adhesion"]);
    gen(&good, &["--radius", "0"], &["--radius"]);
    gen(&good, &["--wext", "1,2"], &["--wext"]);
    gen(&good, &["--adhesion-model", "magic"], &["--adhesion-model"]);
    gen(&good, &["--backend", "quantum"], &["--backend"]);
    gen(&dir.path().join("missing.csv").to_string_lossy(), &[], &["missing.csv", "No such file"]);
    gen(dir.path().to_str().unwrap(), &[], &[dir.path().to_str().unwrap()]);
    let bowtie = write("bowtie.csv", "x,y\n0,0\n10,10\n10,0\n0,10\n");
    fails(
        &["sample", "--shape", &bowtie, "--samples", "20", "--radius", "1", "-o", out],
        &["bowtie.csv", "intersects itself"],
    );
    fails(&["sample", "--shape", "circle:abc", "--samples", "20", "--radius", "1", "-o", out], &["--shape"]);
    // Map-file commands.
    let gmap = dir.path().join("g.gmap");
    ok(&[
        "generate",
        "--contacts",
        &good,
        "--fingers",
        "2",
        "--mu",
        "1",
        "--radius",
        "0.1",
        "--backend",
        "reference",
        "-o",
        s(&gmap),
    ]);
    fails(&["list", s(&gmap), "--map", "X9"], &["X9", "not a map name"]);
    fails(&["list", s(&gmap), "--map", "M3"], &["M3 is not in"]);
    fails(&["render", s(&gmap), "--map", "D2", "-o", s(&dir.path().join("o.png"))], &["no pair picture"]);
    fails(&["stats", &write("junk.gmap", "hello")], &["junk.gmap", "truncated"]);
    fails(&["stats", &dir.path().join("nope.gmap").to_string_lossy()], &["nope.gmap"]);
}
