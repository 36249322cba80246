//! Running the `gaitmap` binary from tests.

use std::path::Path;
use std::process::{Command, Output, Stdio};

/// A `gaitmap` command run from the repository root.
pub(crate) fn command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_gaitmap"));
    c.args(args).current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

pub(crate) fn gaitmap(args: &[&str]) -> Output {
    command(args).output().unwrap()
}

/// Runs, must succeed; returns stdout.
pub(crate) fn ok(args: &[&str]) -> String {
    let out = gaitmap(args);
    assert!(out.status.success(), "gaitmap {args:?} failed: {}", String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// Runs and fails (exit 1) with a message on stderr containing every one of `needles`, no
/// panic. Returns stderr.
pub(crate) fn fails(args: &[&str], needles: &[&str]) -> String {
    let out = gaitmap(args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "gaitmap {args:?} should fail");
    assert_eq!(out.status.code(), Some(1), "gaitmap {args:?}: {err}");
    assert!(!err.contains("panicked"), "gaitmap {args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "gaitmap {args:?}: stderr lacks '{n}': {err}");
    }
    err
}

pub(crate) fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// `gaitmap generate` over `source` (`--shape SPEC --samples N` or `--contacts FILE`) with
/// `fingers`, `mu` and finger `radius`, then `rest` (e.g. `-o FILE`).
pub(crate) fn generate_args<'a>(
    source: &[&'a str],
    fingers: &'a str,
    mu: &'a str,
    radius: &'a str,
    rest: &[&'a str],
) -> Vec<&'a str> {
    let physics = ["--fingers", fingers, "--mu", mu, "--radius", radius];
    [&["generate"][..], source, &physics, rest].concat()
}

/// Run with stdout a pipe whose read end is closed before the command writes (as `| head -1`
/// does once it has its line): exit 0, no panic. Returns stderr.
pub(crate) fn closed_stdout(args: &[&str]) -> String {
    let mut child = command(args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "gaitmap {args:?} into a closed pipe: {err}");
    assert!(!err.contains("panicked"), "gaitmap {args:?}: {err}");
    err
}

/// Run with stdout on /dev/full: exit 1 naming stdout and the cause, no panic.
pub(crate) fn full_stdout(args: &[&str]) {
    let full = std::fs::OpenOptions::new().write(true).open("/dev/full").unwrap();
    let out = command(args).stdout(full).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "gaitmap {args:?} on a full disk: {err}");
    assert!(err.contains("<stdout>") && err.contains("No space left"), "gaitmap {args:?}: {err}");
    assert!(!err.contains("panicked"), "gaitmap {args:?}: {err}");
}
