//! The map definitions of SPEC §1, one tuple at a time, in f64. This is the reference
//! answer: every backend reproduces these bits.

use super::geometry::{cone_distance, hull_distance, MEMBER_TOL};
use super::{norm3, AdhesionModel, Problem, Wrench};

/// |b| at or below this fraction of the magnitudes that make it up counts as b = 0.
pub const ZERO_TARGET_REL: f64 = 1e-9;

/// Geometric feasibility of a tuple: pairwise compatible (distinct, reachable, discs apart).
pub fn feasible(p: &Problem, tuple: &[u32]) -> bool {
    feasible_by(tuple, |i| p.records[i as usize].reachable, |i, j| p.compatible(i, j))
}

/// The feasibility rule of both dimensions: a lone finger needs a reachable contact, several need
/// every pair compatible (which implies reachable).
#[inline]
pub fn feasible_by(tuple: &[u32], reachable: impl Fn(u32) -> bool, compatible: impl Fn(u32, u32) -> bool) -> bool {
    match tuple {
        [i] => reachable(*i),
        _ => (0..tuple.len()).all(|a| (a + 1..tuple.len()).all(|b| compatible(tuple[a], tuple[b]))),
    }
}

/// Two fingers of `radius` whose centres lie `distance_squared` apart do not overlap: the
/// distance is at least 2r, with a relative slack of 10⁻¹² so that touching fingers count as
/// apart (discs in the plane, spheres in space).
#[inline]
pub fn fingers_apart(distance_squared: f64, radius: f64) -> bool {
    let d = 2.0 * radius;
    distance_squared >= d * d * (1.0 - 1e-12)
}

/// Membership of a tuple of map `id`: an ascending M_k tuple, or (R ascending, ρ) for D_k.
pub fn member(p: &Problem, id: crate::index::MapId, tuple: &[u32]) -> bool {
    match id.kind {
        crate::index::MapKind::Equilibrium => equilibrium(p, tuple),
        crate::index::MapKind::Regrasp => {
            let (rest, removed) = tuple.split_at(tuple.len() - 1);
            regrasp(p, rest, removed[0])
        }
    }
}

/// I ∈ M_k: the feasible tuple can hold the object (SPEC §1, the paper's Eqs. 1–5).
pub fn equilibrium(p: &Problem, tuple: &[u32]) -> bool {
    feasible(p, tuple) && holds(p, tuple)
}

/// (R, ρ) ∈ D_k: removing finger `removed` from the feasible grasp R ∪ {ρ} leaves R holding
/// the object against ρ's pull-off (SPEC §1, the paper's Eqs. 6–7).
pub fn regrasp(p: &Problem, rest: &[u32], removed: u32) -> bool {
    if rest.contains(&removed) || !feasible(p, rest) {
        return false;
    }
    if !rest.iter().all(|&i| p.compatible(i, removed)) {
        return false;
    }
    holds(p, rest) && resists_pull_off(p, rest, removed)
}

/// The force part of M_k for a tuple already known to be feasible: there are c_i ∈ K_i
/// with Σ G_i c_i = b_M = −w_ext + f_po Σ G_i n_i (not all zero when b_M = 0). Under the
/// adhesion witness ([`super::Params::witnessed`]) there is nothing to test.
pub fn holds(p: &Problem, tuple: &[u32]) -> bool {
    p.params.witnessed() || reachable_target(p, tuple, equilibrium_target(p, tuple))
}

/// The pull-off part of D_k for R ∪ {ρ} already known to be feasible with R ∈ M_{k−1}.
pub fn resists_pull_off(p: &Problem, rest: &[u32], removed: u32) -> bool {
    let (b, scale) = regrasp_target(p, rest, removed);
    if is_zero(&b, scale) {
        return true; // nothing to resist: R ∈ M_{k−1} suffices
    }
    cone_distance(&generators(p, rest), &b.normalize()) <= MEMBER_TOL
}

/// b_D and the scale of its zero test. The exact operation order is part of the definition:
/// fast backends repeat it in f64 so that b = 0 is decided identically.
pub fn regrasp_target(p: &Problem, rest: &[u32], removed: u32) -> (Wrench, f64) {
    let (own, own_scale) = remaining_pulls(p, rest);
    let rho = &p.records[removed as usize];
    let pull = [0, 1, 2].map(|c| rho.push[c] + own[c]);
    let (b, scale) = Load::of(p).target(pull, rho.push_norm + own_scale);
    (Wrench::from(b), scale)
}

/// What the fingers that stay pull in b_D: Σ_R G_i n_i and Σ_R |G_i n_i| under the exact
/// model (in R's order), nothing under the paper's Eq. 7.
pub fn remaining_pulls(p: &Problem, rest: &[u32]) -> ([f64; 3], f64) {
    match p.params.adhesion_model {
        AdhesionModel::Exact => pulls(p, rest),
        AdhesionModel::Eq7 => ([0.0; 3], 0.0),
    }
}

/// Σ G_i n_i and Σ |G_i n_i| over `tuple`, in its order.
fn pulls(p: &Problem, tuple: &[u32]) -> ([f64; 3], f64) {
    tuple.iter().fold(([0.0; 3], 0.0), |(s, m), &i| {
        let r = &p.records[i as usize];
        ([s[0] + r.push[0], s[1] + r.push[1], s[2] + r.push[2]], m + r.push_norm)
    })
}

/// b_M = −w_ext + f_po Σ G_i n_i over the tuple (in tuple order), with its zero-test scale.
pub fn equilibrium_target(p: &Problem, tuple: &[u32]) -> (Wrench, f64) {
    let (sum, mag) = pulls(p, tuple);
    let (b, scale) = Load::of(p).target(sum, mag);
    (Wrench::from(b), scale)
}

/// The load of a problem for its balance target b = −w_ext + f_po·s with zero-test scale
/// |w_ext| + f_po·m, where s is the sum of the pulling fingers' push wrenches G_i n_i and m the
/// sum of their norms: the one formula behind b_M and b_D ([`Load::target`]). The CPU backend
/// evaluates it lane by lane; `balance_target` in shaders/maps.wgsl is its f32 twin. The
/// fields are copied out of the problem so that lane loops keep them in registers.
#[derive(Clone, Copy, Debug)]
pub struct Load {
    wext: [f64; 3],
    wext_norm: f64,
    pull_off: f64,
}

impl Load {
    /// The external wrench (in wrench coordinates), its norm and f_po of `p`.
    pub fn of(p: &Problem) -> Load {
        Load { wext: [p.wext.x, p.wext.y, p.wext.z], wext_norm: p.wext_norm, pull_off: p.params.pull_off }
    }

    /// The target of one tuple: the one place the formula is written. Inlined into the CPU's
    /// lane loops, which vectorise it.
    #[inline(always)]
    pub fn target(&self, sum: [f64; 3], mag: f64) -> ([f64; 3], f64) {
        let f = self.pull_off;
        ([0, 1, 2].map(|c| -self.wext[c] + sum[c] * f), self.wext_norm + f * mag)
    }
}

fn reachable_target(p: &Problem, tuple: &[u32], (b, scale): (Wrench, f64)) -> bool {
    let gens = generators(p, tuple);
    if is_zero(&b, scale) {
        // Eq. 5: the origin in the convex hull of the edge wrenches (forces not all zero).
        hull_distance(&gens, &Wrench::zeros()) <= MEMBER_TOL
    } else {
        cone_distance(&gens, &b.normalize()) <= MEMBER_TOL
    }
}

/// Whether a target counts as b = 0.
#[inline]
pub fn is_zero(b: &Wrench, scale: f64) -> bool {
    is_zero_norm(norm3(b), scale)
}

/// [`is_zero`] from |b| (by [`norm3`]'s operation order) and the scale.
#[inline(always)]
pub fn is_zero_norm(norm: f64, scale: f64) -> bool {
    scale == 0.0 || norm <= ZERO_TARGET_REL * scale
}

fn generators(p: &Problem, tuple: &[u32]) -> Vec<Wrench> {
    tuple.iter().flat_map(|&i| p.records[i as usize].edges).collect()
}
