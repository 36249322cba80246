//! Where a command's contacts come from — a contact-set CSV (planar or solid, by its header)
//! or a shape sampled on the fly — and the physics flags, read in the contacts' dimension.

use gaitmap::model::solid::{SolidParams, Vec3};
use gaitmap::model::{contacts_csv, AdhesionModel, Object, Params, Physics};
use gaitmap::{Error, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub(crate) struct ContactSource {
    /// Contact-set CSV: s,x,y,nx,ny[,reachable] for a planar part, x,y,z,nx,ny,nz[,reachable]
    /// for a solid.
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
        let shape = self.shape.as_deref().and_then(Object::shape_file);
        self.contacts.as_deref().into_iter().chain(shape).collect()
    }

    /// Read or sample the contacts (reachability for fingers of `radius`), with the shape spec
    /// when one was sampled; `fingers`, when known, bounds `--samples` before sampling.
    pub(crate) fn load(&self, radius: f64, fingers: Option<usize>) -> Result<(Object, Option<String>)> {
        match (&self.contacts, &self.shape) {
            (Some(path), _) => Ok((contacts_csv::read_any(path)?, None)),
            (None, Some(spec)) => {
                let n = self.samples.ok_or_else(|| Error::param("--samples", "required with --shape"))?;
                if let Some(k) = fingers {
                    gaitmap::generate::check_size(n, k)?;
                }
                Ok((Object::sample(spec, n, radius)?, Some(spec.clone())))
            }
            (None, None) => Err(Error::param("--contacts", "give --contacts FILE or --shape SPEC --samples N")),
        }
    }

    /// Read or sample a planar contact set, or say that `what` works on planar parts only.
    pub(crate) fn load_planar(&self, radius: f64, what: &str) -> Result<(gaitmap::model::ContactSet, Option<String>)> {
        match self.load(radius, None)? {
            (Object::Plane(set), shape) => Ok((set, shape)),
            (Object::Space(_), _) => Err(Error::param("--contacts", format!("{what} works on planar parts only"))),
        }
    }
}

/// The physics flags of `generate` and `bench`, shared by both dimensions.
#[derive(clap::Args)]
pub(crate) struct PhysicsArgs {
    /// Friction coefficient µ.
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) mu: f64,
    /// Pull-off (adhesion) force f_po.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub(crate) adhesion: f64,
    /// Pull-off balance of D_k: exact (default) or eq7.
    #[arg(long, default_value = "exact")]
    pub(crate) adhesion_model: String,
    /// External wrench at the torque reference point: FX,FY,TZ (planar) or FX,FY,FZ,TX,TY,TZ
    /// (solid); zero by default.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) wext: Option<String>,
    /// Finger radius r (a disc in the plane, a sphere in space).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) radius: f64,
    #[command(flatten)]
    pub(crate) solid: SolidArgs,
}

/// Flags that apply to solids only.
#[derive(clap::Args)]
pub(crate) struct SolidArgs {
    /// Solids: edges m of each friction pyramid (default 8).
    #[arg(long)]
    pub(crate) cone_edges: Option<usize>,
    /// Solids: torque reference point X,Y,Z (default: the volume centroid of a sampled solid,
    /// the mean contact position of a contacts file).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) origin: Option<String>,
    /// Solids: soft fingers with torsional friction γ, a length: a moment about the contact
    /// normal of at most γ times the normal force (default 0, point contacts).
    #[arg(long, allow_negative_numbers = true)]
    pub(crate) torsion: Option<f64>,
}

/// Default friction-pyramid edge count.
const CONE_EDGES: usize = 8;

impl SolidArgs {
    /// Refuse the solid-only flags for a planar part.
    pub(crate) fn check_planar(&self) -> Result<()> {
        let given = [self.cone_edges.is_some(), self.origin.is_some(), self.torsion.is_some()];
        for (name, given) in ["--cone-edges", "--origin", "--torsion"].into_iter().zip(given) {
            if given {
                return Err(Error::param(name, "applies to solids only"));
            }
        }
        Ok(())
    }

    /// The pyramid edge count and the torque reference point, for a solid.
    pub(crate) fn edges_and_origin(&self) -> Result<(usize, Option<Vec3>)> {
        let origin = match &self.origin {
            None => None,
            Some(text) => {
                let v: [f64; 3] = numbers("--origin", text, "X,Y,Z")?;
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(Error::param("--origin", "components must be finite numbers"));
                }
                Some(Vec3::from(v))
            }
        };
        Ok((self.cone_edges.unwrap_or(CONE_EDGES), origin))
    }
}

impl PhysicsArgs {
    /// The physics in `object`'s dimension, and a solid's origin.
    pub(crate) fn physics(&self, object: &Object) -> Result<(Physics, Option<Vec3>)> {
        let model: AdhesionModel = self.adhesion_model.parse()?;
        physics(object, self.mu, self.adhesion, model, self.wext.as_deref(), self.radius, &self.solid)
    }
}

/// The physics flags in `object`'s dimension (w_ext: FX,FY,TZ or FX,FY,FZ,TX,TY,TZ, zero when
/// not given), checked value by value; and a solid's torque reference point.
pub(crate) fn physics(
    object: &Object,
    mu: f64,
    pull_off: f64,
    adhesion_model: AdhesionModel,
    wext: Option<&str>,
    radius: f64,
    solid: &SolidArgs,
) -> Result<(Physics, Option<Vec3>)> {
    Ok(match object {
        Object::Plane(_) => {
            solid.check_planar()?;
            let wext = wext.map_or(Ok([0.0; 3]), |w| numbers("--wext", w, "FX,FY,TZ"))?;
            let params = Params { mu, pull_off, adhesion_model, wext, radius };
            params.validate()?;
            (Physics::Plane(params), None)
        }
        Object::Space(_) => {
            let wext = wext.map_or(Ok([0.0; 6]), |w| numbers("--wext", w, "FX,FY,FZ,TX,TY,TZ"))?;
            let (edges, origin) = solid.edges_and_origin()?;
            let torsion = solid.torsion.unwrap_or(0.0);
            (Physics::Space(SolidParams { mu, pull_off, adhesion_model, wext, radius, edges, torsion }), origin)
        }
    })
}

/// Exactly `C` comma-separated numbers, in the form `form` names.
fn numbers<const C: usize>(flag: &str, text: &str, form: &str) -> Result<[f64; C]> {
    let v: Vec<f64> = text
        .split(',')
        .map(|v| {
            v.trim()
                .parse::<f64>()
                .map_err(|_| Error::param(flag, format!("'{}' is not a number (expected {form})", v.trim())))
        })
        .collect::<Result<_>>()?;
    let got = v.len();
    v.try_into().map_err(|_| Error::param(flag, format!("expected {C} values {form}, found {got}")))
}
