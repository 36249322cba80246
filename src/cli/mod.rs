//! Command-line front (SPEC §6): argument parsing and wiring only; the work is in the library.

mod bench;
mod generate;
mod inspect;
mod plan;
mod render;
mod sample;
mod source;
mod sweep;

use clap::{Parser, Subcommand};
use gaitmap::Error;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C; long jobs poll it between tiles and stop cleanly.
pub(crate) static INTERRUPTED: AtomicBool = AtomicBool::new(false);

#[derive(Parser)]
#[command(
    name = "gaitmap",
    version,
    about = "Equilibrium and re-grasping maps for planning finger gaits with friction and adhesion"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Sample a contour into a contact set (CSV).
    Sample(sample::Args),
    /// Compute the maps M_1..M_K and D_2..D_K into a .gmap file.
    Generate(generate::Args),
    /// Print the member counts of every map of a file.
    Stats(inspect::StatsArgs),
    /// Print every member of one map, one tuple per line.
    List(inspect::ListArgs),
    /// Draw a map slice as a PNG image.
    Render(render::Args),
    /// Export every map as .npy plus a JSON sidecar.
    Export(inspect::ExportArgs),
    /// Time backends side by side on one input.
    Bench(bench::Args),
    /// List the GPU adapters wgpu can see.
    Adapters,
    /// Plan an object rotation by rolling and finger gaiting (A* over the maps).
    Plan(plan::Args),
    /// Replay a plan against a map file and the kinematics.
    ValidatePlan(plan::ValidateArgs),
    /// Member counts against µ or f_po, as CSV and a plot.
    Sweep(sweep::Args),
}

/// Run the command line; returns the process exit status.
pub(crate) fn run() -> i32 {
    let cli = Cli::parse();
    let _ = ctrlc::set_handler(|| INTERRUPTED.store(true, Ordering::Relaxed));
    let result = match cli.command {
        Command::Sample(a) => sample::run(a),
        Command::Generate(a) => generate::run(a),
        Command::Stats(a) => inspect::stats(a),
        Command::List(a) => inspect::list(a),
        Command::Render(a) => render::run(a),
        Command::Export(a) => inspect::export(a),
        Command::Bench(a) => bench::run(a),
        Command::Plan(a) => plan::run(a),
        Command::ValidatePlan(a) => plan::validate(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Adapters => {
            let list = gaitmap::backend::adapters();
            if list.is_empty() {
                println!("no adapters (install a Vulkan driver; apt-get install mesa-vulkan-drivers gives lavapipe)");
            }
            for a in list {
                println!("{} ({:?}, {:?}, driver {} {})", a.name, a.backend, a.device_type, a.driver, a.driver_info);
            }
            Ok(())
        }
    };
    match result {
        Ok(()) => 0,
        Err(Error::Interrupted) => {
            eprintln!("gaitmap: interrupted; nothing was written");
            130
        }
        Err(Error::Io { source, .. }) if source.kind() == std::io::ErrorKind::BrokenPipe => 0,
        Err(e) => {
            eprintln!("gaitmap: error: {e}");
            1
        }
    }
}
