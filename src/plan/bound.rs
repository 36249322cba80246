//! The heuristic's cost-per-radian bound λ: no roll of the maps turns the object by |Δθ| for
//! less than λ·|Δθ| of finger travel, so λ × (rotation still to go) never over-estimates the
//! rest of a plan (places and removes do not turn the object). The argument is in
//! docs/PLANNER.md ("The heuristic"); here are the two computations.
//!
//! - Two-finger rolls: λ₂ is the least cost / |Δθ| over every roll edge of M2, each computed
//!   exactly as the search computes it (mean turn, finger-centre travel) — for N up to
//!   [`super::DENSE_PAIRS_N`]; beyond, the bound below with k = 2.
//! - Rolls of k ≥ 3 fingers: M_k is too large to enumerate, so λ_k is bounded. A k-roll turns
//!   the object by the mean t of its fingers' own turns t_f, and costs Σ_f D_f(t) with
//!   D_f(t) = |R(t)·q_j − q_i| for finger f moving from contact i to j. The own turns (of one
//!   sign: the search takes no roll with a counter-turning finger) are binned on a log scale;
//!   for every bin B of the mean, ψ_B(f) ≤ min over t ∈ B of D_f(t)/|t| (D_f is
//!   |q_j|-Lipschitz in t), and a k-roll whose mean lies in B costs at least |t| times the
//!   least sum of ψ_B over k moves whose own-turn bins can average into B.

use super::kinematics::{forward, Kinematics};
use super::MapSource;

/// Own-turn and mean-turn bins of the binned bound (accuracy against time: about 32³/6 bin
/// triples per mean bin).
const BINS: usize = 32;
/// Sub-intervals of a mean bin over which D_f(t)/|t| is bounded by Lipschitz continuity.
const SUB: usize = 8;

/// λ_k for plans with up to `fingers` fingers over `maps`, by the number of fingers k rolling:
/// entry k for k = 2..=min(F, K), the others infinite (and every entry 0 when no roll exists at
/// all). λ is the least of them. `interrupt` stops the pair scan.
pub(super) fn cost_per_radian(
    kin: &Kinematics,
    maps: &dyn MapSource,
    fingers: usize,
    interrupt: &dyn Fn() -> bool,
) -> Option<Vec<f64>> {
    let top = fingers.min(maps.fingers());
    let mut by_k = vec![f64::INFINITY; top + 1];
    if top >= 2 {
        by_k[2] =
            if kin.n() <= super::DENSE_PAIRS_N { two_finger(kin, maps, interrupt)? } else { multi_finger(kin, 2) };
    }
    for (k, lambda) in by_k.iter_mut().enumerate().skip(3) {
        *lambda = multi_finger(kin, k);
    }
    if by_k.iter().all(|l| !l.is_finite()) {
        by_k.fill(0.0);
    }
    Some(by_k)
}

fn two_finger(kin: &Kinematics, maps: &dyn MapSource, interrupt: &dyn Fn() -> bool) -> Option<f64> {
    let mut best = f64::INFINITY;
    for j in 1..kin.n() as u32 {
        if interrupt() {
            return None;
        }
        for i in (0..j).filter(|&i| maps.equilibrium(&[i, j])) {
            for d in [1, -1] {
                let Some((dt, _, cost, mut next)) = kin.forward_roll(&[i, j], d, 0.0) else {
                    continue;
                };
                next.sort_unstable();
                if dt != 0.0 && maps.equilibrium(&next) {
                    best = best.min(cost / dt.abs());
                }
            }
        }
    }
    Some(best)
}

/// One finger's roll move: contacts i → j and its own turn.
struct Move {
    i: u32,
    j: u32,
    turn: f64,
}

/// A lower bound on cost / |Δθ| of any k-finger roll, both directions (for k = 2 only where
/// M2 is too large to scan).
fn multi_finger(kin: &Kinematics, k: usize) -> f64 {
    [1, -1].into_iter().map(|d| multi_finger_dir(kin, k, d)).fold(f64::INFINITY, f64::min)
}

fn multi_finger_dir(kin: &Kinematics, k: usize, d: i32) -> f64 {
    let moves: Vec<Move> = (0..kin.n() as u32)
        .filter(|&i| kin.reachable[i as usize] && kin.reachable[kin.step(i, d) as usize])
        .map(|i| Move { i, j: kin.step(i, d), turn: kin.roll_turn(i, d) })
        .filter(|m| forward(m.turn, d))
        .collect();
    if moves.len() < k {
        return f64::INFINITY;
    }
    // Every turn has the sign −d (the planner's rule), so magnitudes order them.
    let sign = -(d as f64);
    let small = moves.iter().map(|m| m.turn.abs()).fold(f64::INFINITY, f64::min);
    let large = moves.iter().map(|m| m.turn.abs()).fold(0.0, f64::max);
    if large <= small {
        // Every move turns alike: the mean is that turn, and each finger costs its own D(t).
        let mut costs: Vec<f64> = moves.iter().map(|m| ratio_at(kin, m, sign * small)).collect();
        costs.sort_by(f64::total_cmp);
        return costs[..k].iter().sum();
    }
    // Bin edges, ascending, on a log scale of |t|: fine samplings turn ~10⁻³ rad a step while a
    // corner may turn 2 rad, and a bin must stay narrow against the turns in it for the
    // Lipschitz bound to bite.
    let ratio = (large / small).powf(1.0 / BINS as f64);
    let mut magnitudes: Vec<f64> = (0..=BINS).map(|b| small * ratio.powi(b as i32)).collect();
    magnitudes[BINS] = large;
    let edges: Vec<f64> = if sign > 0.0 { magnitudes } else { magnitudes.into_iter().rev().map(|x| -x).collect() };
    let bin_of = |t: f64| edges.partition_point(|&e| e <= t).clamp(1, BINS) - 1;
    let edge = |b: usize| edges[b];
    // Means within `tol` of an edge are bounded in the bin on either side: sums of edges round.
    let tol = 1e-9 * large;
    let mut best = f64::INFINITY;
    for mb in 0..BINS {
        let (a, b) = (edge(mb), edge(mb + 1));
        // Cheapest move per own-turn bin, for a mean turn in [a, b].
        let mut cheapest = [f64::INFINITY; BINS];
        for m in &moves {
            let c = &mut cheapest[bin_of(m.turn)];
            *c = c.min(ratio_over(kin, m, a - tol, b + tol));
        }
        best = best.min(least_sum(&cheapest, k, |bins: &[usize]| {
            // Own turns in these bins average to somewhere in [Σ low edges, Σ high edges] / k.
            let low = bins.iter().map(|&x| edge(x)).sum::<f64>() / k as f64;
            let high = bins.iter().map(|&x| edge(x + 1)).sum::<f64>() / k as f64;
            low < b - tol && high > a + tol
        }));
    }
    best
}

/// min over k bins (with repetition, ascending) accepted by `fits` of the sum of their values.
fn least_sum(values: &[f64], k: usize, fits: impl Fn(&[usize]) -> bool) -> f64 {
    fn go(
        values: &[f64],
        k: usize,
        from: usize,
        chosen: &mut Vec<usize>,
        sum: f64,
        best: &mut f64,
        fits: &dyn Fn(&[usize]) -> bool,
    ) {
        if sum >= *best {
            return;
        }
        if chosen.len() == k {
            if fits(chosen) {
                *best = sum;
            }
            return;
        }
        for b in from..values.len() {
            if values[b].is_finite() {
                chosen.push(b);
                go(values, k, b, chosen, sum + values[b], best, fits);
                chosen.pop();
            }
        }
    }
    let mut best = f64::INFINITY;
    go(values, k, 0, &mut Vec::with_capacity(k), 0.0, &mut best, &fits);
    best
}

/// D(t) = |R(t)·q_j − q_i|: the finger's travel when the object turns by t.
fn travel(kin: &Kinematics, m: &Move, t: f64) -> f64 {
    (super::rotate(kin.q[m.j as usize], t) - kin.q[m.i as usize]).norm()
}

fn ratio_at(kin: &Kinematics, m: &Move, t: f64) -> f64 {
    if t == 0.0 {
        f64::INFINITY
    } else {
        travel(kin, m, t) / t.abs()
    }
}

/// A lower bound on D(t)/|t| over t ∈ [a, b]: on each sub-interval, D ≥ D(mid) − |q_j|·w/2 and
/// |t| ≤ the larger end's magnitude.
fn ratio_over(kin: &Kinematics, m: &Move, a: f64, b: f64) -> f64 {
    let lip = kin.q[m.j as usize].norm();
    let w = (b - a) / SUB as f64;
    (0..SUB)
        .map(|s| {
            let (x, y) = (a + w * s as f64, a + w * (s + 1) as f64);
            let d = (travel(kin, m, (x + y) / 2.0) - lip * w / 2.0).max(0.0);
            d / x.abs().max(y.abs())
        })
        .fold(f64::INFINITY, f64::min)
}
