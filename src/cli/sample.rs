//! `gaitmap sample`.

use gaitmap::model::{contacts_csv, shape::Shape};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// circle:R, ellipse:A,B, superellipse:A,B,P, fourier:R,a1,b1,..., or a .csv/.svg polygon.
    #[arg(long)]
    shape: String,
    /// Number of contacts N.
    #[arg(long)]
    samples: usize,
    /// Finger radius r (decides which contacts are reachable).
    #[arg(long, allow_negative_numbers = true)]
    radius: f64,
    /// Output contact-set CSV.
    #[arg(short, long)]
    output: PathBuf,
}

pub(crate) fn run(a: Args) -> gaitmap::Result<()> {
    let inputs: Vec<&std::path::Path> = Shape::file_of(&a.shape).map(|(p, _)| p).into_iter().collect();
    let output = super::output(&a.output, &inputs)?;
    let set = Shape::parse(&a.shape)?.sample(a.samples, a.radius)?;
    let mut buf = Vec::new();
    contacts_csv::write(&set, &mut buf).expect("writing to memory");
    super::write(&output, &buf)?;
    let unreachable = set.contacts.iter().filter(|c| !c.reachable).count();
    eprintln!(
        "{}: {} contacts, perimeter {:.6}, {} unreachable by a finger of radius {}",
        a.output.display(),
        set.len(),
        set.perimeter,
        unreachable,
        a.radius
    );
    Ok(())
}
