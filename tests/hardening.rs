//! Hostile use through the command line: outputs that must never destroy a user's file,
//! signals, unbounded inputs, degenerate contours and out-of-range numbers (issue 8).

use crate::cli_util::{closed_stdout, command, fails, full_stdout, gaitmap, generate_args, ok, s};
use gaitmap::backend::Cpu;
use gaitmap::generate::{generate, Request};
use gaitmap::model::{shape::Shape, Object, Params, Physics};
use gaitmap::store::{MapFile, Output};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// The bundled part sampled at 40 points into `dir/in.csv`.
fn part_csv(dir: &Path) -> PathBuf {
    let csv = dir.join("in.csv");
    ok(&["sample", "--shape", "data/part.csv", "--samples", "40", "--radius", "7", "-o", s(&csv)]);
    csv
}

/// Three-finger maps of `part_csv` in `dir/m.gmap`.
fn part_map(dir: &Path) -> PathBuf {
    let csv = part_csv(dir);
    let gmap = dir.join("m.gmap");
    let args = ["generate", "--contacts", s(&csv), "--fingers", "3", "--mu", "0.3", "--radius", "7"];
    ok(&[&args[..], &["--backend", "cpu", "-o", s(&gmap)]].concat());
    gmap
}

fn temp_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with(".gaitmap-"))
        .collect()
}

#[cfg(unix)]
fn mode(p: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(p).unwrap().permissions().mode() & 0o777
}

#[test]
fn output_equal_to_an_input_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    let csv = dir.path().join("in.csv");
    let poly = dir.path().join("poly.csv");
    std::fs::copy("data/part.csv", &poly).unwrap();
    let hard = dir.path().join("hard.csv");
    std::fs::hard_link(&csv, &hard).unwrap();
    let soft = dir.path().join("soft.csv");
    std::os::unix::fs::symlink(&csv, &soft).unwrap();
    let before: Vec<Vec<u8>> = [&csv, &gmap, &poly].iter().map(|p| std::fs::read(p).unwrap()).collect();
    let physics = ["--fingers", "3", "--mu", "0.3", "--radius", "7"];
    for out in [&csv, &hard, &soft] {
        fails(
            &[&["generate", "--contacts", s(&csv)], &physics[..], &["-o", s(out)]].concat(),
            &["same file as the input"],
        );
    }
    fails(&["sweep", "--contacts", s(&csv), "--radius", "7", "--mu", "0.3", "-o", s(&csv)], &["same file"]);
    fails(
        &["sweep", "--contacts", s(&csv), "--radius", "7", "--mu", "0.3", "-o", "x.csv", "--plot", s(&csv)],
        &["same"],
    );
    fails(&["sample", "--shape", s(&poly), "--samples", "30", "--radius", "7", "-o", s(&poly)], &["same file"]);
    fails(&["plan", s(&gmap), "--rotate", "20", "-o", s(&gmap)], &["same file"]);
    fails(&["render", s(&gmap), "--map", "M2", "-o", s(&gmap)], &["same file"]);
    let after: Vec<Vec<u8>> = [&csv, &gmap, &poly].iter().map(|p| std::fs::read(p).unwrap()).collect();
    assert!(before == after, "an input was modified");
    assert!(temp_files(dir.path()).is_empty());
}

#[cfg(unix)]
#[test]
fn special_read_only_and_linked_outputs_are_handled() {
    use std::os::unix::fs::{FileTypeExt, PermissionsExt};
    let dir = tempfile::tempdir().unwrap();
    let sample = |out: &Path| -> Vec<String> {
        ["sample", "--shape", "circle:50", "--samples", "12", "--radius", "5", "-o", s(out)].map(String::from).to_vec()
    };
    let run = |args: &[String]| ok(&args.iter().map(String::as_str).collect::<Vec<_>>());
    // Character devices and FIFOs are written through, never replaced.
    run(&sample(Path::new("/dev/null")));
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    fails(
        &generate_args(&["--shape", "circle:50", "--samples", "12"], "2", "0.3", "5", &["-o", "/dev/null"]),
        &["character device", "regular file"],
    );
    let fifo = dir.path().join("fifo");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    run(&sample(&fifo));
    assert!(reader.join().unwrap().starts_with("s,x,y,nx,ny"));
    // /dev/stdout when stdout is a pipe (the test captures it): standard output, the pipe.
    assert!(run(&sample(Path::new("/dev/stdout"))).starts_with("s,x,y,nx,ny"));
    // `-` is standard output, whatever it is, and no file named "-" appears; map files refuse it.
    let here = std::env::current_dir().unwrap().join("-");
    assert!(!here.exists());
    assert!(run(&sample(Path::new("-"))).starts_with("s,x,y,nx,ny"));
    assert!(!here.exists(), "`-o -` wrote a file named '-'");
    let gmap = part_map(dir.path());
    fails(&["export", s(&gmap), "--npy", "-"], &["standard output", "folder"]);
    fails(&["plan", s(&gmap), "--rotate", "30", "--render", "-"], &["standard output", "folder"]);
    assert!(!here.exists(), "a folder named '-' was made");
    fails(
        &generate_args(&["--shape", "circle:50", "--samples", "12"], "2", "0.3", "5", &["-o", "-"]),
        &["standard output", "regular file"],
    );
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo());
    // Standard output redirected to a file (`-o /dev/stdout >> log`) is appended to, never
    // renamed over; other descriptors open on files are refused; `-o - >> input` is refused.
    let log = dir.path().join("log");
    std::fs::write(&log, "kept\n").unwrap();
    let appending = || std::fs::OpenOptions::new().append(true).open(&log).unwrap();
    let status = |args: &[&str], out: std::fs::File| command(args).stdout(out).status().unwrap();
    let to_stdout = sample(Path::new("/dev/stdout"));
    assert!(status(&to_stdout.iter().map(String::as_str).collect::<Vec<_>>(), appending()).success());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.starts_with("kept\ns,x,y,nx,ny") && text.lines().count() == 14, "{text}");
    let gmap_args =
        generate_args(&["--shape", "circle:50", "--samples", "12"], "2", "0.3", "5", &["-o", "/dev/stdout"]);
    assert!(!status(&gmap_args, appending()).success());
    let input = dir.path().join("in.csv");
    std::fs::copy("data/part.csv", &input).unwrap();
    let appending_input = std::fs::OpenOptions::new().append(true).open(&input).unwrap();
    let input_args = ["sample", "--shape", s(&input), "--samples", "5", "--radius", "1", "-o", "-"];
    assert!(!status(&input_args, appending_input).success());
    assert_eq!(std::fs::read(&input).unwrap(), std::fs::read("data/part.csv").unwrap());
    assert_eq!(std::fs::read_to_string(&log).unwrap(), text, "a refused run changed the file");
    // However /dev/stdout is spelt or linked, it is standard output; a closed descriptor is
    // refused before any work.
    let stdout_link = dir.path().join("stdout.csv");
    std::os::unix::fs::symlink("/dev/stdout", &stdout_link).unwrap();
    for spelt in [Path::new("//dev/./stdout"), Path::new("/proc/self/../thread-self/fd/1"), &stdout_link] {
        let before = std::fs::read_to_string(&log).unwrap();
        assert!(status(&sample(spelt).iter().map(String::as_str).collect::<Vec<_>>(), appending()).success());
        let after = std::fs::read_to_string(&log).unwrap();
        assert!(after.starts_with(&before) && after.len() > before.len(), "{}: {after}", spelt.display());
        let gmap_args = generate_args(&["--shape", "circle:50", "--samples", "12"], "2", "0.3", "5", &["-o", s(spelt)]);
        assert!(!status(&gmap_args, appending()).success());
        assert_eq!(std::fs::read_to_string(&log).unwrap(), after, "{}: a map file reached the log", spelt.display());
    }
    fails(
        &sample(Path::new("/dev/fd/9")).iter().map(String::as_str).collect::<Vec<_>>(),
        &["descriptor 9", "not open"],
    );
    let plot = dir.path().join("plot.svg");
    std::os::unix::fs::symlink("/dev/stdout", &plot).unwrap();
    fails(
        &["sweep", "--contacts", s(&input), "--radius", "7", "--mu", "0.3", "-o", "-", "--plot", s(&plot)],
        &["standard output", "give one of them a file"],
    );
    let text = std::fs::read_to_string(&log).unwrap();
    let args = sample(Path::new("/proc/self/fd/0"));
    let out = command(&args.iter().map(String::as_str).collect::<Vec<_>>())
        .stdin(std::fs::File::open(&log).unwrap())
        .output()
        .unwrap();
    assert!(String::from_utf8_lossy(&out.stderr).contains("descriptor 0, open on a regular file"));
    assert_eq!(std::fs::read_to_string(&log).unwrap(), text, "a refused run changed the file");
    // Read-only files need --force, and keep their mode; other modes are kept too.
    let ro = dir.path().join("ro.csv");
    std::fs::write(&ro, "keep me").unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o444)).unwrap();
    fails(&sample(&ro).iter().map(String::as_str).collect::<Vec<_>>(), &["read-only", "--force"]);
    assert_eq!(std::fs::read_to_string(&ro).unwrap(), "keep me");
    run(&[sample(&ro), vec!["--force".into()]].concat());
    assert!(std::fs::read_to_string(&ro).unwrap().starts_with("s,x,y"));
    assert_eq!(mode(&ro), 0o444);
    let private = dir.path().join("private.csv");
    std::fs::write(&private, "old").unwrap();
    std::fs::set_permissions(&private, std::fs::Permissions::from_mode(0o600)).unwrap();
    run(&sample(&private));
    assert_eq!(mode(&private), 0o600);
    // A symbolic link is followed: the file it names is replaced, the link stays.
    let target = dir.path().join("target.csv");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.csv");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    run(&sample(&link));
    assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
    assert!(std::fs::read_to_string(&target).unwrap().starts_with("s,x,y"));
    // Folders and missing folders are refused.
    fails(&sample(dir.path()).iter().map(String::as_str).collect::<Vec<_>>(), &["is a folder"]);
    fails(&sample(&dir.path().join("no/such.csv")).iter().map(String::as_str).collect::<Vec<_>>(), &["does not exist"]);
    assert!(temp_files(dir.path()).is_empty());
}

/// The host part of temporary file names.
fn host() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname").unwrap().trim().replace(['/', '@'], "_")
}

#[cfg(target_os = "linux")]
#[test]
fn stale_temporary_files_of_dead_processes_are_removed() {
    let dir = tempfile::tempdir().unwrap();
    let mut child = std::process::Command::new("true").spawn().unwrap();
    let dead = child.id();
    child.wait().unwrap();
    let host = host();
    let stale = format!(".gaitmap-{dead}@{host}@abc123.tmp");
    let alive = format!(".gaitmap-{}@{host}@abc123.tmp", std::process::id());
    let elsewhere = format!(".gaitmap-{dead}@some-other-node@abc123.tmp");
    for name in [&stale, &alive, &elsewhere] {
        std::fs::write(dir.path().join(name), "partial").unwrap();
    }
    let out = gaitmap(&[
        "sample",
        "--shape",
        "circle:5",
        "--samples",
        "12",
        "--radius",
        "1",
        "-o",
        s(&dir.path().join("c.csv")),
    ]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("which has ended"));
    let mut left = temp_files(dir.path());
    left.sort();
    let mut expect = vec![alive, elsewhere];
    expect.sort();
    assert_eq!(left, expect);
}

/// Wait for `child` at most `limit`; its exit code, or None (and the child killed).
fn wait_for(child: &mut std::process::Child, limit: Duration) -> Option<i32> {
    let start = Instant::now();
    while start.elapsed() < limit {
        if let Some(status) = child.try_wait().unwrap() {
            return status.code();
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    None
}

fn signal(child: &std::process::Child, sig: &str) {
    assert!(std::process::Command::new("kill").args([sig, &child.id().to_string()]).status().unwrap().success());
}

#[cfg(unix)]
#[test]
fn sigint_and_sigterm_stop_generate_and_keep_only_its_journal() {
    let mut backends = vec!["reference", "cpu"];
    if !gaitmap::backend::adapters().is_empty() {
        backends.push("gpu"); // lavapipe in CI: slow, so its tiles must be short too
    }
    for (sig, backend) in ["-INT", "-TERM"].iter().flat_map(|s| backends.iter().map(move |b| (*s, *b))) {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("big.gmap");
        let samples = if backend == "cpu" { "1200" } else { "600" };
        let mut child = command(&generate_args(
            &["--shape", "circle:50", "--samples", samples],
            "3",
            "0.3",
            "2",
            &["--backend", backend, "-o", s(&out)],
        ))
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
        let (partial, journal) = (dir.path().join("big.gmap.partial"), dir.path().join("big.gmap.journal"));
        let start = Instant::now();
        while !journal.exists() && start.elapsed() < Duration::from_secs(20) {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert!(journal.exists(), "generate never started writing");
        std::thread::sleep(Duration::from_millis(200));
        assert!(child.try_wait().unwrap().is_none(), "{backend} finished too fast to test");
        signal(&child, sig);
        // Within 3 s even on a loaded 2-core machine (a tile of lavapipe work takes well under 1 s alone).
        assert_eq!(wait_for(&mut child, Duration::from_secs(3)), Some(130), "{sig} {backend}: not stopped within 3 s");
        // The work done stays for --resume (tests/shard.rs); nothing else is left, and the
        // output is not written.
        assert!(temp_files(dir.path()).is_empty(), "{sig} left {:?}", temp_files(dir.path()));
        assert!(!out.exists());
        assert!(partial.exists());
        let kept: serde_json::Value = serde_json::from_slice(&std::fs::read(&journal).unwrap()).unwrap();
        assert!(kept["done"].as_u64().is_some(), "{kept}");
    }
}

#[cfg(unix)]
#[test]
fn interrupts_stop_sample_and_list_promptly() {
    let dir = tempfile::tempdir().unwrap();
    // A long sampling: interrupted within a second, nothing written.
    let csv = dir.path().join("fine.csv");
    let mut child =
        command(&["sample", "--shape", "fourier:50,0.1,0.1", "--samples", "3000000", "--radius", "1", "-o", s(&csv)])
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    assert!(child.try_wait().unwrap().is_none(), "sampling finished too fast to test");
    signal(&child, "-INT");
    assert_eq!(wait_for(&mut child, Duration::from_secs(1)), Some(130));
    assert!(!csv.exists() && temp_files(dir.path()).is_empty());
    // `list` blocked on a full pipe that nobody reads stops on SIGTERM.
    let gmap = dir.path().join("dense.gmap");
    ok(&generate_args(
        &["--shape", "data/part.csv", "--samples", "150"],
        "3",
        "0.5",
        "7",
        &["--backend", "cpu", "-o", s(&gmap)],
    ));
    let mut child = command(&["list", s(&gmap), "--map", "D3"]).stdout(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    signal(&child, "-TERM");
    let mut stdout = child.stdout.take().unwrap();
    let drain = std::thread::spawn(move || std::io::copy(&mut stdout, &mut std::io::sink()).unwrap());
    assert_eq!(wait_for(&mut child, Duration::from_secs(1)), Some(130));
    drain.join().unwrap();
}

#[test]
fn export_is_atomic_and_never_clobbers() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    let out = dir.path().join("npy");
    ok(&["export", s(&gmap), "--npy", s(&out)]);
    assert!(out.join("meta.json").exists() && out.join("D3.npy").exists());
    fails(&["export", s(&gmap), "--npy", s(&out)], &["already exists", "--force"]);
    std::fs::write(out.join("M9.npy"), "an old export's map").unwrap();
    ok(&["export", s(&gmap), "--npy", s(&out), "--force"]);
    assert!(out.join("meta.json").exists() && !out.join("M9.npy").exists());
    // --force replaces only a folder of export's own files: anything else stays.
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    fails(&["export", s(&gmap), "--npy", s(&out), "--force"], &["holds notes.txt", "does not write"]);
    assert_eq!(std::fs::read_to_string(out.join("notes.txt")).unwrap(), "mine");
    fails(&["export", s(&gmap), "--npy", s(&gmap)], &["not a folder"]);
    assert!(temp_files(dir.path()).is_empty());
}

#[test]
fn oversized_outputs_and_inputs_are_refused_up_front() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("huge.gmap");
    // About 6.7 TB of maps: more than any test machine's disk.
    fails(
        &generate_args(&["--shape", "circle:50", "--samples", "4000"], "4", "0.3", "1", &["-o", s(&out)]),
        &["needs", "TiB", "free"],
    );
    assert!(!out.exists() && temp_files(dir.path()).is_empty());
    // Too large to store at all: refused before sampling ten million contacts.
    let start = Instant::now();
    fails(
        &generate_args(&["--shape", "circle:50", "--samples", "10000000"], "4", "0.3", "1", &["-o", s(&out)]),
        &["over 10000000 contacts would take", "at most"],
    );
    assert!(start.elapsed() < Duration::from_secs(5), "the size check came after sampling");
    // Endless or binary input.
    let physics = ["--fingers", "3", "--mu", "0.3", "--radius", "7", "-o", s(&out)];
    fails(&[&["generate", "--contacts", "/dev/zero"], &physics[..]].concat(), &["/dev/zero:1: holds NUL bytes"]);
    let long = dir.path().join("long.csv");
    std::fs::write(&long, format!("x,y\n{}", "1".repeat(70_000))).unwrap();
    fails(
        &["sample", "--shape", s(&long), "--samples", "9", "--radius", "1", "-o", s(&out)],
        &["long.csv:2: line longer than"],
    );
}

#[test]
fn degenerate_and_extreme_contours_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&str, &str, &[&str])] = &[
        ("collinear.csv", "x,y\n0,0\n1,0\n2,0\n", &["encloses no area"]),
        ("flat.svg", r#"<svg><path d="M 0 0 L 100 0 L 50 0 Z"/></svg>"#, &["encloses no area"]),
        ("huge.csv", "x,y\n0,0\n1e200,0\n0,1\n", &["vertex 2", "outside"]),
        ("tiny.csv", "x,y\n0,0\n1e-300,0\n0,1e-300\n", &["extent"]),
        ("open.svg", r#"<svg><path d="M 0 0 L 100 0 L 50 80"/></svg>"#, &["open", "Z"]),
        (
            "two.svg",
            r#"<svg><path d="M 0 0 L 9 0 L 5 8 Z"/><path d="M 0 0 L 1 0 L 0 1 Z"/></svg>"#,
            &["2 <path> elements"],
        ),
        ("bowtie.csv", "x,y\n0,0\n10,10\n10,0\n0,10\n", &["intersects itself"]),
        ("arc.svg", r#"<svg><path d="M0 0 A 1e15 1e15 0 0 1 10 0 L 10 10 Z"/></svg>"#, &["1e15", "arc radii"]),
    ];
    for (name, text, needles) in cases {
        let path = dir.path().join(name);
        std::fs::write(&path, text).unwrap();
        fails(&["sample", "--shape", s(&path), "--samples", "20", "--radius", "1", "-o", "/dev/null"], needles);
    }
    let long = format!("fourier:50{}", ",0.001".repeat(20000));
    for (spec, needles) in [
        ("superellipse:50,30,1000", &["[1, 100]"][..]),
        ("circle:1e200", &["outside |x|, |y|"][..]),
        ("circle:1e-308", &["extent"][..]),
        (long.as_str(), &["characters)"][..]),
    ] {
        fails(&["sample", "--shape", spec, "--samples", "20", "--radius", "1e-3", "-o", "/dev/null"], needles);
        let out = gaitmap(&["sample", "--shape", spec, "--samples", "20", "--radius", "1e-3", "-o", "/dev/null"]);
        assert!(out.stderr.len() < 1000, "{} bytes of message", out.stderr.len());
    }
}

#[test]
fn contact_sets_that_lie_are_rejected_and_a_bom_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    let csv = part_csv(dir.path());
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect();
    let write = |name: &str, f: &dyn Fn(usize, &mut Vec<String>)| {
        let mut out = String::from("s,x,y,nx,ny,reachable,kappa\n");
        for (i, r) in rows.iter().enumerate() {
            let mut r = r.clone();
            f(i, &mut r);
            out += &(r.join(",") + "\n");
        }
        let p = dir.path().join(name);
        std::fs::write(&p, out).unwrap();
        p
    };
    let negate = |v: &str| format!("{}", -v.parse::<f64>().unwrap());
    let inward = write("inward.csv", &|_, r| {
        r[3] = negate(&r[3]);
        r[4] = negate(&r[4]);
    });
    let huge = write("huge.csv", &|i, r| {
        if i == 5 {
            r[1] = "1e200".into();
        }
    });
    for (file, needles) in [(&inward, &["point into the part"][..]), (&huge, &["contact 5", "outside"][..])] {
        fails(
            &["generate", "--contacts", s(file), "--fingers", "2", "--mu", "0.3", "--radius", "7", "-o", "/dev/null"],
            needles,
        );
    }
    let bom = dir.path().join("bom.csv");
    std::fs::write(&bom, format!("\u{feff}{text}")).unwrap();
    let gmap = dir.path().join("bom.gmap");
    ok(&["generate", "--contacts", s(&bom), "--fingers", "2", "--mu", "0.3", "--radius", "7", "-o", s(&gmap)]);
}

#[test]
fn forces_and_sizes_outside_the_documented_range_are_rejected() {
    let base = ["generate", "--shape", "circle:50", "--samples", "24", "--fingers", "2"];
    let run = |extra: &[&str], needles: &[&str]| fails(&[&base[..], extra, &["-o", "/dev/null"]].concat(), needles);
    run(&["--mu", "0.3", "--radius", "5", "--adhesion", "1e154"], &["--adhesion", "outside"]);
    run(&["--mu", "0.3", "--radius", "5", "--wext", "1e200,0,0"], &["--wext", "outside"]);
    run(&["--mu", "0.3", "--radius", "5", "--wext", "0,0,1e-300"], &["--wext", "torque"]);
    run(&["--mu", "0.3", "--radius", "1e-300"], &["--radius"]);
    run(&["--mu", "1e300", "--radius", "5"], &["--mu"]);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("w.gmap");
    ok(&[&base[..], &["--mu", "0.3", "--radius", "5", "--wext", "1e-3,0,0", "-o", s(&out)]].concat());
}

/// The bit positions of map `name` in a map file: (offset of its words, bit count).
fn map_words(bytes: &[u8], name: &str) -> (usize, u64) {
    let u64_at = |at: usize| u64::from_le_bytes(bytes[at..at + 8].try_into().unwrap());
    let count = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    let table = u64_at(32) as usize;
    (0..count)
        .map(|i| table + 48 * i)
        .find(|&e| format!("{}{}", bytes[e] as char, bytes[e + 1]) == name)
        .map(|e| (u64_at(e + 32) as usize, u64_at(e + 8)))
        .unwrap()
}

#[test]
fn no_verify_never_shows_impossible_counts_or_tuples() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    let mut bytes = std::fs::read(&gmap).unwrap();
    let (m1, m1_bits) = map_words(&bytes, "M1");
    assert_eq!(m1_bits, 40);
    bytes[m1 + 7] = 0xff; // bits 56..63 of M1: padding past bit 40
    let (d2, _) = map_words(&bytes, "D2");
    let bit = 7 * 40 + 7; // (R = {7}, ρ = 7): ρ ∈ R, never a member
    bytes[d2 + bit / 8] |= 1 << (bit % 8);
    std::fs::write(&gmap, &bytes).unwrap();
    fails(&["stats", s(&gmap)], &["corrupted"]);
    let stats: serde_json::Value = serde_json::from_str(&ok(&["stats", s(&gmap), "--json", "--no-verify"])).unwrap();
    assert!(stats["counts"]["M1"].as_u64().unwrap() <= 40);
    let list = ok(&["list", s(&gmap), "--map", "D2", "--no-verify"]);
    assert!(!list.lines().any(|l| l == "7 7"));
}

#[cfg(unix)]
#[test]
fn stdout_errors_are_reported_and_closed_pipes_are_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    let csv = dir.path().join("in.csv");
    let bench = ["bench", "--contacts", s(&csv), "--fingers", "2", "--mu", "0.3", "--radius", "7", "--seconds", "0.1"];
    let commands: [&[&str]; 8] = [
        &["--help"],
        &["plan", "--help"],
        &["stats", s(&gmap)],
        &["stats", s(&gmap), "--json"],
        &["list", s(&gmap), "--map", "M2"],
        &["adapters"],
        &bench,
        &[&bench[..], &["--json"]].concat(),
    ];
    for args in commands {
        full_stdout(args);
        closed_stdout(args);
    }
    // A standard output open for reading only takes nothing: an error, not a silent success.
    let sample = ["sample", "--shape", "circle:9", "--samples", "9", "--radius", "1", "-o", "-"];
    let silent: [&[&str]; 5] = [&["stats", s(&gmap)], &sample, &["--help"], &["--version"], &["adapters"]];
    for args in silent {
        let read_only = std::fs::File::open(&gmap).unwrap();
        let out = command(args).stdout(read_only).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.code() == Some(1) && err.contains("open for reading only"), "{args:?}: {err}");
    }
    // Nor does one closed at the start (`>&-`), which Rust's runtime fills with /dev/null (told
    // apart on Linux only).
    #[cfg(target_os = "linux")]
    for args in silent {
        let out = std::process::Command::new("sh")
            .args(["-c", "\"$0\" \"$@\" >&-", env!("CARGO_BIN_EXE_gaitmap")])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.code() == Some(1) && err.contains("is closed"), "{args:?} >&-: {err}");
    }
    // An output file that standard output is open on too would swallow the printed lines.
    let plan = dir.path().join("plan.json");
    std::fs::write(&plan, "{}").unwrap();
    let onto = std::fs::OpenOptions::new().append(true).open(&plan).unwrap();
    let out = command(&["plan", s(&gmap), "--rotate", "30", "-o", s(&plan)]).stdout(onto).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.code() == Some(1) && err.contains("also where standard output goes"), "{err}");
    assert_eq!(std::fs::read_to_string(&plan).unwrap(), "{}");
    // A usage error keeps its status when stderr cannot take it.
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    assert_eq!(command(&["no-such-command"]).stderr(full).status().unwrap().code(), Some(2));
    // Printing onto a file the command reads is refused, and the file is unchanged.
    let before = std::fs::read(&gmap).unwrap();
    for args in [&["stats", s(&gmap)][..], &["list", s(&gmap), "--map", "M2"], &["plan", s(&gmap), "--rotate", "30"]] {
        let onto = std::fs::OpenOptions::new().append(true).open(&gmap).unwrap();
        let out = command(args).stdout(onto).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success() && err.contains("same file as the input"), "{args:?}: {err}");
    }
    assert_eq!(std::fs::read(&gmap).unwrap(), before);
}

#[test]
fn maps_reopen_and_agree_across_the_documented_length_range() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for scale in [1e-7, 1.0, 1e7] {
        let contacts = Shape::parse(&format!("circle:{}", 50.0 * scale)).unwrap().sample(30, 5.0 * scale).unwrap();
        let params =
            Params { mu: 0.3, pull_off: 0.0, adhesion_model: Default::default(), wext: [0.0; 3], radius: 5.0 * scale };
        let object = Object::Plane(contacts.clone());
        let req = Request { object: &object, physics: Physics::Plane(params), fingers: 3, shape: None, origin: None };
        let path = dir.path().join(format!("{scale}.gmap"));
        generate(&req, &Cpu::new(), &Output::new(&path, &[], false).unwrap(), &|_| {}, &AtomicBool::new(false))
            .unwrap();
        let file = MapFile::open(&path, true).unwrap();
        let words: Vec<Vec<u32>> = file.entries().iter().map(|e| file.map(e.id).unwrap().words.to_vec()).collect();
        files.push(words);
    }
    assert!(files.windows(2).all(|w| w[0] == w[1]), "maps change with the unit of length");
}

#[test]
fn flags_that_would_be_ignored_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    let png = dir.path().join("m.png");
    fails(&["render", s(&gmap), "--map", "M2", "--fixed", "3", "-o", s(&png)], &["--fixed", "does not apply to M2"]);
    fails(&["render", s(&gmap), "--map", "D3", "--fixed", "3", "-o", s(&png)], &["--fixed"]);
    fails(&["render", s(&gmap), "--map", "M3", "--fixed", "3", "--removed", "4", "-o", s(&png)], &["--removed"]);
    let csv = dir.path().join("in.csv");
    let x = dir.path().join("x.gmap");
    let out = gaitmap(&generate_args(&["--contacts", s(&csv), "--samples", "9"], "2", "0.3", "7", &["-o", s(&x)]));
    assert_eq!(out.status.code(), Some(2), "--samples with --contacts: {}", String::from_utf8_lossy(&out.stderr));
    fails(&["sweep", "--contacts", s(&csv), "--radius", "7", "--mu", "0:1:100000000", "-o", "/dev/null"], &["COUNT"]);
    fails(
        &[
            "sweep",
            "--contacts",
            s(&csv),
            "--radius",
            "7",
            "--mu",
            "0:1:200",
            "--adhesion",
            "0:1:200",
            "-o",
            "/dev/null",
        ],
        &["pairs"],
    );
    assert!(!png.exists() && !x.exists());
}

#[test]
fn folders_written_as_a_whole_never_delete_inputs() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    // export --force onto the folder that holds the input, or onto the current folder.
    let out = dir.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let inside = out.join("m.gmap");
    std::fs::copy(&gmap, &inside).unwrap();
    fails(&["export", s(&inside), "--npy", s(&out), "--force"], &["holds", "would delete"]);
    assert!(inside.exists());
    let cwd = command(&["export", "m.gmap", "--npy", ".", "--force"]).current_dir(&out).output().unwrap();
    assert_eq!(cwd.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&cwd.stderr).contains("current folder"));
    assert!(temp_files(&out).is_empty() && temp_files(dir.path()).is_empty());
    // plan --render: checked before the search, written as a whole, replaced only with --force.
    let pics = dir.path().join("pics");
    std::fs::create_dir(&pics).unwrap();
    let json_inside = pics.join("plan.json");
    fails(&["plan", s(&gmap), "--rotate", "20", "-o", s(&json_inside), "--render", s(&pics), "--force"], &["holds"]);
    assert!(!json_inside.exists());
    std::fs::write(pics.join("step-099.png"), "stale").unwrap();
    fails(&["plan", s(&gmap), "--rotate", "20", "--render", s(&pics)], &["already exists", "--force"]);
    ok(&["plan", s(&gmap), "--rotate", "20", "--render", s(&pics), "--force"]);
    assert!(pics.join("sheet.png").exists() && !pics.join("step-099.png").exists());
    let holder = dir.path().join("holder");
    std::fs::create_dir(&holder).unwrap();
    std::fs::copy(&gmap, holder.join("sheet.png")).unwrap();
    fails(&["plan", s(&holder.join("sheet.png")), "--rotate", "20", "--render", s(&holder), "--force"], &["holds"]);
    assert_eq!(std::fs::read(holder.join("sheet.png")).unwrap(), std::fs::read(&gmap).unwrap());
    // Two outputs of one command on one path.
    let csv = dir.path().join("in.csv");
    let same = dir.path().join("same.out");
    fails(
        &["sweep", "--contacts", s(&csv), "--radius", "7", "--mu", "0.3", "-o", s(&same), "--plot", s(&same)],
        &["also the output"],
    );
    assert!(!same.exists());
}

#[cfg(unix)]
#[test]
fn odd_inputs_and_flags_get_clear_errors_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    let csv = dir.path().join("in.csv");
    // Map "files" that are folders or FIFOs: no hang.
    fails(&["stats", s(dir.path())], &["is a folder"]);
    let fifo = dir.path().join("fifo.gmap");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    fails(&["stats", s(&fifo)], &["not a regular file"]);
    // Binary plans and contact sets are refused at once, not read to the end.
    fails(&["validate-plan", "/dev/zero", s(&gmap)], &["NUL bytes"]);
    fails(
        &["generate", "--contacts", "/dev/zero", "--fingers", "2", "--mu", "0.3", "--radius", "7", "-o", "/dev/null"],
        &["NUL"],
    );
    // Sweep values: all checked before the first map, negative and infinite ones named.
    let sweep =
        |mu: &str| ["sweep", "--contacts", s(&csv), "--radius", "7", "--mu", mu, "-o", "/dev/null"].map(String::from);
    let run =
        |args: [String; 9], needles: &[&str]| fails(&args.iter().map(String::as_str).collect::<Vec<_>>(), needles);
    run(sweep("0.1,0.2,-1"), &["--mu", "-1"]);
    run(sweep("-1:1:3"), &["--mu", "-1"]);
    run(sweep("0:inf:3"), &["'inf'", "not finite"]);
    fails(
        &["bench", "--contacts", s(&csv), "--fingers", "2", "--mu", "0.3", "--radius", "7", "--seconds", "nan"],
        &["--seconds"],
    );
    fails(
        &["bench", "--contacts", s(&csv), "--fingers", "2", "--mu", "0.3", "--radius", "7", "--maps", "M2,D2,M2"],
        &["--maps", "M2 is named twice"],
    );
    fails(
        &["bench", "--contacts", s(&csv), "--fingers", "2", "--mu", "0.3", "--radius", "7", "--backends", "cpu,cpu"],
        &["--backends", "cpu is named twice"],
    );
    fails(
        &["bench", "--contacts", s(&csv), "--fingers", "2", "--mu", "0.3", "--radius", "7", "--backends", "cpu,x"],
        &["--backends", "'x'"],
    );
    for typo in ["M02", "M+2", "D 3", "M"] {
        assert!(typo.parse::<gaitmap::index::MapId>().is_err(), "{typo}");
    }
    // A folder that takes no file is found before the work, not after it.
    let started = Instant::now();
    fails(
        &["sweep", "--contacts", s(&csv), "--radius", "7", "--mu", "0:1:400", "-o", "/proc/sw.csv"],
        &["no file can be made"],
    );
    assert!(started.elapsed() < Duration::from_secs(20), "the sweep ran before its output was refused");
    fails(&["export", s(&gmap), "--npy", "/proc/npy"], &["no file can be made"]);
    // The documented least radius, 10⁻⁶ L, on a part whose computed L is a hair above 1.
    ok(&["sample", "--shape", "circle:1", "--samples", "20", "--radius", "1e-6", "-o", "/dev/null"]);
    // Extreme values are printed as numbers, not as 300 digits.
    let sweep_tiny = ["sweep", "--contacts", s(&csv), "--radius", "7", "--mu", "1e-300,1e6", "-o", "-"];
    let out = ok(&sweep_tiny);
    assert!(
        out.lines().nth(1).unwrap().starts_with("1e-300,0,") && out.lines().nth(2).unwrap().starts_with("1000000,0,"),
        "{out}"
    );
    fails(
        &generate_args(
            &["--contacts", s(&csv)],
            "2",
            "0.3",
            "7",
            &["--backend", "cpu", "--adapter", "x", "-o", "/dev/null"],
        ),
        &["--adapter"],
    );
    // A small polygon far from the origin gets the right reason; CSS transforms are refused.
    let far = dir.path().join("far.csv");
    std::fs::write(&far, "x,y\n100000000,100000000\n100000001,100000000\n100000001,100000001\n100000000,100000001\n")
        .unwrap();
    fails(
        &["sample", "--shape", s(&far), "--samples", "12", "--radius", "0.01", "-o", "/dev/null"],
        &["move it closer"],
    );
    for svg in [
        r#"<svg><path style="transform: scale(2)" d="M0 0 L10 0 L10 10 L0 10 Z"/></svg>"#,
        r#"<svg><svg x="1000" viewBox="0 0 1 1"><path d="M0 0 L10 0 L10 10 L0 10 Z"/></svg></svg>"#,
    ] {
        let p = dir.path().join("t.svg");
        std::fs::write(&p, svg).unwrap();
        fails(&["sample", "--shape", s(&p), "--samples", "12", "--radius", "0.5", "-o", "/dev/null"], &["transforms"]);
    }
    // Messages quote huge numbers briefly and point at the row that is out of order.
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut rows: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = rows[2].split(',').map(String::from).collect();
    fields[0] = "1e200".into();
    rows[2] = fields.join(",");
    let bad = dir.path().join("bad.csv");
    std::fs::write(&bad, rows.join("\n")).unwrap();
    let out = gaitmap(&generate_args(&["--contacts", s(&bad)], "2", "0.3", "7", &["-o", "/dev/null"]));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("previous row's s = 1e200") && err.len() < 300, "{err}");
}

#[test]
fn a_plan_that_overshoots_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = dir.path().join("n3.gmap");
    ok(&generate_args(&["--shape", "circle:50", "--samples", "3"], "3", "0.3", "2", &["-o", s(&gmap)]));
    let out = gaitmap(&["plan", s(&gmap), "--rotate", "30"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("warning: the plan turns"));
}

#[test]
fn a_part_far_from_the_origin_keeps_its_centroid() {
    let centred = Shape::parse("circle:1").unwrap().sample(1000, 0.1).unwrap();
    let offset = gaitmap::model::Vec2::new(3e5, -2e5);
    let mut far = centred.clone();
    for c in &mut far.contacts {
        c.p += offset;
    }
    let ((o0, l0), (o1, l1)) = (centred.frame(), far.frame());
    assert!((o1 - offset - o0).norm() < 1e-9, "centroid off by {:e}", (o1 - offset - o0).norm());
    assert!((l1 - l0).abs() < 1e-9);
}

#[test]
fn samplings_too_dense_for_memory_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("dense.csv");
    let n = 200_000;
    let mut text = String::from("s,x,y,nx,ny\n");
    for i in 0..n {
        let phi = std::f64::consts::TAU * i as f64 / n as f64;
        text += &format!("{},{},{},{},{}\n", phi, phi.cos(), phi.sin(), phi.cos(), phi.sin());
    }
    std::fs::write(&csv, text).unwrap();
    fails(
        &["plan", "--on-demand", "--contacts", s(&csv), "--mu", "0.3", "--radius", "0.001", "--rotate", "10"],
        &["compatibility matrix", "GiB"],
    );
}

#[cfg(unix)]
#[test]
fn new_outputs_follow_the_umask() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, gmap, npy) = (dir.path().join("u.csv"), dir.path().join("u.gmap"), dir.path().join("u.npy"));
    let bin = env!("CARGO_BIN_EXE_gaitmap");
    let script = format!(
        "umask 077 && {bin} sample --shape circle:9 --samples 12 --radius 1 -o {c} && \
         {bin} generate --contacts {c} --fingers 2 --mu 0.3 --radius 1 -o {g} && {bin} export {g} --npy {n}",
        c = s(&csv),
        g = s(&gmap),
        n = s(&npy)
    );
    assert!(std::process::Command::new("sh").args(["-c", &script]).status().unwrap().success());
    assert_eq!((mode(&csv), mode(&gmap), mode(&npy)), (0o600, 0o600, 0o700));
}

#[test]
fn folder_outputs_handle_links_read_only_modes_and_shared_paths() {
    let dir = tempfile::tempdir().unwrap();
    let gmap = part_map(dir.path());
    let real = dir.path().join("real");
    ok(&["export", s(&gmap), "--npy", s(&real)]);
    let link = dir.path().join("link");
    std::os::unix::fs::symlink(&real, &link).unwrap();
    for spelling in [s(&link).to_string(), format!("{}/", s(&link))] {
        fails(&["export", s(&gmap), "--npy", &spelling, "--force"], &["symbolic link"]);
    }
    let pics = dir.path().join("pics");
    fails(&["plan", s(&gmap), "--rotate", "20", "--render", s(&pics), "-o", s(&pics)], &["is also the output"]);
    let svg = dir.path().join("inf.svg");
    std::fs::write(&svg, r#"<svg><path d="M0 0 L 1e400 0 L 0 10 Z"/></svg>"#).unwrap();
    fails(&["sample", "--shape", s(&svg), "--samples", "9", "--radius", "1", "-o", "/dev/null"], &["holds 1e400"]);
}

/// A read-only folder of gaitmap's own output is replaced with --force by a user who is not
/// root (root may write anything, so the test drops to `nobody` where it can).
#[cfg(target_os = "linux")]
#[test]
fn force_replaces_a_read_only_output_folder() {
    use std::os::unix::fs::PermissionsExt;
    let dir = tempfile::tempdir().unwrap();
    std::fs::set_permissions(dir.path(), std::fs::Permissions::from_mode(0o777)).unwrap();
    let gmap = part_map(dir.path());
    std::fs::set_permissions(&gmap, std::fs::Permissions::from_mode(0o644)).unwrap();
    let is_root = std::fs::read_to_string("/proc/self/status").unwrap().lines().any(|l| l.starts_with("Uid:\t0\t"));
    let drop = is_root && std::process::Command::new("setpriv").arg("--version").output().is_ok();
    if is_root && !drop {
        eprintln!("\n*** root without setpriv: the read-only check below cannot bite (root may write anything) ***\n");
    }
    let run = |args: &[&str]| {
        let mut c = if drop {
            let mut c = std::process::Command::new("setpriv");
            c.args(["--reuid=65534", "--regid=65534", "--clear-groups", env!("CARGO_BIN_EXE_gaitmap")]);
            c
        } else {
            std::process::Command::new(env!("CARGO_BIN_EXE_gaitmap"))
        };
        c.args(args).current_dir(dir.path()).output().unwrap()
    };
    assert!(run(&["export", "m.gmap", "--npy", "out"]).status.success());
    std::fs::set_permissions(dir.path().join("out"), std::fs::Permissions::from_mode(0o555)).unwrap();
    let again = run(&["export", "m.gmap", "--npy", "out", "--force"]);
    assert!(again.status.success(), "{}", String::from_utf8_lossy(&again.stderr));
    assert_eq!(mode(&dir.path().join("out")), 0o555);
    assert!(temp_files(dir.path()).is_empty());
}
