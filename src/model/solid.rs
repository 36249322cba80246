//! Solid objects in space (SPEC §5): contacts on a surface with outward normals, spherical
//! fingers, m-edge friction pyramids ([`super::pyramid`]), wrenches in R⁶, and the M_k and D_k
//! definitions of SPEC §1 carried over unchanged, decided by the dimension-generic reference
//! fits of [`super::convex`].
//!
//! The wrench of force f at contact p is (f, ((p − o) × f) / L), with o the torque reference
//! point and L = max |p_i − o|, which only scales torque.

pub use super::balance::Forces;
use super::balance::{balanced, Frame};
use super::convex::{around_origin_from, cone_fit, hull_fit, simplex_holds_origin, Around, ConeFit, Face, MAX_WEIGHT};
use super::decide::{feasible_by, fingers_apart, is_zero_norm};
use super::geometry::MEMBER_TOL;
use super::lifted::lifted_direction;
use super::pyramid::{pyramid_edges, section_corners};
use super::{domain, AdhesionModel};
use crate::{Error, Result};
use nalgebra::{SVector, Vector3};
use serde::{Deserialize, Serialize};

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

/// The contacts of one solid, in sample order (index = row number).
#[derive(Clone, Debug, PartialEq)]
pub struct SolidSet {
    /// The contacts.
    pub contacts: Vec<SolidContact>,
    /// The volume centroid, where it is known (analytic solids, meshes): the torque reference
    /// point o. A contacts-only file has none, and o is the mean of the contact positions.
    pub centroid: Option<Vec3>,
}

/// How far the torque reference point may lie from the contacts, in sizes of the solid: beyond,
/// every contact's moment arm (p − o)/L is nearly the same, and the torques carry little more
/// than rounding.
pub const MAX_ORIGIN_REACH: f64 = 1e3;

/// Why a solid's contacts or its torque reference point are outside the input domain
/// ([`SolidSet::frame`]).
#[derive(Clone, Debug, PartialEq)]
pub enum FrameError {
    /// The contacts themselves.
    Set(String),
    /// Where the torque reference point lies (outside the coordinate limits, or too far from
    /// the contacts): a given `--origin`'s fault.
    Origin(String),
}

impl std::fmt::Display for FrameError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            FrameError::Set(m) | FrameError::Origin(m) => f.write_str(m),
        }
    }
}

/// Largest friction-pyramid edge count m (`--cone-edges`).
pub const MAX_CONE_EDGES: usize = 64;

impl SolidSet {
    /// Number of contacts N.
    pub fn len(&self) -> usize {
        self.contacts.len()
    }

    /// True when there are no contacts.
    pub fn is_empty(&self) -> bool {
        self.contacts.is_empty()
    }

    /// The torque frame (o, L) of SPEC §5 — o = `origin`, else the volume centroid, else the
    /// mean of the positions; L = max |p_i − o| — and the solid's own size S = max |p_i − p̄|
    /// about the mean p̄, or why the set is outside the input domain (docs/MODEL.md): the planar
    /// limits on counts, coordinates, extent and offset, points that span space (against S),
    /// normals that mostly point away from o, and o within [`MAX_ORIGIN_REACH`] · S of the
    /// contacts. Finger sizes are bounded against S, torques against L.
    pub fn frame(&self, origin: Option<Vec3>) -> std::result::Result<(Vec3, f64, f64), FrameError> {
        let n = self.len();
        if n < 4 {
            return Err(FrameError::Set(format!("need at least 4 contacts on a solid, found {n}")));
        }
        if n > domain::MAX_CONTACTS {
            return Err(FrameError::Set(format!("{n} contacts (at most {})", domain::MAX_CONTACTS)));
        }
        let show = |v: &Vec3| format!("({}, {}, {})", domain::show(v.x), domain::show(v.y), domain::show(v.z));
        if let Some((i, c)) = self.contacts.iter().enumerate().find(|(_, c)| c.p.amax() > domain::MAX_COORD) {
            return Err(FrameError::Set(format!(
                "contact {i} at {} is outside |x|, |y|, |z| ≤ {}",
                show(&c.p),
                domain::show(domain::MAX_COORD)
            )));
        }
        let mean = self.contacts.iter().fold(Vec3::zeros(), |a, c| a + c.p) / n as f64;
        let o = origin.or(self.centroid).unwrap_or(mean);
        if o.amax() > domain::MAX_COORD {
            return Err(FrameError::Origin(format!(
                "the torque reference point {} is outside |x|, |y|, |z| ≤ {}",
                show(&o),
                domain::show(domain::MAX_COORD)
            )));
        }
        let l = self.contacts.iter().map(|c| (c.p - o).norm()).fold(0.0, f64::max);
        let size = self.contacts.iter().map(|c| (c.p - mean).norm()).fold(0.0, f64::max);
        if !(l >= domain::EXTENT.0 && l <= domain::EXTENT.1) {
            return Err(FrameError::Set(format!(
                "the solid's extent L = {} is outside [{}, {}]; rescale the units",
                domain::show(l),
                domain::show(domain::EXTENT.0),
                domain::show(domain::EXTENT.1)
            )));
        }
        let far = self.contacts.iter().map(|c| c.p.norm()).fold(o.norm(), f64::max);
        if far > domain::MAX_OFFSET * l {
            return Err(FrameError::Set(format!(
                "the solid (extent {}) lies {} from the coordinate origin; move it closer (at most {} times its extent)",
                domain::show(l),
                domain::show(far),
                domain::show(domain::MAX_OFFSET)
            )));
        }
        // The spread's smallest principal extent: points on a plane or a line are no solid.
        let spread = self.contacts.iter().fold(nalgebra::Matrix3::zeros(), |a, c| {
            let d = c.p - mean;
            a + d * d.transpose()
        }) / n as f64;
        let thinnest = spread.symmetric_eigenvalues().min().max(0.0).sqrt();
        if thinnest < domain::MIN_AREA * size {
            return Err(FrameError::Set(format!(
                "the contacts lie in a plane or on a line (thinnest spread {} for a size of {}): sample the \
                 whole surface of a solid",
                domain::show(thinnest),
                domain::show(size)
            )));
        }
        if l > MAX_ORIGIN_REACH * size {
            return Err(FrameError::Origin(format!(
                "the torque reference point {} lies {} from the farthest contact, over {} times the solid's size {}; \
                 put --origin in or near the solid",
                show(&o),
                domain::show(l),
                domain::show(MAX_ORIGIN_REACH),
                domain::show(size)
            )));
        }
        let inward = self.contacts.iter().filter(|c| c.normal.dot(&(c.p - mean)) < 0.0).count();
        if 2 * inward > n {
            return Err(FrameError::Set(format!(
                "the normals point into the solid at {inward} of {n} contacts; give outward unit normals (negate nx, \
                 ny and nz)"
            )));
        }
        Ok((o, l, size))
    }

    /// Stable 64-bit content hash (xxh3) of the contact data, as [`super::ContactSet::hash`].
    pub fn hash(&self) -> u64 {
        let mut bytes = Vec::with_capacity(self.len() * 56);
        for c in &self.contacts {
            for v in c.p.iter().chain(c.normal.iter()).chain([&(c.reachable as u8 as f64)]) {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
        xxhash_rust::xxh3::xxh3_64(&bytes)
    }
}

/// The physics of a spatial problem (SPEC §1 and §5), as map files record it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidParams {
    /// Friction coefficient µ.
    pub mu: f64,
    /// Pull-off force f_po ≥ 0.
    #[serde(rename = "adhesion")]
    pub pull_off: f64,
    /// How D_k counts the remaining fingers' pull-off.
    pub adhesion_model: AdhesionModel,
    /// External wrench (F_X, F_Y, F_Z, T_X, T_Y, T_Z) at o, torque in force × length.
    pub wext: [f64; 6],
    /// Finger sphere radius r.
    pub radius: f64,
    /// Edges m of each friction pyramid.
    #[serde(rename = "cone_edges")]
    pub edges: usize,
    /// Soft fingers: torsional friction γ (a length), a moment τ about the normal with
    /// |τ| ≤ γ·f_n; 0 for point contacts (`--torsion`).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub torsion: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl SolidParams {
    /// Check every value alone, as [`super::Params::validate`] does; then against a solid of
    /// size `size` (finger radius and torsion) and torque scale `l` ([`domain::check_physics`]).
    pub fn validate(&self, size: f64, l: f64) -> Result<()> {
        super::params::check_values(self.mu, self.pull_off, self.radius, &self.wext)?;
        if !(self.torsion.is_finite() && self.torsion >= 0.0 && self.torsion <= domain::RADIUS.1 * size) {
            let msg = format!(
                "{} (a length ≥ 0, at most {} times the solid's size)",
                domain::show(self.torsion),
                domain::RADIUS.1
            );
            return Err(Error::param("--torsion", msg));
        }
        if !(3..=MAX_CONE_EDGES).contains(&self.edges) {
            return Err(Error::param(
                "--cone-edges",
                format!("{} (a pyramid has 3..={MAX_CONE_EDGES} edges)", self.edges),
            ));
        }
        let w = self.wext;
        domain::check_physics(self.mu, self.pull_off, self.radius, &w[..3], &w[3..], size, l)
    }
}

/// The wrench data of one contact, computed once.
#[derive(Clone, Debug, PartialEq)]
pub struct SolidRecord {
    /// Position p_i.
    pub position: Vec3,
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
    /// The torque reference point o.
    pub origin: Vec3,
    /// L = max |p_i − o|, which only scales torque.
    pub torque_scale: f64,
    /// M₂ as a bit matrix (row i, bit j set when {i, j} ∈ M₂), for [`Self::held_by_a_pair`].
    pairs: std::sync::OnceLock<Vec<u64>>,
    /// Per contact, what [`Self::balanced`] needs, and the corners of the pyramids' sections:
    /// derived from `records` and `params` here, which must not change after.
    frames: Vec<Frame>,
    corners: Vec<nalgebra::Vector2<f64>>,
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
        let (mut records, mut frames) = (Vec::with_capacity(contacts.len()), Vec::with_capacity(contacts.len()));
        for c in contacts {
            let pyramid = pyramid_edges(&c.normal, params.mu, params.edges);
            let (edges, scales): (Vec<_>, Vec<_>) = contact_edges(c, &pyramid, &params, &wrench, l).into_iter().unzip();
            frames.push(Frame::new(&c.normal, &edges, scales, &pyramid));
            records.push(SolidRecord {
                position: c.p,
                edges,
                push: wrench(c.p, -c.normal),
                centre: c.p + c.normal * params.radius,
                reachable: c.reachable,
            });
        }
        let w = params.wext;
        let wext = Wrench6::from_column_slice(&[w[0], w[1], w[2], w[3] / l, w[4] / l, w[5] / l]);
        let corners = section_corners(params.edges);
        SolidProblem { params, records, wext, origin, torque_scale: l, pairs: Default::default(), frames, corners }
    }

    /// Edge wrenches per contact: m, or 2m for soft fingers (the same for every contact).
    pub fn edges_per_contact(&self) -> usize {
        self.records.first().map_or(0, |r| r.edges.len())
    }

    /// Distinct, both reachable, and the finger spheres do not overlap (|c_i − c_j| ≥ 2r, with
    /// the planar model's relative slack of 10⁻¹²).
    pub fn compatible(&self, i: u32, j: u32) -> bool {
        let (a, b) = (&self.records[i as usize], &self.records[j as usize]);
        i != j && a.reachable && b.reachable && fingers_apart((a.centre - b.centre).norm_squared(), self.params.radius)
    }

    /// Whether a finger can be on every contact of `tuple` at once.
    pub fn feasible(&self, tuple: &[u32]) -> bool {
        feasible_by(tuple, |i| self.records[i as usize].reachable, |i, j| self.compatible(i, j))
    }

    /// I ∈ M_k: there are c_i in the pyramids with Σ G_i c_i = b_M = −w_ext + f_po Σ G_i n_i
    /// (not all zero when b_M = 0).
    /// Under the hull test a grasp also holds when two of its fingers do
    /// ([`Self::held_by_a_pair`]).
    pub fn equilibrium(&self, tuple: &[u32]) -> bool {
        if !self.feasible(tuple) {
            return false;
        }
        let test = self.equilibrium_test(tuple);
        self.fit(tuple, test).0 || self.held_by_a_pair(tuple, &test)
    }

    /// Whether `test` is the hull test and two of the (three or more) fingers of `tuple` hold
    /// the object alone: then the tuple does, the others pushing with zero force, whatever its
    /// own fit finds near the boundary of its hull (the hull of a superset contains the
    /// subset's). Part of the definition, so that M_k is monotone in the fingers as the physics
    /// is; the fast paths ask it first. M₂ is decided once, for every pair: by
    /// [`Self::prepare_pairs`] before a parallel fill, else here on first use, one thread alone
    /// (building it with rayon here, inside a caller's parallel loop, could steal that loop's
    /// work and re-enter this initialisation).
    pub fn held_by_a_pair(&self, tuple: &[u32], test: &Test) -> bool {
        *test == Test::Hull && tuple.len() >= 3 && self.some_pair_held(tuple)
    }

    /// Whether two of `contacts` are in M₂ (decided once, as [`Self::held_by_a_pair`] says).
    pub fn some_pair_held(&self, contacts: &[u32]) -> bool {
        let stride = self.records.len().div_ceil(64);
        let table = self.pairs.get_or_init(|| {
            let mut bits = vec![0u64; self.records.len() * stride];
            for (i, row) in bits.chunks_mut(stride).enumerate() {
                self.pair_row(i, row, &|a, b| self.equilibrium(&[a, b]));
            }
            bits
        });
        let held = |a: u32, b: u32| {
            let (i, j) = (a.min(b) as usize, a.max(b) as usize);
            table[i * stride + j / 64] >> (j % 64) & 1 == 1
        };
        (0..contacts.len()).any(|a| (a + 1..contacts.len()).any(|b| held(contacts[a], contacts[b])))
    }

    /// Whether map `id` asks [`Self::held_by_a_pair`]: hull tests (no load) of three or more
    /// fingers, in M_k for k ≥ 3 and in R's own test of D_k for k ≥ 4.
    pub fn needs_pairs(&self, id: crate::index::MapId) -> bool {
        let fingers = match id.kind {
            crate::index::MapKind::Equilibrium => id.k,
            crate::index::MapKind::Regrasp => id.k - 1,
        };
        self.load() == Load::None && fingers >= 3
    }

    /// Decide M₂ for every pair in parallel, by `held` (which must answer {i, j} ∈ M₂ as
    /// [`Self::equilibrium`] does; a fast backend passes its own, equal, decision), unless it is
    /// decided already. Call it outside any parallel loop.
    pub fn prepare_pairs(&self, held: impl Fn(u32, u32) -> bool + Sync) {
        use rayon::prelude::*;
        if self.pairs.get().is_some() {
            return;
        }
        let stride = self.records.len().div_ceil(64);
        let mut bits = vec![0u64; self.records.len() * stride];
        bits.par_chunks_mut(stride).enumerate().for_each(|(i, row)| self.pair_row(i, row, &held));
        let _ = self.pairs.set(bits);
    }

    /// Row i of the M₂ table: bit j for every j > i with `held(i, j)`.
    fn pair_row(&self, i: usize, row: &mut [u64], held: &(impl Fn(u32, u32) -> bool + ?Sized)) {
        for j in i + 1..self.records.len() {
            if held(i as u32, j as u32) {
                row[j / 64] |= 1 << (j % 64);
            }
        }
    }

    /// (R, ρ) ∈ D_k: R ∈ M_{k−1}, ρ compatible with R, and R holds the object against ρ's
    /// pull-off (and, under the exact model, its own).
    pub fn regrasp(&self, rest: &[u32], removed: u32) -> bool {
        self.regrasp_shape(rest, removed)
            && self.equilibrium(rest)
            && self.regrasp_test(rest, removed).is_none_or(|t| self.fit(rest, t).0)
    }

    /// ρ ∉ R and ρ compatible with every finger of R: the parts of (R, ρ) ∈ D_k that do not
    /// depend on R holding.
    pub fn regrasp_shape(&self, rest: &[u32], removed: u32) -> bool {
        !rest.contains(&removed) && rest.iter().all(|&i| self.compatible(i, removed))
    }

    /// Which kind of test M_k asks under these parameters; the GPU's kernels split on it too.
    pub fn load(&self) -> Load {
        match (self.params.pull_off > 0.0, self.params.wext == [0.0; 6]) {
            (false, true) => Load::None,
            (true, true) => Load::Witnessed,
            _ => Load::Target,
        }
    }

    /// The test I ∈ M_k asks of a feasible tuple.
    pub fn equilibrium_test(&self, tuple: &[u32]) -> Test {
        match self.load() {
            Load::Witnessed => return Test::Witnessed,
            Load::None => return Test::Hull, // b = 0 exactly, with a zero scale
            Load::Target => {}
        }
        let (b, scale) = self.target(&self.pulls(tuple));
        if self.zero(&b, scale) {
            Test::Hull
        } else {
            Test::Cone(b.normalize())
        }
    }

    /// The test (R, ρ) ∈ D_k asks of R once R holds, or `None` when the target b_D is zero (R
    /// then holds against it trivially).
    pub fn regrasp_test(&self, rest: &[u32], removed: u32) -> Option<Test> {
        let own = match self.params.adhesion_model {
            AdhesionModel::Exact => self.pulls(rest),
            AdhesionModel::Eq7 => (Wrench6::zeros(), 0.0),
        };
        let rho = &self.records[removed as usize].push;
        let pull = (own.0 + rho, own.1 + rho.norm());
        let (b, scale) = self.target(&pull);
        (!self.zero(&b, scale)).then(|| Test::Cone(b.normalize()))
    }

    /// Decide `test` on the edge wrenches of `tuple` by the reference fit, within the membership
    /// tolerance; a fit that cannot be certified is no member, except that an uncertified hull
    /// fit defers to the interior certificates ([`Self::hull_certificate`], then
    /// [`Self::balanced`]). With a
    /// "no", a unit direction that the fit found nearly separating (fast paths reuse it as a
    /// candidate certificate for the next tuple; nothing relies on it).
    pub fn fit(&self, tuple: &[u32], test: Test) -> (bool, Option<Wrench6>) {
        let gens = self.generators(tuple);
        match test {
            Test::Witnessed => (true, None),
            // The origin in the convex hull of the edge wrenches (forces not all zero), by the
            // lifted distance (≤ the hull distance, and equal to it to 10⁻¹⁸ relative here).
            Test::Hull => {
                let fit: ConeFit<7> = hull_fit(&gens);
                // A fit that could not certify itself (a rounding exit) still holds where an
                // interior certificate does, which a certified fit always agrees with
                // ([`Self::hull_certificate`], [`Self::balanced`]).
                let held = if fit.certified {
                    fit.distance <= MEMBER_TOL
                } else {
                    self.hull_certificate(tuple).0 == Some(true) || self.balanced(tuple)
                };
                (held, (!held).then(|| Wrench6::from_fn(|r, _| fit.residual[r]).normalize()))
            }
            Test::Cone(b) => {
                let fit = cone_fit(&gens, &b);
                let held = fit.certified && fit.distance <= MEMBER_TOL;
                (held, (!held).then(|| fit.residual.normalize()))
            }
        }
    }

    /// Whether unit direction `y` proves that `test` fails on `tuple`, whatever the fit would
    /// find.
    /// - Hull: every edge wrench has g·y ≤ −10⁻⁶; the hull then lies at least that far from the
    ///   origin, and the lifted distance at least 10⁻⁶/√2.
    /// - Cone: b̂·y ≥ 10⁻⁶ and b̂·y ≥ 10⁶·max(0, max g·y) + 2·10⁻⁷. A "yes" of the fit is certified
    ///   only with Σα_j ≤ 10⁶ ([`MAX_WEIGHT`]; the g_j are unit) and a residual ≤ 10⁻⁹ recomputed
    ///   from α, which rounds by at most (n + 1)·u·(1 + Σα_j) ≤ 5.7·10⁻⁸ (u = 2⁻⁵³) for the n ≤ 512
    ///   generators of k ≤ 4 soft fingers with m ≤ 64. Then b̂·y = r·y + Σ α_j g_j·y ≤ 5.8·10⁻⁸ +
    ///   10⁶·max(0, max g·y), and the dot products of unit
    ///   vectors round by about 10⁻¹⁵ (10⁻⁹ after the factor 10⁶): so where this holds the fit
    ///   cannot certify a "yes". A strict separation (every g·y < 0) needs only the first
    ///   condition; the second lets a direction that the cone's generators only nearly annihilate
    ///   (two contacts: [`SolidProblem::line_direction`]) decide too.
    pub fn separates(&self, tuple: &[u32], test: &Test, y: &Wrench6) -> bool {
        let most = || {
            tuple
                .iter()
                .flat_map(|&i| self.records[i as usize].edges.iter().map(|g| g.dot(y)))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        match test {
            Test::Witnessed => false,
            Test::Hull => self.separates_hull(tuple, y),
            Test::Cone(b) => {
                let by = b.dot(y);
                by >= SEPARATION && by >= MAX_WEIGHT * most().max(0.0) + WEIGHT_SLACK
            }
        }
    }

    /// [`Self::separates`] for the hull test: every edge wrench of `contacts` has g·y ≤ −10⁻⁶.
    /// The tuple's check is the conjunction of its contacts' (each dot product is computed
    /// alike), so a direction checked once on some contacts needs checking only on the others.
    pub fn separates_hull(&self, contacts: &[u32], y: &Wrench6) -> bool {
        contacts.iter().all(|&i| self.records[i as usize].edges.iter().all(|g| g.dot(y) <= -SEPARATION))
    }

    /// For two point contacts, the unit functional y that measures a wrench's moment about the
    /// line through them: every force at either contact has zero moment about that line, so
    /// each of their generators has g·y = 0 up to rounding, and a cone target with a moment about
    /// the line is separated by ±y ([`Self::separates`]' second condition). `None` for contacts
    /// at one point, and for soft fingers, whose torsion about the normals has a moment about
    /// the line.
    pub fn line_direction(&self, i: u32, j: u32) -> Option<Wrench6> {
        if self.params.torsion > 0.0 {
            return None;
        }
        let (p, q) = (self.records[i as usize].position, self.records[j as usize].position);
        let u = (q - p).try_normalize(0.0)?;
        // A wrench (f, t) with t = (x − o) × f / L has moment u·((x − p) × f) = L u·t − (u × a)·f
        // about the line, with a = p − o.
        let ua = u.cross(&(p - self.origin));
        let l = self.torque_scale;
        Wrench6::from_column_slice(&[-ua.x, -ua.y, -ua.z, l * u.x, l * u.y, l * u.z]).try_normalize(0.0)
    }

    /// The hull test without a fit where a certificate settles it: `Some(true)` where the origin
    /// lies at least [`super::convex::INTERIOR_MARGIN`] deep inside the hull of the edge wrenches
    /// (by the simplex of [`simplex_holds_origin`]), `Some(false)` by a separating direction
    /// ([`Self::separates`]), with the direction; `None` otherwise. The "yes" is the
    /// reference's: a certified hull fit cannot end elsewhere than at a zero residual then (its
    /// lifted cone is pointed, and a stop on the KKT conditions at a residual r needs the origin
    /// within about 4.3·10⁻⁹ − |r| of the hull's boundary: docs/BACKENDS.md, "Solids"), and an
    /// uncertified hull fit defers to this same certificate.
    ///
    /// Both come from the small fit of [`around_origin_from`], started from the face where the
    /// same fit on the tuple's other contacts (all but the first) stops ([`Self::rest_face`];
    /// for one contact, from no point): a pure function of the tuple, so every backend that
    /// asks gets the same answer, in a few steps where the face is most of the way.
    pub fn hull_certificate(&self, tuple: &[u32]) -> (Option<bool>, Option<Wrench6>) {
        self.hull_certificate_from(tuple, &self.rest_face(tuple.get(1..).unwrap_or_default()))
    }

    /// [`Self::hull_certificate`] with the face of `tuple[1..]` given (kept by a caller that
    /// decides many tuples with the same other contacts). `rest_face` must be
    /// [`Self::rest_face`] of `tuple[1..]` for the answer to be the reference's.
    pub fn hull_certificate_from(&self, tuple: &[u32], rest_face: &[usize]) -> (Option<bool>, Option<Wrench6>) {
        let gens = self.generators(tuple);
        let start: Vec<usize> = rest_face.iter().map(|&j| j + self.edges_per_contact()).collect();
        match around_origin_from(&gens, &start) {
            Around::Simplex(s) => (simplex_holds_origin(&gens, &s).then_some(true), None),
            Around::Outside(v, _) => {
                let y = -v.normalize();
                (self.separates(tuple, &Test::Hull, &y).then_some(false), Some(y))
            }
            Around::Unknown => (None, None),
        }
    }

    /// A direction that separates the hull of three point contacts' edge wrenches from the
    /// origin ([`Self::separates_hull`]), built in their plane ([`super::lifted`]); `None` where
    /// that construction finds none, for other sizes and for soft fingers. No fit.
    pub fn lifted_separation(&self, tuple: &[u32]) -> Option<Wrench6> {
        let &[a, b, c] = tuple else { return None };
        if self.params.torsion > 0.0 {
            return None;
        }
        let at = [a, b, c].map(|i| i as usize);
        let positions = at.map(|i| self.records[i].position);
        let pyramids = at.map(|i| &self.frames[i].pyramid[..]);
        lifted_direction(positions, pyramids, &self.origin, self.torque_scale).filter(|y| self.separates_hull(tuple, y))
    }

    /// The hull test's "yes" for three contacts by three balanced forces strictly inside their
    /// pyramids ([`super::balance`]), and for four by any three of them, with X put either way
    /// ([`Forces`]): where it holds, the origin lies at least
    /// [`super::convex::INTERIOR_MARGIN`] deep inside the hull, so it is the reference's "yes"
    /// as [`Self::hull_certificate`]'s is, and an uncertified hull fit asks it too. No fit:
    /// some hundreds of operations where the small fit takes thousands. `false` proves nothing.
    pub fn balanced(&self, tuple: &[u32]) -> bool {
        self.balanced_by(tuple, Forces::NearAxes) || self.balanced_by(tuple, Forces::InsidePyramids)
    }

    /// [`Self::balanced`] with X put one way (a caller may ask the cheap way first and other
    /// certificates between).
    pub fn balanced_by(&self, tuple: &[u32], how: Forces) -> bool {
        match *tuple {
            [a, b, c] => self.triple_balanced([a, b, c], how),
            // The hull of four contacts holds the hull of any three.
            [a, b, c, d] => {
                [[b, c, d], [a, c, d], [a, b, d], [a, b, c]].into_iter().any(|t| self.triple_balanced(t, how))
            }
            _ => false,
        }
    }

    fn triple_balanced(&self, tuple: [u32; 3], how: Forces) -> bool {
        let at = tuple.map(|i| i as usize);
        let (records, frames) = (at.map(|i| &self.records[i]), at.map(|i| &self.frames[i]));
        let edges = records.map(|r| &r.edges[..]);
        balanced(records.map(|r| r.position), frames, edges, self.params.mu, &self.corners, how)
    }

    /// Where the small fit on the edge wrenches of `contacts` stops short of the origin, as
    /// indices into them (empty where it does not, and for no contacts): the start of
    /// [`Self::hull_certificate`] for the tuples that add one contact in front.
    pub fn rest_face(&self, contacts: &[u32]) -> Face {
        match around_origin_from(&self.generators(contacts), &[]) {
            Around::Outside(_, face) => face,
            _ => Vec::new(),
        }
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

    fn generators(&self, tuple: &[u32]) -> Vec<Wrench6> {
        let mut gens = Vec::with_capacity(tuple.len() * self.edges_per_contact());
        for &i in tuple {
            gens.extend_from_slice(&self.records[i as usize].edges);
        }
        gens
    }
}

/// A contact's edge wrenches, normalised: (e_j, (p − o) × e_j / L) for each pyramid edge e_j;
/// for a soft finger (γ > 0) instead each edge twice, with the moment ±γ·n about the normal
/// added. Their cone is exactly the pyramid model of a soft finger: a combination puts the force
/// Σ α_j e_j, whose normal part is f_n = Σ α_j (every edge has n-component 1), with a torsion
/// anywhere in [−γ·f_n, γ·f_n]. Each comes with its weight in one unit of its edge
/// ([`Frame`]'s scales): its length before normalising, halved for a soft finger's two, whose
/// mean is the edge's own wrench.
fn contact_edges(
    c: &SolidContact,
    pyramid: &[Vec3],
    params: &SolidParams,
    wrench: &dyn Fn(Vec3, Vec3) -> Wrench6,
    l: f64,
) -> Vec<(Wrench6, f64)> {
    if params.torsion == 0.0 {
        return pyramid.iter().map(|&e| unit(wrench(c.p, e), 1.0)).collect();
    }
    let twist = -c.normal * (params.torsion / l);
    pyramid
        .iter()
        .flat_map(|&e| {
            let w = wrench(c.p, e);
            [1.0, -1.0].map(|sign| {
                let t = twist * sign;
                unit(Wrench6::from_column_slice(&[w[0], w[1], w[2], w[3] + t.x, w[4] + t.y, w[5] + t.z]), 0.5)
            })
        })
        .collect()
}

/// `w` normalised, with `share` of its length.
fn unit(w: Wrench6, share: f64) -> (Wrench6, f64) {
    (w.normalize(), w.norm() * share)
}

/// The margin of a separating direction ([`SolidProblem::separates`]).
const SEPARATION: f64 = 1e-6;
/// What a certified fit's "yes" can put on b̂·y beyond its weight's share, rounding included
/// ([`SolidProblem::separates`]): the tolerance plus the rounding of the residual, (n + 1)·u·(1 +
/// Σα) with u = 2⁻⁵³, for the most generators a tuple can have, with a factor of three to spare.
const WEIGHT_SLACK: f64 = 2e-7;
const _: () = {
    let most = (2 * crate::index::MAX_K * MAX_CONE_EDGES + 1) as f64;
    assert!(most * (f64::EPSILON / 2.0) * (1.0 + MAX_WEIGHT) + MEMBER_TOL <= WEIGHT_SLACK / 3.0);
};

/// The load on a grasp, which decides what M_k's tests ask.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Load {
    /// No adhesion and no external wrench: b = 0 exactly, the hull test.
    None,
    /// Adhesion and no external wrench: every feasible tuple holds ([`Test::Witnessed`]).
    Witnessed,
    /// A target b to be decided tuple by tuple.
    Target,
}

/// What deciding a tuple asks of its edge wrenches.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Test {
    /// Nothing: with adhesion and no external wrench, b_M = f_po Σ G_i n_i is held by the
    /// contact forces c_i = f_po n_i, each on its pyramid's axis (not all zero, so also when
    /// b_M = 0). Exact, with no tolerance, so no fit is asked.
    Witnessed,
    /// The origin in their convex hull (b = 0, forces not all zero).
    Hull,
    /// The unit target b̂ in their cone.
    Cone(Wrench6),
}
