//! `gaitmap sample`.

use gaitmap::model::{contacts_csv, Object};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct Args {
    /// Planar: circle:R, ellipse:A,B, superellipse:A,B,P, fourier:R,a1,b1,..., or a .csv/.svg
    /// polygon. Solid: sphere:R, ellipsoid:A,B,C, superquadric:A,B,C,E1,E2, or a .obj/.stl mesh.
    #[arg(long)]
    shape: String,
    /// Number of contacts N.
    #[arg(long)]
    samples: usize,
    /// Finger radius r (decides which contacts are reachable).
    #[arg(long, allow_negative_numbers = true)]
    radius: f64,
    /// Output contact-set CSV (`-`: standard output).
    #[arg(short, long)]
    output: PathBuf,
}

pub(crate) fn run(a: Args) -> gaitmap::Result<()> {
    let inputs: Vec<&std::path::Path> = Object::shape_file(&a.shape).into_iter().collect();
    let output = super::output(&a.output, &inputs)?;
    let object = Object::sample(&a.shape, a.samples, a.radius)?;
    let mut buf = Vec::new();
    let what = match &object {
        Object::Plane(set) => {
            contacts_csv::write(set, &mut buf).expect("writing to memory");
            format!("perimeter {:.6}", set.perimeter)
        }
        Object::Space(set) => {
            contacts_csv::write_solid(set, &mut buf).expect("writing to memory");
            let o = set.centroid.unwrap_or_default();
            let [x, y, z] = [o.x, o.y, o.z].map(gaitmap::model::domain::show);
            format!("on a solid with its volume centroid at {x},{y},{z} (for --origin)")
        }
    };
    super::write(&output, &buf)?;
    note!(
        "{}: {} contacts, {what}, {} unreachable by a finger of radius {}",
        a.output.display(),
        object.len(),
        object.unreachable(),
        gaitmap::model::domain::show(a.radius)
    );
    Ok(())
}
