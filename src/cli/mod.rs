//! Command-line front (SPEC §6): argument parsing and wiring only; the work is in the library.

/// `eprintln!` that shrugs off a closed or full stderr (`2>/dev/full`, `2>&1 | true`): a
/// report is not worth a panic, and the exit status still says what happened.
macro_rules! note {
    ($($arg:tt)*) => {{
        use std::io::Write as _;
        let _ = writeln!(std::io::stderr(), $($arg)*);
    }};
}

mod bench;
mod generate;
mod inspect;
mod merge;
mod plan;
mod render;
mod sample;
mod source;
mod sweep;

use clap::{Parser, Subcommand};
use gaitmap::render::{Figure, Format};
use gaitmap::store::{Output, STDOUT};
use gaitmap::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Set by Ctrl-C, SIGTERM or SIGHUP; long jobs poll it and stop cleanly.
pub(crate) static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// How many running sections own temporary files (and poll [`INTERRUPTED`] to remove them),
/// plus [`EXITING`] once a signal ended the process. Outside such sections a signal ends the
/// process at once, as there is nothing to clean up. One word, so that the handler and a
/// section starting on another thread cannot both think they own the exit.
static CLEANING: AtomicUsize = AtomicUsize::new(0);
const EXITING: usize = 1 << (usize::BITS - 1);

/// Run `f`, which owns temporary files and polls [`INTERRUPTED`], so that a signal lets it
/// clean up instead of ending the process.
pub(crate) fn with_cleanup<T>(f: impl FnOnce() -> Result<T>) -> Result<T> {
    if CLEANING.fetch_add(1, Ordering::SeqCst) & EXITING != 0 {
        return Err(Error::Interrupted);
    }
    let r = f();
    CLEANING.fetch_sub(1, Ordering::SeqCst);
    r
}

/// Write a whole output, never leaving a temporary file behind on a signal (FIFOs and
/// devices have none, and a write blocked on them must stay interruptible).
pub(crate) fn write(out: &Output, bytes: &[u8]) -> Result<()> {
    if out.is_stream() {
        out.write(bytes)
    } else {
        with_cleanup(|| out.write(bytes))
    }
}

/// Picture outputs (`-o`, `--plot`): each checked as any output is (never an input, never
/// twice, nor one of `others`) before its format is read from its extension, so that the
/// graver mistake is the one reported.
pub(crate) fn picture_outputs(
    paths: &[PathBuf],
    inputs: &[&Path],
    others: &[&Output],
    flag: &str,
) -> Result<Vec<(Format, Output)>> {
    let outputs = paths.iter().map(|p| output(p, inputs)).collect::<Result<Vec<_>>>()?;
    Output::check_distinct(&others.iter().copied().chain(&outputs).collect::<Vec<_>>())?;
    paths.iter().zip(outputs).map(|(p, o)| Ok((Format::of(p, flag)?, o))).collect()
}

/// Write `figure` to every picture output.
pub(crate) fn write_figure(figure: &Figure, outputs: &[(Format, Output)]) -> Result<()> {
    outputs.iter().try_for_each(|(format, out)| write(out, &figure.encode(*format)?))
}

fn on_signal() {
    INTERRUPTED.store(true, Ordering::SeqCst);
    if CLEANING.compare_exchange(0, EXITING, Ordering::SeqCst, Ordering::SeqCst).is_ok() {
        note!("gaitmap: interrupted; nothing was left half-written");
        std::process::exit(130);
    }
}

/// `--force`: replace read-only outputs and folders of gaitmap's own output.
static FORCE: AtomicBool = AtomicBool::new(false);

/// Check an output path against the command's inputs before any work starts.
pub(crate) fn output(path: &Path, inputs: &[&Path]) -> Result<Output> {
    if path.as_os_str() == "-" {
        return Output::stdout(inputs);
    }
    Output::new(path, inputs, FORCE.load(Ordering::Relaxed))
}

/// Refuse `-` as an output folder: it means standard output for files, so a folder of that
/// name would be a trap.
pub(crate) fn folder(path: &Path) -> Result<()> {
    if path.as_os_str() == "-" {
        return Err(Error::Input {
            path: path.to_path_buf(),
            msg: "is standard output, which cannot hold a folder; give a folder name".into(),
        });
    }
    Ok(())
}

/// Whether `--force` was given.
pub(crate) fn forced() -> bool {
    FORCE.load(Ordering::Relaxed)
}

/// Stop with [`Error::Interrupted`] once a signal arrived (inside [`with_cleanup`]).
pub(crate) fn check_interrupt() -> Result<()> {
    if INTERRUPTED.load(Ordering::Relaxed) {
        Err(Error::Interrupted)
    } else {
        Ok(())
    }
}

/// Refuse to print to standard output where nothing would arrive (closed, or open for reading
/// only) or where it is open on one of `inputs` (`stats m.gmap >> m.gmap` would append to the
/// file it reads).
pub(crate) fn check_stdout(inputs: &[&Path]) -> Result<()> {
    Output::stdout(inputs).map(drop).map_err(|e| match e {
        Error::Input { msg, .. } => Error::Input { path: STDOUT.into(), msg },
        e => e,
    })
}

/// Print to stdout, reporting a full disk as an error and a closed pipe as a quiet stop.
pub(crate) fn print(text: &str) -> Result<()> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes()).and_then(|()| out.flush()).map_err(|e| Error::io(STDOUT, e))
}

#[derive(Parser)]
#[command(
    name = "gaitmap",
    version,
    about = "Equilibrium and re-grasping maps for planning finger gaits with friction and adhesion"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Replace an output file even if it is read-only, or a folder of gaitmap's own output
    /// (`export --npy`, `plan --render`; a folder holding anything else is refused). Outputs
    /// are never the same file as an input; a symbolic link is followed and the file it
    /// points to is replaced; FIFOs, character devices and standard output (`-` or
    /// `/dev/stdout`, appended to under `>>`) are written through, except by map files, which
    /// are written in place and refuse them; other descriptors open on files are refused.
    #[arg(long, global = true)]
    force: bool,
}

#[derive(Subcommand)]
enum Command {
    /// Sample a contour into a contact set (CSV).
    Sample(sample::Args),
    /// Compute the maps M_1..M_K and D_2..D_K into a .gmap file.
    Generate(generate::Args),
    /// Join the part files of a sharded run (`generate --shard`) into the whole map file.
    Merge(merge::Args),
    /// Print the member counts of every map of a file.
    Stats(inspect::StatsArgs),
    /// Print every member of one map, one tuple per line.
    List(inspect::ListArgs),
    /// Draw a map slice, two maps overlaid, or a solid's sampled surface, as SVG or PNG.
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

/// Print clap's help or version (to stdout) or usage error (to stderr); its exit status, or 1
/// if stdout cannot take the help (`--help > /dev/full`). A closed pipe (`| head -1`) stays
/// quiet, like every other command's output, and a usage error that stderr cannot take keeps
/// its status: there is nowhere left to say more.
fn parse_failure(e: &clap::Error) -> i32 {
    // --help and --version print to standard output: refused where nothing could arrive.
    if !e.use_stderr() {
        if let Err(err) = check_stdout(&[]) {
            note!("gaitmap: error: {err}");
            return 1;
        }
    }
    match e.print() {
        Err(io) if !e.use_stderr() && io.kind() != std::io::ErrorKind::BrokenPipe => {
            note!("gaitmap: error: {}", Error::io(STDOUT, io));
            1
        }
        _ => e.exit_code(),
    }
}

/// Run the command line; returns the process exit status.
pub(crate) fn run() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => return parse_failure(&e),
    };
    FORCE.store(cli.force, Ordering::Relaxed);
    let _ = ctrlc::set_handler(on_signal);
    let result = check_threads().and_then(|()| match cli.command {
        Command::Sample(a) => sample::run(a),
        Command::Generate(a) => generate::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Stats(a) => inspect::stats(a),
        Command::List(a) => inspect::list(a),
        Command::Render(a) => render::run(a),
        Command::Export(a) => inspect::export(a),
        Command::Bench(a) => bench::run(a),
        Command::Plan(a) => plan::run(a),
        Command::ValidatePlan(a) => plan::validate(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Adapters => adapters(),
    });
    match result {
        Ok(()) => 0,
        Err(Error::Interrupted) => {
            note!("gaitmap: interrupted; nothing was left half-written");
            130
        }
        Err(Error::Io { path, source })
            if source.kind() == std::io::ErrorKind::BrokenPipe && path.as_os_str() == STDOUT =>
        {
            0
        }
        Err(e) => {
            note!("gaitmap: error: {e}");
            1
        }
    }
}

/// Most worker threads `RAYON_NUM_THREADS` may ask for: far more than any machine's cores,
/// far fewer than would exhaust memory for their stacks (rayon aborts then).
const MAX_THREADS: usize = 4096;

/// Refuse a `RAYON_NUM_THREADS` that rayon could not start.
fn check_threads() -> Result<()> {
    match std::env::var("RAYON_NUM_THREADS").ok().and_then(|v| v.trim().parse::<usize>().ok()) {
        Some(n) if n > MAX_THREADS => {
            Err(Error::param("RAYON_NUM_THREADS", format!("{n} (at most {MAX_THREADS} threads)")))
        }
        _ => Ok(()),
    }
}

fn adapters() -> Result<()> {
    check_stdout(&[])?;
    let list = gaitmap::backend::adapters();
    let mut text = String::new();
    if list.is_empty() {
        text += "no adapters (install a Vulkan driver; apt-get install mesa-vulkan-drivers gives lavapipe)\n";
    }
    for a in list {
        text += &format!("{} ({:?}, {:?}, driver {} {})\n", a.name, a.backend, a.device_type, a.driver, a.driver_info);
    }
    print(&text)
}
