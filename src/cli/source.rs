//! Where a command's contacts come from: a contact-set CSV, or a shape sampled on the fly.

use gaitmap::model::{contacts_csv, shape::Shape, ContactSet};
use gaitmap::{Error, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub(crate) struct ContactSource {
    /// Contact-set CSV (s,x,y,nx,ny[,reachable]).
    #[arg(long, conflicts_with = "shape")]
    contacts: Option<PathBuf>,
    /// Sample this shape instead (see `gaitmap sample --help`).
    #[arg(long, requires = "samples")]
    shape: Option<String>,
    /// Number of contacts when sampling --shape.
    #[arg(long, conflicts_with = "contacts")]
    samples: Option<usize>,
}

impl ContactSource {
    /// Whether a contact set was given at all.
    pub(crate) fn given(&self) -> bool {
        self.contacts.is_some() || self.shape.is_some() || self.samples.is_some()
    }

    /// The files this source reads (outputs must differ from them).
    pub(crate) fn inputs(&self) -> Vec<&Path> {
        let shape = self.shape.as_deref().and_then(Shape::file_of).map(|(p, _)| p);
        self.contacts.as_deref().into_iter().chain(shape).collect()
    }

    /// Read or sample the contacts (reachability for fingers of `radius`), with the shape spec
    /// when one was sampled; `fingers`, when known, bounds `--samples` before sampling.
    pub(crate) fn load(&self, radius: f64, fingers: Option<usize>) -> Result<(ContactSet, Option<String>)> {
        match (&self.contacts, &self.shape) {
            (Some(path), _) => Ok((contacts_csv::read(path)?, None)),
            (None, Some(spec)) => {
                let n = self.samples.ok_or_else(|| Error::param("--samples", "required with --shape"))?;
                if let Some(k) = fingers {
                    gaitmap::generate::check_size(n, k)?;
                }
                Ok((Shape::parse(spec)?.sample(n, radius)?, Some(spec.clone())))
            }
            (None, None) => Err(Error::param("--contacts", "give --contacts FILE or --shape SPEC --samples N")),
        }
    }
}
