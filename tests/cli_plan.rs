//! `gaitmap plan` and `validate-plan` as a hostile user meets them: bad arguments, budgets,
//! Ctrl-C, a closed or full stdout, forged plans.

use crate::cli_util::{closed_stdout, command, full_stdout, gaitmap as run, ok, s};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Fails with exit status 1, no panic, and a message containing every one of `needles` and
/// none of `not`.
fn fails(args: &[&str], needles: &[&str], not: &[&str]) -> String {
    let err = crate::cli_util::fails(args, needles);
    for n in not {
        assert!(!err.contains(n), "gaitmap {args:?}: stderr has '{n}': {err}");
    }
    err
}

/// The bundled part at N = 72 with K = 3 maps in a temporary folder.
fn part_maps(dir: &Path) -> PathBuf {
    let gmap = dir.join("p.gmap");
    let args = ["--samples", "72", "--fingers", "3", "--mu", "0.3", "--radius", "7", "-o", s(&gmap)];
    ok(&[&["generate", "--shape", "data/part.csv"][..], &args].concat());
    gmap
}

#[test]
fn plan_refuses_bad_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_maps(dir.path());
    let plan = |extra: &[&str], needles: &[&str]| {
        fails(&[&["plan", s(&gmap)][..], extra].concat(), needles, &["panicked"]);
    };
    plan(&["--rotate", "90", "--fingers", "4"], &["--fingers", "K = 3"]);
    plan(&["--rotate", "90", "--fingers", "1"], &["--fingers", "2..=4"]);
    for w in ["0", "--weight=-1", "NaN", "inf", "0.99"] {
        let w = if w.starts_with("--") { vec![w] } else { vec!["--weight", w] };
        plan(&[&["--rotate", "90"][..], &w].concat(), &["invalid --weight", "≥ 1"]);
    }
    for r in ["0", "NaN", "inf", "1e9", "--rotate=-36001"] {
        let r = if r.starts_with("--") { vec![r] } else { vec!["--rotate", r] };
        plan(&r, &["invalid --rotate", "non-zero", "36000"]);
    }
    plan(&["--rotate", "90", "--max-expansions", "0"], &["--max-expansions", "at least 1"]);
    plan(&["--rotate", "90", "--start", "5,5"], &["--start", "5,5", "distinct"]);
    plan(&["--rotate", "90", "--start", "1,2,3,4"], &["--start", "1,2,3,4", "2..=3"]);
    // Indices in the user's own format, not Rust's debug format.
    let err = fails(&["plan", s(&gmap), "--rotate", "90", "--start", "0,999"], &["--start", "0,999", "below 72"], &[]);
    assert!(!err.contains("[0, 999]"), "{err}");
    // Sizes are parsed by clap: usage error, exit 2.
    for m in ["0", "2X", "-5M"] {
        let out = run(&["plan", s(&gmap), "--rotate", "90", &format!("--max-memory={m}")]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "--max-memory {m}: {err}");
        assert!(err.contains("--max-memory") && err.contains(m), "{err}");
    }
    assert!(ok(&["plan", s(&gmap), "--rotate", "90", "--max-memory", "1.5G"]).starts_with("rotate 90°"));
    // On-demand inputs with a map file would be silently ignored: refused.
    plan(&["--rotate", "90", "--mu", "0.5"], &["--mu", "need --on-demand"]);
    plan(&["--rotate", "90", "--adhesion", "5"], &["--adhesion", "need --on-demand"]);
    plan(&["--rotate", "90", "--shape", "ellipse:45,30", "--samples", "60"], &["--shape", "need --on-demand"]);
    let out = run(&["plan", s(&gmap), "--rotate", "90", "--on-demand", "--mu", "0.3", "--radius", "7"]);
    assert_eq!(out.status.code(), Some(2), "{}", String::from_utf8_lossy(&out.stderr));
    let out = run(&["plan", s(&gmap), "--rotate", "90", "--objective", "fewest"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(2) && err.contains("distance") && err.contains("regrasps"), "{err}");
    let json = ok(&["plan", s(&gmap), "--rotate", "400", "--objective", "regrasps", "--json"]);
    let plan: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(plan["search"]["objective"], "regrasps");
}

#[test]
fn budgets_and_impossible_rotations_say_what_happened() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_maps(dir.path());
    let invalid = &["invalid --rotate", "invalid"];
    fails(
        &["plan", s(&gmap), "--rotate", "400", "--max-expansions", "50"],
        &["no plan found within --max-expansions 50", "--weight", "a plan may still exist"],
        invalid,
    );
    fails(
        &["plan", s(&gmap), "--rotate", "400", "--max-memory", "1M"],
        &["no plan found within --max-memory 1 MiB", "--weight"],
        invalid,
    );
    let frictionless = dir.path().join("mu0.gmap");
    let args = ["--samples", "60", "--fingers", "2", "--mu", "0", "--radius", "7", "-o", s(&frictionless)];
    ok(&[&["generate", "--shape", "ellipse:45,30"][..], &args].concat());
    fails(
        &["plan", s(&frictionless), "--rotate", "90"],
        &["no plan exists", "90° is impossible"],
        &["invalid", "--weight"],
    );
}

#[test]
fn plan_prints_sane_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_maps(dir.path());
    // A rotation the start already achieves is refused, not answered with an empty plan.
    for rot in ["--rotate=1e-300", "--rotate=-1e-300"] {
        let msg = fails(&["plan", s(&gmap), rot], &["--rotate", &rot[9..], "goal tolerance"], &[]);
        assert!(msg.lines().all(|l| l.len() < 200) && !msg.contains("-0"), "{msg}");
    }
    // Just beyond it, a plan of whole rolls: short lines, no negative zero anywhere.
    let text = ok(&["plan", s(&gmap), "--rotate=-5.8e-8"]);
    assert!(text.starts_with("rotate -5.8e-8° (reached -"), "{text}");
    assert!(text.lines().all(|l| l.len() < 200) && !text.contains("-0.00"), "{text}");
    // `-o -` is the JSON plan on stdout, once, with or without --json (it parses whole).
    for extra in [&[][..], &["--json"][..]] {
        let out = ok(&[&["plan", s(&gmap), "--rotate", "30", "-o", "-"][..], extra].concat());
        let plan: serde_json::Value = serde_json::from_str(&out).unwrap_or_else(|e| panic!("{e}: {out}"));
        assert_eq!(plan["rotate_deg"], 30.0);
    }
    let text = ok(&["plan", s(&gmap), "--rotate", "0.1234567891"]);
    assert!(text.starts_with("rotate 0.123457° "), "{text}");
}

/// Whether process `pid` has installed a SIGINT handler (Linux: bit 2 of SigCgt).
fn catches_sigint(pid: u32) -> bool {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).unwrap_or_default();
    status
        .lines()
        .find_map(|l| l.strip_prefix("SigCgt:"))
        .and_then(|mask| u64::from_str_radix(mask.trim(), 16).ok())
        .is_some_and(|mask| mask & 0b10 != 0)
}

#[test]
fn plan_stops_on_ctrl_c() {
    // On demand over 20,000 contacts, 3600°: minutes of work.
    let args = ["plan", "--on-demand", "--shape", "data/part.csv", "--samples", "20000", "--mu", "0.3"];
    let mut child = command(&[])
        .args(args)
        .args(["--radius", "7", "--rotate", "3600"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let deadline = Instant::now() + Duration::from_secs(20);
    while !catches_sigint(child.id()) {
        assert!(Instant::now() < deadline, "gaitmap never installed its Ctrl-C handler");
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(500));
    assert!(child.try_wait().unwrap().is_none(), "the plan finished before it could be interrupted");
    assert!(Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap().success());
    let sent = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if sent.elapsed() > Duration::from_secs(2) {
            child.kill().unwrap();
            child.wait().unwrap();
            panic!("gaitmap plan still running 2 s after SIGINT");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let err = std::io::read_to_string(child.stderr.take().unwrap()).unwrap();
    assert_eq!(status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
}

#[test]
fn closed_or_full_stdout_is_handled() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_maps(dir.path());
    let plan = dir.path().join("plan.json");
    ok(&["plan", s(&gmap), "--rotate", "400", "-o", s(&plan)]);
    for args in [
        &["plan", s(&gmap), "--rotate", "400", "--json"][..],
        &["plan", s(&gmap), "--rotate", "400"],
        &["validate-plan", s(&plan), s(&gmap)],
    ] {
        // Quietly: nothing at all on stderr.
        let err = closed_stdout(args);
        assert!(err.is_empty(), "gaitmap {args:?}: {err}");
        full_stdout(args);
    }
}

#[test]
fn validate_plan_rejects_forged_plans() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_maps(dir.path());
    let plan = dir.path().join("plan.json");
    ok(&["plan", s(&gmap), "--rotate", "400", "-o", s(&plan)]);
    let good: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&plan).unwrap()).unwrap();
    let slipping = good["steps"].as_array().unwrap().iter().position(|st| st["slip_deg"].as_f64() > Some(1e-3));
    type Forge = fn(&mut serde_json::Value, usize);
    let forgeries: &[(Forge, &str)] = &[
        (|p, _| p["achieved_deg"] = 99999.0.into(), "achieved_deg is 99999"),
        (|p, _| p["fingers"] = 9.into(), "fingers = 9"),
        (|p, s| p["steps"][s]["slip_deg"] = 0.0.into(), "slip_deg is 0"),
        (|p, _| p["steps"][0]["contacts"][0]["index"] = 1_000_000_000.into(), "1000000000 is out of range"),
        (|p, _| p["steps"][0]["contacts"] = serde_json::json!([]), "no finger touches the object"),
        (|p, _| p["n"] = 71.into(), "plan is for n = 71"),
        (|p, _| p["steps"][0]["action"] = "jump".into(), "unknown variant `jump`"),
    ];
    for (i, (forge, needle)) in forgeries.iter().enumerate() {
        let mut bad = good.clone();
        forge(&mut bad, slipping.unwrap());
        let path = dir.path().join(format!("forged{i}.json"));
        std::fs::write(&path, serde_json::to_string(&bad).unwrap()).unwrap();
        fails(&["validate-plan", s(&path), s(&gmap)], &[s(&path), needle], &[]);
    }
    assert!(ok(&["validate-plan", s(&plan), s(&gmap)]).starts_with("valid: "));
}

/// A FIFO as `-o` is written through, not opened for reading first (which would wait for a
/// writer forever).
#[test]
fn a_fifo_output_is_written_through() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_maps(dir.path());
    let fifo = dir.path().join("plan.fifo");
    assert!(Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    ok(&["plan", s(&gmap), "--rotate", "90", "-o", s(&fifo)]);
    let json: serde_json::Value = serde_json::from_str(&reader.join().unwrap()).unwrap();
    assert_eq!(json["rotate_deg"], 90.0);
}
