//! Sharded and resumable generation: the cut, `merge`, and `--resume` after interruptions and
//! kills, each checked byte for byte against an unsharded, uninterrupted run.

use crate::cli_util::{command, fails, generate_args, ok, s};
use crate::common::{random_params, random_part};
use gaitmap::backend::{Backend, Cpu, Reference};
use gaitmap::generate::{generate, generate_with, Journaling, Options, Request};
use gaitmap::index::MapId;
use gaitmap::model::solid_shape::SolidShape;
use gaitmap::model::{Model, Object, Physics};
use gaitmap::shard::{plan, ShardSpec};
use gaitmap::store::{merge, MapFile, Output};
use gaitmap::Error;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

fn planar(rng: &mut fastrand::Rng, n: usize, adhesion: bool) -> (Object, Physics) {
    let params = random_params(rng, adhesion, false);
    (Object::Plane(random_part(rng, n, params.radius)), Physics::Plane(params))
}

fn unsharded(req: &Request<'_>, path: &Path) -> Vec<u8> {
    generate(req, &Cpu::new(), &Output::new(path, &[], false).unwrap(), &|_| {}, &AtomicBool::new(false)).unwrap();
    std::fs::read(path).unwrap()
}

fn part(req: &Request<'_>, backend: &dyn Backend, spec: ShardSpec, path: &Path) {
    let options = Options { shard: Some(spec), journal: None };
    generate_with(req, backend, &Output::new(path, &[], false).unwrap(), &options, &|_, _| {}, &AtomicBool::new(false))
        .unwrap();
}

#[test]
fn shards_cover_every_map_once_in_order() {
    let mut rng = fastrand::Rng::with_seed(11);
    for case in 0..6 {
        let n = 20 + rng.usize(..150);
        let (object, physics) = planar(&mut rng, n, case % 2 == 0);
        let fingers = 2 + case % 3;
        let model = Model::new(&object, &physics, None).unwrap();
        for count in [1, 2, 3, 8, 64] {
            let cut = plan(model.view(), fingers, count);
            assert_eq!(cut, plan(model.view(), fingers, count), "the cut is a pure function");
            assert_eq!(cut.len(), count);
            for (m, id) in MapId::all_for(fingers).into_iter().enumerate() {
                let mut next = 0;
                for shard in &cut {
                    let (got, words) = &shard[m];
                    assert_eq!(*got, id);
                    assert_eq!(words.start, next, "{id}: shards in order, no gap or overlap");
                    next = words.end;
                }
                assert_eq!(next, id.word_count(object.len()).unwrap(), "{id} covered");
            }
        }
    }
}

#[test]
fn merged_parts_are_byte_identical_to_an_unsharded_run() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = fastrand::Rng::with_seed(5);
    let sphere = SolidShape::parse("sphere:1").unwrap().sample(30, 0.2).unwrap();
    let solid = gaitmap::model::solid::SolidParams {
        mu: 0.5,
        pull_off: 0.5,
        adhesion_model: Default::default(),
        wext: [0.0; 6],
        radius: 0.2,
        edges: 6,
        torsion: 0.0,
    };
    let cases: Vec<(Object, Physics, usize, usize)> = vec![
        {
            let (o, p) = planar(&mut rng, 90, true);
            (o, p, 3, 5)
        },
        {
            let (o, p) = planar(&mut rng, 70, false);
            (o, p, 3, 3)
        },
        {
            let (o, p) = planar(&mut rng, 36, true);
            (o, p, 4, 4)
        },
        (Object::Space(sphere), Physics::Space(solid), 3, 3),
    ];
    let gpu = crate::parity::gpu();
    let mut backends: Vec<&dyn Backend> = vec![&Reference];
    backends.extend(gpu.as_ref().map(|g| g as &dyn Backend));
    for (c, (object, physics, fingers, count)) in cases.iter().enumerate() {
        let req = Request { object, physics: *physics, fingers: *fingers, shape: None, origin: None };
        let whole = unsharded(&req, &dir.path().join(format!("whole-{c}.gmap")));
        let mut parts: Vec<PathBuf> = (0..*count)
            .map(|index| {
                let path = dir.path().join(format!("part-{c}-{index}.gmap"));
                // The CPU, then the others in turn: any backend fills any shard.
                let cpu = Cpu::new();
                let backend: &dyn Backend = if index % 2 == 0 { &cpu } else { backends[index / 2 % backends.len()] };
                part(&req, backend, ShardSpec { index, count: *count }, &path);
                path
            })
            .collect();
        rng.shuffle(&mut parts);
        let merged = dir.path().join(format!("merged-{c}.gmap"));
        let counts =
            merge(&parts, &Output::new(&merged, &[], false).unwrap(), &|_, _| {}, &AtomicBool::new(false)).unwrap();
        assert_eq!(std::fs::read(&merged).unwrap(), whole, "case {c}: merged file differs");
        let file = MapFile::open(&merged, true).unwrap();
        for (id, members) in counts {
            assert_eq!(members, file.map(id).unwrap().count());
        }
    }
}

/// `generate --shard I/N` over the bundled part, the part's path.
fn cli_part(dir: &Path, index: usize, count: usize, mu: &str) -> PathBuf {
    let path = dir.join(format!("part-{index}-of-{count}-{mu}.gmap"));
    let shard = format!("{index}/{count}");
    let source = ["--shape", "data/part.csv", "--samples", "60", "--adhesion", "1"];
    ok(&generate_args(&source, "3", mu, "7", &["--shard", &shard, "-o", s(&path)]));
    path
}

#[test]
fn merge_refuses_parts_that_do_not_make_one_file() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let parts: Vec<PathBuf> = (0..3).map(|i| cli_part(d, i, 3, "0.3")).collect();
    let out = d.join("m.gmap");
    let (p0, p1, p2) = (s(&parts[0]), s(&parts[1]), s(&parts[2]));
    fails(&["merge", p0, p2, "-o", s(&out)], &["missing shard 1 of 3", "are in no part"]);
    fails(&["merge", p0, p1, p1, p2, "-o", s(&out)], &["shard 1 of 3, and so is", "give each part once"]);
    let other = cli_part(d, 1, 3, "0.5");
    fails(&["merge", p0, s(&other), p2, "-o", s(&out)], &["has other parameters", "\"mu\":0.5"]);
    let four = cli_part(d, 1, 4, "0.3");
    fails(&["merge", p0, s(&four), p2, "-o", s(&out)], &["another shard count"]);
    let whole = d.join("whole.gmap");
    let source = ["--shape", "data/part.csv", "--samples", "60", "--adhesion", "1"];
    ok(&generate_args(&source, "3", "0.3", "7", &["-o", s(&whole)]));
    fails(&["merge", p0, s(&whole), "-o", s(&out)], &["a whole map file, not a part"]);
    fails(&["merge", p0, p1, p2, "-o", p1], &["same file as the input"]);
    // A part whose words were damaged: the merge stops and writes nothing.
    let mut bytes = std::fs::read(&parts[2]).unwrap();
    let at = bytes.len() - 100;
    bytes[at] ^= 0x10;
    let damaged = d.join("damaged.gmap");
    std::fs::write(&damaged, &bytes).unwrap();
    fails(&["merge", p0, p1, s(&damaged), "-o", s(&out)], &["damaged.gmap", "checksum mismatch"]);
    assert!(!out.exists());
    // Every shard must be given, even one that holds no words.
    let many: Vec<PathBuf> = (0..64).map(|i| cli_part(d, i, 64, "0.3")).collect();
    let empty = many.iter().position(|p| MapFile::open(p, true).unwrap().entries().iter().all(|e| e.word_count == 0));
    let empty = empty.expect("64 shards of N = 60 leave some empty");
    let rest: Vec<&str> = many.iter().enumerate().filter(|&(i, _)| i != empty).map(|(_, p)| s(p)).collect();
    let missing = format!("missing shard {empty} of 64");
    fails(&[&["merge"][..], &rest, &["-o", s(&out)]].concat(), &[&missing]);
    // The right parts, in any order, merge into the unsharded file.
    ok(&["merge", p2, p0, p1, "-o", s(&out)]);
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&whole).unwrap());
}

#[test]
fn a_part_is_refused_where_the_whole_file_is_needed() {
    let dir = tempfile::tempdir().unwrap();
    let part = cli_part(dir.path(), 1, 2, "0.3");
    let p = s(&part);
    let png = dir.path().join("m.png");
    let npy = dir.path().join("npy");
    for args in [
        vec!["plan", p, "--rotate", "90"],
        vec!["list", p, "--map", "M2"],
        vec!["render", p, "--map", "M2", "-o", s(&png)],
        vec!["export", p, "--npy", s(&npy)],
    ] {
        fails(&args, &["shard 1 of 2", "gaitmap merge"]);
    }
    let stats = ok(&["stats", p]);
    assert!(stats.contains("a part: shard 1 of 2"), "{stats}");
    let json: serde_json::Value = serde_json::from_str(&ok(&["stats", p, "--json"])).unwrap();
    assert_eq!(json["shard"]["index"], 1);
    assert_eq!(json["shard"]["count"], 2);
    let d3 = json["shard"]["words"]["D3"].as_array().unwrap();
    assert_eq!(d3[1].as_u64().unwrap(), MapId::d(3).word_count(60).unwrap(), "the last shard holds D3's end");
}

#[test]
fn shard_indices_come_from_the_scheduler() {
    let env = |vars: &'static [(&'static str, &'static str)]| {
        move |v: &str| -> Option<String> { vars.iter().find(|(k, _)| *k == v).map(|(_, x)| x.to_string()) }
    };
    assert_eq!(ShardSpec::parse("2/5", env(&[])).unwrap(), ShardSpec { index: 2, count: 5 });
    let slurm = ShardSpec::parse("auto/4", env(&[("SLURM_ARRAY_TASK_ID", "3"), ("SLURM_ARRAY_TASK_COUNT", "4")]));
    assert_eq!(slurm.unwrap(), ShardSpec { index: 3, count: 4 });
    assert_eq!(ShardSpec::parse("auto/8", env(&[("JOB_COMPLETION_INDEX", "7")])).unwrap().index, 7);
    let refused = |text: &str, vars: &'static [(&'static str, &'static str)], needle: &str| {
        let e = ShardSpec::parse(text, env(vars)).unwrap_err().to_string();
        assert!(e.contains("--shard") && e.contains(needle), "{text}: {e}");
    };
    refused("auto/4", &[], "SLURM_ARRAY_TASK_ID or JOB_COMPLETION_INDEX set");
    refused("4/4", &[], "does not exist");
    refused("0/0", &[], "1..=");
    refused("1/x", &[], "whole number");
    refused("3", &[], "I/N");
    refused("auto/4", &[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "1")], "--array=0-3");
    refused("auto/4", &[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_COUNT", "5")], "5 tasks, not 4");
    refused("auto/4", &[("SLURM_ARRAY_TASK_ID", "1"), ("JOB_COMPLETION_INDEX", "2")], "disagree");
    refused("auto/4", &[("JOB_COMPLETION_INDEX", "-1")], "not a whole number");
    refused("auto/4", &[("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_MIN", "one")], "SLURM_ARRAY_TASK_MIN");
}

#[test]
fn interrupted_runs_resume_to_the_same_bytes_on_any_backend() {
    let dir = tempfile::tempdir().unwrap();
    let mut rng = fastrand::Rng::with_seed(3);
    let (object, physics) = planar(&mut rng, 60, true);
    let req = Request { object: &object, physics, fingers: 3, shape: None, origin: None };
    let whole = unsharded(&req, &dir.path().join("whole.gmap"));
    let total = gaitmap::generate::total_bits(60, 3);
    let gpu = crate::parity::gpu();
    let cpu = Cpu::new();
    let mut backends: Vec<&dyn Backend> = vec![&cpu, &Reference];
    backends.extend(gpu.as_ref().map(|g| g as &dyn Backend));
    for seed in 0..6 {
        let path = dir.path().join(format!("r{seed}.gmap"));
        let out = Output::new(&path, &[], false).unwrap();
        let mut from = 0;
        for round in 0.. {
            assert!(round < 50, "seed {seed}: no end after {round} rounds");
            let stop = from + 1 + rng.u64(..total / 3);
            let interrupt = AtomicBool::new(false);
            let progress = |done: u64, _| {
                if done >= stop {
                    interrupt.store(true, Ordering::SeqCst)
                }
            };
            let backend = backends[(round + seed) % backends.len()];
            let journal = Some(Journaling { resume: round > 0, every: Duration::ZERO });
            let options = Options { shard: None, journal };
            match generate_with(&req, backend, &out, &options, &progress, &interrupt) {
                Ok(_) => break,
                Err(Error::Interrupted) => from = stop.min(total - 1),
                Err(e) => panic!("seed {seed} round {round}: {e}"),
            }
            assert!(MapFile::open(&dir.path().join(format!("r{seed}.gmap.partial")), false).is_err());
        }
        assert_eq!(std::fs::read(&path).unwrap(), whole, "seed {seed}");
        for ext in ["gmap.partial", "gmap.journal"] {
            assert!(!dir.path().join(format!("r{seed}.{ext}")).exists(), "{ext} left behind");
        }
    }
}

fn bundled(out: &Path, extra: &[&str]) -> std::process::Command {
    let source = ["--shape", "data/part.csv", "--samples", "500", "--adhesion", "1.5", "--backend", "cpu"];
    let rest = [&["--checkpoint", "0", "-o", s(out)][..], extra].concat();
    let args = generate_args(&source, "3", "0.3", "7", &rest);
    let mut c = command(&args);
    c.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::null());
    c
}

#[test]
fn a_run_killed_at_random_points_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.gmap");
    let start = std::time::Instant::now();
    assert!(bundled(&whole, &[]).status().unwrap().success());
    let took = start.elapsed();
    let expected = std::fs::read(&whole).unwrap();
    let mut rng = fastrand::Rng::with_seed(17);
    let signals = [rustix::process::Signal::KILL, rustix::process::Signal::INT, rustix::process::Signal::TERM];
    let mut resumed = 0;
    for kill in 0..8 {
        let path = dir.path().join(format!("k{kill}.gmap"));
        for round in 0.. {
            assert!(round < 40, "kill {kill}: no end after {round} rounds");
            resumed += dir.path().join(format!("k{kill}.gmap.journal")).exists() as usize;
            let mut child = bundled(&path, if round > 0 { &["--resume"] } else { &[] }).spawn().unwrap();
            std::thread::sleep(took.mul_f64(0.05 + 0.6 * rng.f64()));
            let pid = rustix::process::Pid::from_child(&child);
            let _ = rustix::process::kill_process(pid, signals[rng.usize(..signals.len())]);
            let status = child.wait().unwrap();
            if status.success() {
                break;
            }
        }
        assert_eq!(std::fs::read(&path).unwrap(), expected, "kill {kill}");
    }
    assert!(resumed >= 4, "only {resumed} runs found a journal to resume: the kills came too early or late");
}

#[test]
fn a_kept_run_is_never_silently_discarded_or_trusted() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let csv = d.join("c.csv");
    ok(&["sample", "--shape", "data/part.csv", "--samples", "60", "--radius", "7", "-o", s(&csv)]);
    let (out, partial, journal) = (d.join("x.gmap"), d.join("x.gmap.partial"), d.join("x.gmap.journal"));
    fn command_line<'a>(csv: &'a Path, out: &'a Path, mu: &'a str, extra: &[&'a str]) -> Vec<&'a str> {
        let rest = [&["--backend", "cpu", "-o", s(out)][..], extra].concat();
        generate_args(&["--contacts", s(csv), "--adhesion", "1"], "3", mu, "7", &rest)
    }
    let cli = |mu: &'static str, extra: &[&'static str]| -> Vec<String> {
        command_line(&csv, &out, mu, extra).into_iter().map(String::from).collect()
    };
    let fails =
        |args: Vec<String>, needles: &[&str]| fails(&args.iter().map(String::as_str).collect::<Vec<_>>(), needles);
    let ok = |args: Vec<String>| ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    // The run the CLI would make, stopped after M3 through the library.
    let object = gaitmap::model::contacts_csv::read_any(&csv).unwrap();
    let params = gaitmap::model::Params {
        mu: 0.3,
        pull_off: 1.0,
        adhesion_model: Default::default(),
        wext: [0.0; 3],
        radius: 7.0,
    };
    let req = Request { object: &object, physics: Physics::Plane(params), fingers: 3, shape: None, origin: None };
    let interrupt = AtomicBool::new(false);
    let part = gaitmap::generate::total_bits(60, 3) / 5;
    let options = Options { shard: None, journal: Some(Journaling { resume: false, every: Duration::ZERO }) };
    let dest = Output::new(&out, &[], false).unwrap();
    let stopped = generate_with(
        &req,
        &Reference,
        &dest,
        &options,
        &|done, _| interrupt.store(done >= part, Ordering::SeqCst),
        &interrupt,
    );
    assert!(matches!(stopped, Err(Error::Interrupted)));
    assert!(partial.exists() && journal.exists() && !out.exists());
    fails(vec!["stats".into(), s(&partial).into()], &["wrong magic"]);
    fails(cli("0.3", &[]), &["an interrupted run", "add --resume"]);
    fails(cli("0.5", &["--resume"]), &["other inputs, parameters or shard"]);
    {
        let held = std::fs::File::open(&partial).unwrap();
        rustix::fs::flock(&held, rustix::fs::FlockOperation::NonBlockingLockExclusive).unwrap();
        fails(cli("0.3", &["--resume"]), &["another gaitmap run is writing", "locked"]);
    }
    let kept = std::fs::read(&partial).unwrap();
    let mut damaged = kept.clone();
    let at = damaged.len() - 200; // a word of M3, the last map written (padding follows it)
    damaged[at] ^= 1;
    std::fs::write(&partial, &damaged).unwrap();
    fails(cli("0.3", &["--resume"]), &["does not match its journal's checksum"]);
    assert_eq!(std::fs::read(&partial).unwrap(), damaged, "a refused resume leaves the file as it was");
    std::fs::write(&partial, &kept).unwrap();
    let saved = std::fs::read(&journal).unwrap();
    std::fs::write(&journal, b"{ not a journal").unwrap();
    fails(cli("0.3", &["--resume"]), &["is not a gaitmap journal"]);
    std::fs::write(&journal, &saved).unwrap();
    ok(cli("0.3", &["--resume"]));
    assert!(!partial.exists() && !journal.exists());
    let whole = unsharded(&req, &d.join("whole.gmap"));
    assert_eq!(std::fs::read(&out).unwrap(), whole);
    // A journal whose partial file is gone is a finished run's leftover: removed, not obeyed.
    std::fs::write(&journal, &saved).unwrap();
    ok(cli("0.3", &["--force"]));
    assert!(!journal.exists());
    assert_eq!(std::fs::read(&out).unwrap(), whole);
    // A file of someone else's at the journal's name is kept, and the run refused.
    std::fs::write(&journal, b"my notes").unwrap();
    fails(cli("0.3", &["--force"]), &["is not a gaitmap journal"]);
    assert_eq!(std::fs::read(&journal).unwrap(), b"my notes");
    assert!(!partial.exists(), "the refused run leaves no partial file");
    std::fs::remove_file(&journal).unwrap();
    // A partial file without a journal is no run of gaitmap's: never overwritten, nor a link's
    // target.
    std::fs::write(&partial, b"someone's notes").unwrap();
    fails(cli("0.3", &["--force"]), &["exists without its journal"]);
    std::fs::remove_file(&partial).unwrap();
    let notes = d.join("notes.txt");
    std::fs::write(&notes, b"someone's notes").unwrap();
    std::os::unix::fs::symlink(&notes, &partial).unwrap();
    fails(cli("0.3", &["--force"]), &["follows no symbolic link"]);
    assert_eq!(std::fs::read(&notes).unwrap(), b"someone's notes");
    std::fs::remove_file(&partial).unwrap();
    // A run stopped before its first word leaves nothing to resume.
    let stop = AtomicBool::new(true);
    let again = d.join("again.gmap");
    let r = generate_with(&req, &Cpu::new(), &Output::new(&again, &[], false).unwrap(), &options, &|_, _| {}, &stop);
    assert!(matches!(r, Err(Error::Interrupted)));
    let left: Vec<_> = std::fs::read_dir(d)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("again"))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}
