//! The model of SPEC §1 and §5: contacts on a contour or a surface, friction cones with
//! adhesion, grasp wrenches, and the definitions of the equilibrium maps M_k and re-grasping
//! maps D_k; [`Object`], [`Physics`] and [`Model`] front both dimensions.
//!
//! The model knows nothing of backends or files: it turns a contact set and parameters into
//! per-contact wrench records ([`Problem`]) and decides single tuples ([`decide`]).

mod balance;
pub mod contacts_csv;
pub mod convex;
pub mod decide;
pub mod domain;
pub mod geometry;
mod lifted;
pub mod mesh;
mod object;
mod params;
pub mod polyline;
mod problem;
pub mod pyramid;
pub mod reach;
pub mod shape;
pub mod solid;
pub mod solid_shape;
pub mod textfile;

pub use decide::{equilibrium, feasible, regrasp};
pub use object::{Model, ModelRef, Object, Physics};
pub use params::{AdhesionModel, Params};
pub use problem::{norm3, ContactRecord, Problem};

/// A planar vector (positions, normals).
pub type Vec2 = nalgebra::Vector2<f64>;
/// A planar wrench `(f_x, f_y, τ/L)`.
pub type Wrench = nalgebra::Vector3<f64>;

/// One sampled contact point of the object contour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Curvilinear abscissa (arc length from sample 0).
    pub s: f64,
    /// Position p_i.
    pub p: Vec2,
    /// Outward unit normal ν_i.
    pub normal: Vec2,
    /// Signed curvature κ_i (positive where the contour is convex); NaN when unknown.
    pub curvature: f64,
    /// Whether a finger disc touching here stays outside the object.
    pub reachable: bool,
}

impl Contact {
    /// Tangent t_i = (−ν_y, ν_x), the direction of increasing s.
    pub fn tangent(&self) -> Vec2 {
        Vec2::new(-self.normal.y, self.normal.x)
    }

    /// Centre of a finger disc of radius `r` touching this contact: c_i = p_i + r·ν_i.
    pub fn finger_centre(&self, r: f64) -> Vec2 {
        self.p + self.normal * r
    }
}

/// The contacts of one object, in arc-length order (index = row number).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactSet {
    /// The contacts.
    pub contacts: Vec<Contact>,
    /// Total arc length of the closed contour (the abscissa of sample N would be this).
    pub perimeter: f64,
}

impl ContactSet {
    /// Number of contacts N.
    pub fn len(&self) -> usize {
        self.contacts.len()
    }

    /// True when there are no contacts.
    pub fn is_empty(&self) -> bool {
        self.contacts.is_empty()
    }

    /// Area centroid o of the polygon through the contact points (shoelace formula): the
    /// centre of mass of a uniform part, where w_ext acts. Summed relative to contact 0, so
    /// that a part far from the coordinate origin keeps its centroid (absolute coordinates
    /// would cancel catastrophically).
    pub fn centroid(&self) -> Vec2 {
        let pts = &self.contacts;
        let Some(base) = pts.first().map(|c| c.p) else { return Vec2::zeros() };
        let (mut a2, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 0..pts.len() {
            let p = pts[i].p - base;
            let q = pts[(i + 1) % pts.len()].p - base;
            let cross = p.x * q.y - q.x * p.y;
            a2 += cross;
            cx += (p.x + q.x) * cross;
            cy += (p.y + q.y) * cross;
        }
        if a2.abs() < f64::MIN_POSITIVE {
            // Degenerate polygon: fall back to the vertex mean.
            let n = pts.len() as f64;
            return pts.iter().fold(Vec2::zeros(), |acc, c| acc + c.p) / n;
        }
        base + Vec2::new(cx / (3.0 * a2), cy / (3.0 * a2))
    }

    /// The torque frame of SPEC §1: the area centroid o and L = max |p_i − o| (1 for a set
    /// of coincident points, which the input domain rejects anyway). The one place both are
    /// computed; map files store them and readers take them from there.
    pub fn frame(&self) -> (Vec2, f64) {
        let origin = self.centroid();
        let l = self.contacts.iter().map(|c| (c.p - origin).norm()).fold(0.0, f64::max);
        (origin, if l > 0.0 { l } else { 1.0 })
    }

    /// Stable 64-bit content hash (xxh3) of the contact data, stored in map files so that a
    /// planner can tell which sampling a map belongs to.
    pub fn hash(&self) -> u64 {
        let mut bytes = Vec::with_capacity(self.len() * 48);
        for c in &self.contacts {
            for v in [c.s, c.p.x, c.p.y, c.normal.x, c.normal.y, c.reachable as u8 as f64] {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        xxhash_rust::xxh3::xxh3_64(&bytes)
    }
}
