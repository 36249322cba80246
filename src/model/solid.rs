//! Solid objects in space (SPEC §5): contacts on a surface with outward normals, spherical
//! fingers, m-edge friction pyramids ([`super::pyramid`]), wrenches in R⁶, and the M_k and D_k
//! definitions of SPEC §1 carried over unchanged, decided by the dimension-generic reference
//! fits of [`super::convex`].
//!
//! The wrench of force f at contact p is (f, ((p − o) × f) / L), with o the torque reference
//! point and L = max |p_i − o|, which only scales torque.

use super::convex::{cone_fit, hull_fit, ConeFit};
use super::decide::is_zero_norm;
use super::geometry::MEMBER_TOL;
use super::pyramid::pyramid_edges;
use super::AdhesionModel;
use nalgebra::{SVector, Vector3};

/// A point or direction in space.
pub type Vec3 = Vector3<f64>;
/// A spatial wrench (f, τ / L).
pub type Wrench6 = SVector<f64, 6>;

/// One sampled contact on the surface of a solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidContact {
    /// Position p_i.
    pub p: Vec3,
    /// Outward unit normal ν_i.
    pub normal: Vec3,
    /// Whether a finger sphere touching here stays outside the object.
    pub reachable: bool,
}

/// The physics of a spatial problem (SPEC §1 and §5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolidParams {
    /// Friction coefficient µ.
    pub mu: f64,
    /// Pull-off force f_po ≥ 0.
    pub pull_off: f64,
    /// How D_k counts the remaining fingers' pull-off.
    pub adhesion_model: AdhesionModel,
    /// External wrench (F_X, F_Y, F_Z, T_X, T_Y, T_Z) at o, torque in force × length.
    pub wext: [f64; 6],
    /// Finger sphere radius r.
    pub radius: f64,
    /// Edges m of each friction pyramid.
    pub edges: usize,
}

/// The wrench data of one contact, computed once.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidRecord {
    /// Unit pyramid edge wrenches G_i e_ij / |G_i e_ij|.
    pub edges: Vec<Wrench6>,
    /// G_i n_i of the inward unit normal (not normalised).
    pub push: Wrench6,
    /// Finger centre c_i = p_i + r ν_i.
    pub centre: Vec3,
    /// Whether a finger can touch here at all.
    pub reachable: bool,
}

/// A set of surface contacts turned into wrench records for one set of parameters.
#[derive(Clone, Debug)]
pub struct SolidProblem {
    /// The parameters the records were built for.
    pub params: SolidParams,
    /// One record per contact, in contact order.
    pub records: Vec<SolidRecord>,
    /// w_ext in wrench coordinates, (F, T / L).
    pub wext: Wrench6,
}

impl SolidProblem {
    /// Records for torque reference `origin`, with L = max |p_i − o| (1 for a single contact at o).
    pub fn new(contacts: &[SolidContact], params: SolidParams, origin: Vec3) -> Self {
        let l = contacts.iter().map(|c| (c.p - origin).norm()).fold(0.0, f64::max);
        let l = if l > 0.0 { l } else { 1.0 };
        let wrench = |p: Vec3, f: Vec3| {
            let t = (p - origin).cross(&f) / l;
            Wrench6::from_column_slice(&[f.x, f.y, f.z, t.x, t.y, t.z])
        };
        let records = contacts
            .iter()
            .map(|c| SolidRecord {
                edges: pyramid_edges(&c.normal, params.mu, params.edges)
                    .into_iter()
                    .map(|e| wrench(c.p, e).normalize())
                    .collect(),
                push: wrench(c.p, -c.normal),
                centre: c.p + c.normal * params.radius,
                reachable: c.reachable,
            })
            .collect();
        let w = params.wext;
        let wext = Wrench6::from_column_slice(&[w[0], w[1], w[2], w[3] / l, w[4] / l, w[5] / l]);
        SolidProblem { params, records, wext }
    }

    /// Distinct, both reachable, and the finger spheres do not overlap (|c_i − c_j| ≥ 2r, with
    /// the planar model's relative slack of 10⁻¹²).
    pub fn compatible(&self, i: u32, j: u32) -> bool {
        let (a, b) = (&self.records[i as usize], &self.records[j as usize]);
        let d = 2.0 * self.params.radius;
        i != j && a.reachable && b.reachable && (a.centre - b.centre).norm_squared() >= d * d * (1.0 - 1e-12)
    }

    fn feasible(&self, tuple: &[u32]) -> bool {
        match tuple {
            [i] => self.records[*i as usize].reachable,
            _ => (0..tuple.len()).all(|a| (a + 1..tuple.len()).all(|b| self.compatible(tuple[a], tuple[b]))),
        }
    }

    /// I ∈ M_k: there are c_i in the pyramids with Σ G_i c_i = b_M = −w_ext + f_po Σ G_i n_i
    /// (not all zero when b_M = 0).
    pub fn equilibrium(&self, tuple: &[u32]) -> bool {
        self.feasible(tuple) && self.holds(tuple, &self.pulls(tuple))
    }

    /// (R, ρ) ∈ D_k: R ∈ M_{k−1}, ρ compatible with R, and R holds the object against ρ's
    /// pull-off (and, under the exact model, its own).
    pub fn regrasp(&self, rest: &[u32], removed: u32) -> bool {
        if rest.contains(&removed) || !self.equilibrium(rest) || !rest.iter().all(|&i| self.compatible(i, removed)) {
            return false;
        }
        let own = match self.params.adhesion_model {
            AdhesionModel::Exact => self.pulls(rest),
            AdhesionModel::Eq7 => (Wrench6::zeros(), 0.0),
        };
        let rho = &self.records[removed as usize].push;
        let pull = (own.0 + rho, own.1 + rho.norm());
        let (b, scale) = self.target(&pull);
        self.zero(&b, scale) || self.reaches(rest, &b)
    }

    /// Σ G_i n_i and Σ |G_i n_i| over `tuple`.
    fn pulls(&self, tuple: &[u32]) -> (Wrench6, f64) {
        tuple.iter().fold((Wrench6::zeros(), 0.0), |(s, m), &i| {
            let push = &self.records[i as usize].push;
            (s + push, m + push.norm())
        })
    }

    /// b = −w_ext + f_po·(pull), with the scale of its zero test.
    fn target(&self, (sum, mag): &(Wrench6, f64)) -> (Wrench6, f64) {
        let f = self.params.pull_off;
        (sum * f - self.wext, self.wext.norm() + f * mag)
    }

    fn zero(&self, b: &Wrench6, scale: f64) -> bool {
        is_zero_norm(b.norm(), scale)
    }

    fn holds(&self, tuple: &[u32], pull: &(Wrench6, f64)) -> bool {
        let (b, scale) = self.target(pull);
        if self.zero(&b, scale) {
            // The origin in the convex hull of the edge wrenches (forces not all zero), by the
            // lifted distance (≤ the hull distance, and equal to it to 10⁻¹⁸ relative here).
            let fit: ConeFit<7> = hull_fit(&self.generators(tuple));
            fit.certified && fit.distance <= MEMBER_TOL
        } else {
            self.reaches(tuple, &b)
        }
    }

    /// b ∈ cone of the tuple's edge wrenches, within the membership tolerance (unit target).
    /// A fit that cannot be certified (non-finite wrenches) is no member.
    fn reaches(&self, tuple: &[u32], b: &Wrench6) -> bool {
        let fit = cone_fit(&self.generators(tuple), &b.normalize());
        fit.certified && fit.distance <= MEMBER_TOL
    }

    fn generators(&self, tuple: &[u32]) -> Vec<Wrench6> {
        tuple.iter().flat_map(|&i| self.records[i as usize].edges.iter().copied()).collect()
    }
}
