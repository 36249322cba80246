//! `gaitmap generate`.

use super::INTERRUPTED;
use gaitmap::backend;
use gaitmap::generate::{generate, total_bits, Request};
use gaitmap::model::Object;
use gaitmap::Result;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;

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
}

pub(crate) fn run(a: Args) -> Result<()> {
    let output = super::output(&a.output, &a.input.inputs())?;
    let (object, shape) = a.input.object()?;
    let req = a.input.request_for(&object, shape)?;
    req.validate()?;
    let backend = backend::select_for(&a.backend, a.adapter.as_deref(), &object)?;
    let bar = ProgressBar::new(total_bits(object.len(), req.fingers));
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {msg} [{bar:40}] {percent}% {human_pos}/{human_len} tuples, {per_sec}, eta {eta}",
        )
        .expect("valid template"),
    );
    bar.set_message(format!("generating with {}", backend.name()));
    let start = std::time::Instant::now();
    let counts =
        super::with_cleanup(|| generate(&req, backend.as_ref(), &output, &|done| bar.set_position(done), &INTERRUPTED));
    bar.finish_and_clear();
    let counts = counts?;
    let summary: Vec<String> = counts.iter().map(|(k, v)| format!("|{k}| = {v}")).collect();
    eprintln!(
        "{}: {} ({:.2} s, backend {})",
        a.output.display(),
        summary.join(", "),
        start.elapsed().as_secs_f64(),
        backend.name()
    );
    Ok(())
}
