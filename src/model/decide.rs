//! The map definitions of SPEC §1, one tuple at a time, in f64. This is the reference
//! answer: every backend reproduces these bits.

use super::geometry::{cone_distance, hull_distance, MEMBER_TOL};
use super::{norm3, AdhesionModel, Problem, Wrench};

/// |b| at or below this fraction of the magnitudes that make it up counts as b = 0.
pub const ZERO_TARGET_REL: f64 = 1e-9;

/// Geometric feasibility of a tuple: pairwise compatible (distinct, reachable, discs apart).
pub fn feasible(p: &Problem, tuple: &[u32]) -> bool {
    if tuple.len() == 1 {
        return p.records[tuple[0] as usize].reachable;
    }
    (0..tuple.len()).all(|a| (a + 1..tuple.len()).all(|b| p.compatible(tuple[a], tuple[b])))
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
/// with Σ G_i c_i = b_M = −w_ext + f_po Σ G_i n_i (not all zero when b_M = 0).
pub fn holds(p: &Problem, tuple: &[u32]) -> bool {
    reachable_target(p, tuple, equilibrium_target(p, tuple))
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
    let f = p.params.pull_off;
    let (own, own_scale) = match p.params.adhesion_model {
        AdhesionModel::Exact => rest.iter().fold((Wrench::zeros(), 0.0), |(s, m), &i| {
            let r = &p.records[i as usize];
            (s + r.push, m + r.push_norm)
        }),
        AdhesionModel::Eq7 => (Wrench::zeros(), 0.0),
    };
    let rho = &p.records[removed as usize];
    (-p.wext + (rho.push + own) * f, p.wext_norm + f * (rho.push_norm + own_scale))
}

/// b_M = −w_ext + f_po Σ G_i n_i over the tuple (in tuple order), with its zero-test scale.
pub fn equilibrium_target(p: &Problem, tuple: &[u32]) -> (Wrench, f64) {
    let f = p.params.pull_off;
    let (sum, mag) = tuple.iter().fold((Wrench::zeros(), 0.0), |(s, m), &i| {
        let r = &p.records[i as usize];
        (s + r.push, m + r.push_norm)
    });
    (-p.wext + sum * f, p.wext_norm + f * mag)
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
    scale == 0.0 || norm3(b) <= ZERO_TARGET_REL * scale
}

fn generators(p: &Problem, tuple: &[u32]) -> Vec<Wrench> {
    tuple.iter().flat_map(|&i| p.records[i as usize].edges).collect()
}
