//! Running the `gaitmap` binary from tests.

use std::path::Path;
use std::process::{Command, Output};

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

/// Runs and fails with a message on stderr containing every one of `needles`, no panic.
pub(crate) fn fails(args: &[&str], needles: &[&str]) {
    let out = gaitmap(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "gaitmap {args:?} should fail");
    assert_eq!(out.status.code(), Some(1), "gaitmap {args:?}: {err}");
    assert!(!err.contains("panicked"), "gaitmap {args:?} panicked: {err}");
    for n in needles {
        assert!(err.contains(n), "gaitmap {args:?}: stderr lacks '{n}': {err}");
    }
}

pub(crate) fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
