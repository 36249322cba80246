//! The `gaitmap` command line: a thin front over the library (see `cli/`).

mod cli;

/// Runs before Rust's runtime, which would put /dev/null on a closed standard output
/// ([`gaitmap::store::record_stdout_at_start`]).
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".init_array"]
static RECORD_STDOUT: extern "C" fn() = {
    extern "C" fn record() {
        gaitmap::store::record_stdout_at_start();
    }
    record
};

fn main() {
    std::process::exit(cli::run());
}
