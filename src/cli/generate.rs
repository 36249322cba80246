//! `gaitmap generate`.

use super::INTERRUPTED;
use gaitmap::backend;
use gaitmap::generate::{generate_with, Journaling, Options, Request};
use gaitmap::model::Object;
use gaitmap::shard::ShardSpec;
use gaitmap::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::time::Duration;

/// Where the contacts come from and the physics, shared with other commands.
#[derive(clap::Args)]
pub(crate) struct Input {
    #[command(flatten)]
    source: super::source::ContactSource,
    /// Number of fingers K: maps M_1..M_K and D_2..D_K.
    #[arg(long)]
    pub(crate) fingers: usize,
    #[command(flatten)]
    physics: super::source::PhysicsArgs,
}

impl Input {
    /// The contacts with the shape spec they were sampled from.
    pub(crate) fn object(&self) -> Result<(Object, Option<String>)> {
        self.source.load(self.physics.radius, Some(self.fingers))
    }

    /// The request for `object` (its flags checked one by one; [`Request::model`] checks the
    /// whole).
    pub(crate) fn request_for<'a>(&self, object: &'a Object, shape: Option<String>) -> Result<Request<'a>> {
        let (physics, origin) = self.physics.physics(object)?;
        Ok(Request { object, physics, fingers: self.fingers, shape, origin })
    }

    /// The files this input reads.
    pub(crate) fn inputs(&self) -> Vec<&std::path::Path> {
        self.source.inputs()
    }
}

#[derive(clap::Args)]
pub(crate) struct Args {
    #[command(flatten)]
    input: Input,
    /// auto, gpu, cpu or reference.
    #[arg(long, default_value = "auto")]
    backend: String,
    /// GPU adapter to use (part of its name, see `gaitmap adapters`).
    #[arg(long)]
    adapter: Option<String>,
    /// Output map file (a regular file; see --force).
    #[arg(short, long)]
    output: PathBuf,
    /// Compute only shard I of N (0-based), a part file for `gaitmap merge`; `auto/N` takes I
    /// from $SLURM_ARRAY_TASK_ID or $JOB_COMPLETION_INDEX. Shards are cut by modelled work, so
    /// each takes about as long.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Continue the interrupted run kept in OUTPUT.partial (its journal, OUTPUT.journal, says
    /// how far it got); starts afresh when there is none.
    #[arg(long)]
    resume: bool,
    /// Seconds between checkpoints of the journal (each one syncs the partial file).
    #[arg(long, default_value_t = 2.0, value_name = "SECONDS")]
    checkpoint: f64,
}

pub(crate) fn run(a: Args) -> Result<()> {
    let output = super::output(&a.output, &a.input.inputs())?;
    let shard = a.shard.as_deref().map(|s| ShardSpec::parse(s, |v| std::env::var(v).ok())).transpose()?;
    if !(a.checkpoint.is_finite() && (0.0..=86_400.0).contains(&a.checkpoint)) {
        return Err(gaitmap::Error::param("--checkpoint", format!("{:?} (must be 0..=86400 seconds)", a.checkpoint)));
    }
    let (object, shape) = a.input.object()?;
    let req = a.input.request_for(&object, shape)?;
    req.validate()?;
    let backend = backend::select_for(&a.backend, a.adapter.as_deref(), &object)?;
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {msg} [{bar:40}] {percent}% {human_pos}/{human_len} tuples, {per_sec}, eta {eta}",
        )
        .expect("valid template"),
    );
    let part = shard.map_or(String::new(), |s| format!(", shard {} of {}", s.index, s.count));
    bar.set_message(format!("generating with {}{part}", backend.name()));
    let options =
        Options { shard, journal: Some(Journaling { resume: a.resume, every: Duration::from_secs_f64(a.checkpoint) }) };
    let start = std::time::Instant::now();
    let progress = |done, total| {
        bar.set_length(total);
        bar.set_position(done);
    };
    let counts =
        super::with_cleanup(|| generate_with(&req, backend.as_ref(), &output, &options, &progress, &INTERRUPTED));
    let (done, total) = (bar.position(), bar.length().unwrap_or(0));
    bar.finish_and_clear();
    let counts = match counts {
        Err(e @ (gaitmap::Error::Interrupted | gaitmap::Error::Io { .. })) if done > 0 => {
            let (partial, _) = output.partial_paths()?;
            note!(
                "gaitmap: stopped at {:.1}%; {} keeps the work done: run the same command with --resume to continue",
                100.0 * done as f64 / total.max(1) as f64,
                partial.display()
            );
            return Err(e);
        }
        c => c?,
    };
    let summary: Vec<String> = counts.iter().map(|(k, v)| format!("|{k}| = {v}")).collect();
    note!(
        "{}: {}{part} ({:.2} s, backend {})",
        a.output.display(),
        summary.join(", "),
        start.elapsed().as_secs_f64(),
        backend.name()
    );
    Ok(())
}
