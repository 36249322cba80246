//! Where a command's contacts come from: a contact-set CSV, or a shape sampled on the fly.

use gaitmap::model::{contacts_csv, shape::Shape, ContactSet};
use gaitmap::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct ContactSource {
    /// Contact-set CSV (s,x,y,nx,ny[,reachable]).
    #[arg(long, conflicts_with = "shape")]
    contacts: Option<PathBuf>,
    /// Sample this shape instead (see `gaitmap sample --help`).
    #[arg(long, requires = "samples")]
    shape: Option<String>,
    /// Number of contacts when sampling --shape.
    #[arg(long)]
    samples: Option<usize>,
}

impl ContactSource {
    /// Read or sample the contacts (reachability for fingers of `radius`), with the shape spec
    /// when one was sampled.
    pub(crate) fn load(&self, radius: f64) -> Result<(ContactSet, Option<String>)> {
        match (&self.contacts, &self.shape) {
            (Some(path), _) => Ok((contacts_csv::read(path)?, None)),
            (None, Some(spec)) => {
                let n = self.samples.ok_or_else(|| Error::param("--samples", "required with --shape"))?;
                Ok((Shape::parse(spec)?.sample(n, radius)?, Some(spec.clone())))
            }
            (None, None) => Err(Error::param("--contacts", "give --contacts FILE or --shape SPEC --samples N")),
        }
    }
}
