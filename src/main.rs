//! The `gaitmap` command line: a thin front over the library (see `cli/`).

mod cli;

fn main() {
    std::process::exit(cli::run());
}
