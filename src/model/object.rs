//! One front for both dimensions: a sampled object, its physics and its wrench records, planar
//! (SPEC §1) or solid (SPEC §5). The driver, the map file and the command line see only these;
//! the dimension decides once, here, which model answers.

use super::solid::{FrameError, SolidParams, SolidProblem, SolidSet, Vec3};
use super::{decide, ContactSet, Params, Problem};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The contacts of a planar part or of a solid.
#[derive(Clone, Debug, PartialEq)]
pub enum Object {
    /// Contacts on a contour.
    Plane(ContactSet),
    /// Contacts on a surface.
    Space(SolidSet),
}

impl Object {
    /// Number of contacts N.
    pub fn len(&self) -> usize {
        match self {
            Object::Plane(s) => s.len(),
            Object::Space(s) => s.len(),
        }
    }

    /// True when there are no contacts.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Stable content hash of the contacts, recorded in map files.
    pub fn hash(&self) -> u64 {
        match self {
            Object::Plane(s) => s.hash(),
            Object::Space(s) => s.hash(),
        }
    }

    /// How many contacts no finger can touch.
    pub fn unreachable(&self) -> usize {
        match self {
            Object::Plane(s) => s.contacts.iter().filter(|c| !c.reachable).count(),
            Object::Space(s) => s.contacts.iter().filter(|c| !c.reachable).count(),
        }
    }

    /// `n` contacts of the shape `spec`, planar or solid by its name (a mesh by its extension;
    /// `gaitmap sample --help` lists the shapes), reachable by a finger of `radius`. A solid
    /// that `generate` would refuse, from the shape or from its CSV (without the centroid), is
    /// refused here, before a file is written.
    pub fn sample(spec: &str, n: usize, radius: f64) -> Result<Object> {
        use super::{mesh::Mesh, shape::Shape, solid_shape::SolidShape};
        let solid = SolidShape::names_solid(spec) || Mesh::names_mesh(spec);
        if !solid {
            return Ok(Object::Plane(Shape::parse(spec)?.sample(n, radius)?));
        }
        super::domain::finite_positive("--radius", radius)?;
        let set = match Mesh::names_mesh(spec) {
            true => Mesh::read(std::path::Path::new(spec))?.sample(n, radius)?,
            false => SolidShape::parse(spec)?.sample(n, radius)?,
        };
        let csv = SolidSet { centroid: None, ..set.clone() };
        for s in [&set, &csv] {
            s.frame(None).map_err(|m| Error::param("--shape", format!("the sampled contacts: {m}")))?;
        }
        Ok(Object::Space(set))
    }

    /// The file a shape spec reads, if any (outputs must differ from it).
    pub fn shape_file(spec: &str) -> Option<&std::path::Path> {
        if super::mesh::Mesh::names_mesh(spec) {
            Some(std::path::Path::new(spec))
        } else {
            super::shape::Shape::file_of(spec).map(|(p, _)| p)
        }
    }
}

/// The physics of either dimension. In a map file's metadata it reads as the planar
/// [`Params`] or the solid [`SolidParams`] (which alone has `cone_edges` and six `wext`
/// components), so planar files are as they always were.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Physics {
    /// Friction cones in the plane.
    Plane(Params),
    /// Friction pyramids in space.
    Space(SolidParams),
}

impl Physics {
    /// Friction coefficient µ.
    pub fn mu(&self) -> f64 {
        match self {
            Physics::Plane(p) => p.mu,
            Physics::Space(p) => p.mu,
        }
    }

    /// Pull-off force f_po.
    pub fn pull_off(&self) -> f64 {
        match self {
            Physics::Plane(p) => p.pull_off,
            Physics::Space(p) => p.pull_off,
        }
    }

    /// Finger radius r.
    pub fn radius(&self) -> f64 {
        match self {
            Physics::Plane(p) => p.radius,
            Physics::Space(p) => p.radius,
        }
    }
}

/// The wrench records of either dimension: what backends decide tuples from.
#[derive(Clone, Debug)]
pub enum Model {
    /// A planar part.
    Plane(Problem),
    /// A solid.
    Space(SolidProblem),
}

impl Model {
    /// Build the records of `object` under `physics` (torque reference: the planar area
    /// centroid; for solids `origin`, else the volume centroid, else the mean contact); the
    /// two must be of one dimension, and in the input domain.
    pub fn new(object: &Object, physics: &Physics, origin: Option<Vec3>) -> Result<Model> {
        let domain = |m: String| Error::param("contacts", m);
        match (object, physics) {
            (Object::Plane(set), Physics::Plane(p)) => {
                let (_, l) = super::domain::frame(set).map_err(domain)?;
                p.validate()?;
                super::domain::check_params(p, l)?;
                if origin.is_some() {
                    return Err(Error::param(
                        "--origin",
                        "applies to solids only (a planar part turns about its area centroid)",
                    ));
                }
                Ok(Model::Plane(Problem::new(set, *p)))
            }
            (Object::Space(set), Physics::Space(p)) => {
                let (o, l, size) = set.frame(origin).map_err(|e| match e {
                    FrameError::Origin(m) if origin.is_some() => Error::param("--origin", m),
                    e => domain(e.to_string()),
                })?;
                p.validate(size, l)?;
                Ok(Model::Space(SolidProblem::new(&set.contacts, *p, o)))
            }
            _ => Err(Error::param("contacts", "the contacts and the physics are of different dimensions")),
        }
    }

    /// A borrowed view, which backends take.
    pub fn view(&self) -> ModelRef<'_> {
        match self {
            Model::Plane(p) => ModelRef::Plane(p),
            Model::Space(p) => ModelRef::Space(p),
        }
    }

    /// The torque frame: o's coordinates and L.
    pub fn frame(&self) -> (Vec<f64>, f64) {
        match self {
            Model::Plane(p) => (vec![p.origin.x, p.origin.y], p.torque_scale),
            Model::Space(p) => (p.origin.iter().copied().collect(), p.torque_scale),
        }
    }
}

/// A borrowed [`Model`]: what backends prepare from and the reference decides with.
#[derive(Clone, Copy, Debug)]
pub enum ModelRef<'a> {
    /// A planar part.
    Plane(&'a Problem),
    /// A solid.
    Space(&'a SolidProblem),
}

impl<'a> From<&'a Problem> for ModelRef<'a> {
    fn from(p: &'a Problem) -> Self {
        ModelRef::Plane(p)
    }
}

impl<'a> ModelRef<'a> {
    /// Number of contacts N.
    pub fn n(&self) -> usize {
        match self {
            ModelRef::Plane(p) => p.n(),
            ModelRef::Space(p) => p.records.len(),
        }
    }

    /// No adhesion and no external wrench: every target b is zero, so D_k asks nothing of R
    /// beyond R ∈ M_{k−1}.
    pub fn unloaded(&self) -> bool {
        match self {
            ModelRef::Plane(p) => p.params.unloaded(),
            ModelRef::Space(p) => p.load() == crate::model::solid::Load::None,
        }
    }

    /// Whether a finger can be on every contact of `tuple` at once.
    pub fn feasible(&self, tuple: &[u32]) -> bool {
        match self {
            ModelRef::Plane(p) => decide::feasible(p, tuple),
            ModelRef::Space(p) => p.feasible(tuple),
        }
    }

    /// I ∈ M_k.
    pub fn equilibrium(&self, tuple: &[u32]) -> bool {
        match self {
            ModelRef::Plane(p) => decide::equilibrium(p, tuple),
            ModelRef::Space(p) => p.equilibrium(tuple),
        }
    }

    /// (R, ρ) ∈ D_k.
    pub fn regrasp(&self, rest: &[u32], removed: u32) -> bool {
        match self {
            ModelRef::Plane(p) => decide::regrasp(p, rest, removed),
            ModelRef::Space(p) => p.regrasp(rest, removed),
        }
    }
}
