//! The map definitions of SPEC §1, one tuple at a time, in f64. This is the reference
//! answer: every backend reproduces these bits.

use super::geometry::{cone_distance, hull_distance, MEMBER_TOL};
use super::{AdhesionModel, Problem, Wrench};

/// |b| at or below this fraction of the magnitudes that make it up counts as b = 0.
pub const ZERO_TARGET_REL: f64 = 1e-9;

/// Geometric feasibility of a tuple: pairwise compatible (distinct, reachable, discs apart).
pub fn feasible(p: &Problem, tuple: &[u32]) -> bool {
    if tuple.len() == 1 {
        return p.records[tuple[0] as usize].reachable;
    }
    (0..tuple.len()).all(|a| (a + 1..tuple.len()).all(|b| p.compatible(tuple[a], tuple[b])))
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
    let pushes = tuple.iter().map(|&i| p.records[i as usize].push);
    reachable_target(p, tuple, target(p, pushes))
}

/// The pull-off part of D_k for R ∪ {ρ} already known to be feasible with R ∈ M_{k−1}.
pub fn resists_pull_off(p: &Problem, rest: &[u32], removed: u32) -> bool {
    let f = p.params.pull_off;
    let own = match p.params.adhesion_model {
        AdhesionModel::Exact => rest
            .iter()
            .fold(Wrench::zeros(), |a, &i| a + p.records[i as usize].push),
        AdhesionModel::Eq7 => Wrench::zeros(),
    };
    let pushes_scale: f64 = match p.params.adhesion_model {
        AdhesionModel::Exact => rest
            .iter()
            .map(|&i| p.records[i as usize].push.norm())
            .sum(),
        AdhesionModel::Eq7 => 0.0,
    };
    let rho = p.records[removed as usize].push;
    let b = -p.wext + (rho + own) * f;
    let scale = p.wext.norm() + f * (rho.norm() + pushes_scale);
    if is_zero(&b, scale) {
        return true; // nothing to resist: R ∈ M_{k−1} suffices
    }
    cone_distance(&generators(p, rest), &b.normalize()) <= MEMBER_TOL
}

/// b = −w_ext + f_po Σ pushes, with the scale its zero test is relative to.
fn target(p: &Problem, pushes: impl Iterator<Item = Wrench>) -> (Wrench, f64) {
    let f = p.params.pull_off;
    let (sum, mag) = pushes.fold((Wrench::zeros(), 0.0), |(s, m), w| (s + w, m + w.norm()));
    (-p.wext + sum * f, p.wext.norm() + f * mag)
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

fn is_zero(b: &Wrench, scale: f64) -> bool {
    scale == 0.0 || b.norm() <= ZERO_TARGET_REL * scale
}

fn generators(p: &Problem, tuple: &[u32]) -> Vec<Wrench> {
    tuple
        .iter()
        .flat_map(|&i| p.records[i as usize].edges)
        .collect()
}
