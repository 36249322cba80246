//! `gaitmap generate`.

use super::INTERRUPTED;
use gaitmap::backend;
use gaitmap::generate::{generate, total_bits, Request};
use gaitmap::model::{AdhesionModel, Params};
use gaitmap::{Error, Result};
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
    /// Friction coefficient µ.
    #[arg(long, allow_negative_numbers = true)]
    mu: f64,
    /// Pull-off (adhesion) force f_po.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    adhesion: f64,
    /// Pull-off balance of D_k: exact (default) or eq7.
    #[arg(long, default_value = "exact")]
    adhesion_model: String,
    /// External wrench FX,FY,TZ at the area centroid.
    #[arg(long, default_value = "0,0,0", allow_hyphen_values = true)]
    wext: String,
    /// Finger radius r.
    #[arg(long, allow_negative_numbers = true)]
    radius: f64,
}

impl Input {
    /// Load or sample the contacts and validate everything into a request.
    pub(crate) fn contacts_and_params(&self) -> Result<(gaitmap::model::ContactSet, Params, Option<String>)> {
        let wext: Vec<f64> = self
            .wext
            .split(',')
            .map(|v| {
                v.trim()
                    .parse::<f64>()
                    .map_err(|_| Error::param("--wext", format!("'{v}' is not a number (expected FX,FY,TZ)")))
            })
            .collect::<Result<_>>()?;
        let wext: [f64; 3] = wext.try_into().map_err(|_| Error::param("--wext", "expected three values FX,FY,TZ"))?;
        let params = Params {
            mu: self.mu,
            pull_off: self.adhesion,
            adhesion_model: self.adhesion_model.parse::<AdhesionModel>()?,
            wext,
            radius: self.radius,
        };
        params.validate()?;
        let (contacts, shape) = self.source.load(self.radius, Some(self.fingers))?;
        Ok((contacts, params, shape))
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
    let (contacts, params, shape) = a.input.contacts_and_params()?;
    let req = Request { contacts: &contacts, params, fingers: a.input.fingers, shape };
    req.validate()?;
    let backend = backend::select(&a.backend, a.adapter.as_deref())?;
    let bar = ProgressBar::new(total_bits(contacts.len(), req.fingers));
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
