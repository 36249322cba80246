//! The heuristic's cost-per-radian bound λ: no roll of the maps turns the object by |Δθ| for
//! less than λ·|Δθ| of finger travel, so λ × (rotation still to go) never over-estimates the
//! rest of a plan (places and removes do not turn the object). The argument is in
//! docs/PLANNER.md ("The heuristic"); here are the two computations.
//!
//! - Two-finger rolls: λ₂ is the least cost / |Δθ| over every roll edge of M2, each computed
//!   exactly as the search computes it (mean turn, finger-centre travel) — for N up to
//!   [`super::DENSE_PAIRS_N`]; beyond, the bound below with k = 2.
//! - Two-finger runs after a re-grasp: λ'₂, the least (C + r) / T over every run of two-finger
//!   rolls towards the goal, found in the same pass over M2 (runs lie along its diagonals).
//! - Rolls of k ≥ 3 fingers: M_k is too large to enumerate, so λ_k is bounded. A k-roll turns
//!   the object by the mean t of its fingers' own turns t_f, and costs Σ_f D_f(t) with
//!   D_f(t) = |R(t)·q_j − q_i| for finger f moving from contact i to j. The own turns (of one
//!   sign: the search takes no roll with a counter-turning finger) are binned on a log scale;
//!   for every bin B of the mean, ψ_B(f) ≤ min over t ∈ B of D_f(t)/|t| (D_f is
//!   |q_j|-Lipschitz in t), and a k-roll whose mean lies in B costs at least |t| times the
//!   least sum of ψ_B over k moves whose own-turn bins can average into B.

use super::kinematics::{forward, Kinematics};
use super::search::ascending;
use super::MapSource;

/// Own-turn and mean-turn bins of the binned bound (accuracy against time: about 32³/6 bin
/// triples per mean bin).
const BINS: usize = 32;
/// Sub-intervals of a mean bin over which D_f(t)/|t| is bounded by Lipschitz continuity.
const SUB: usize = 8;

/// The heuristic's bounds for plans with up to `fingers` fingers over `maps`.
pub(super) struct Bounds {
    /// λ_k by the number of fingers k rolling: entry k for k = 2..=min(F, K), the others
    /// infinite (and every entry 0 when no roll exists at all). λ is the least of them.
    pub by_k: Vec<f64>,
    /// λ'₂: the least (C + r) / T over every run of two-finger rolls towards the goal (C its
    /// cost, T > 0 its turn), and C / T over every loop of them. A two-finger run after a
    /// removal pays r besides its rolls, so the two cost at least λ'₂·T. λ₂ where M2 is too
    /// large to scan.
    pub runs_after_regrasp: f64,
}

/// [`Bounds`] for rotations in the roll direction `towards`, with lift-off cost `lift`.
/// `interrupt` stops the pair scan.
pub(super) fn bounds(
    kin: &Kinematics,
    maps: &dyn MapSource,
    fingers: usize,
    towards: i32,
    lift: f64,
    interrupt: &dyn Fn() -> bool,
) -> Option<Bounds> {
    let top = fingers.min(maps.fingers());
    let mut by_k = vec![f64::INFINITY; top + 1];
    let mut runs_after_regrasp = f64::INFINITY;
    if top >= 2 {
        if kin.n() <= super::DENSE_PAIRS_N {
            (by_k[2], runs_after_regrasp) = two_finger(kin, maps, towards, lift, interrupt)?;
        } else {
            by_k[2] = multi_finger(kin, 2);
            runs_after_regrasp = by_k[2];
        }
    }
    for (k, lambda) in by_k.iter_mut().enumerate().skip(3) {
        *lambda = multi_finger(kin, k);
    }
    if by_k.iter().all(|l| !l.is_finite()) {
        by_k.fill(0.0);
    }
    Some(Bounds { by_k, runs_after_regrasp })
}

/// Diagonals of the pairs scanned together ([`two_finger`]).
const DIAGONALS: u32 = 32;

/// The roll edges towards the goal along one diagonal of the pairs, in order: (cost, turn),
/// with a turn of NaN where a pair does not roll (runs end there).
#[derive(Default)]
struct Diagonal {
    edges: Vec<(f64, f64)>,
    /// Whether every pair of the diagonal rolls: its edges close into a loop.
    looped: bool,
}

/// (λ₂, λ'₂) from one pass over M2. A roll moves every finger by d, so the pair (i, i + δ)
/// rolls to (i + d, i + δ + d): the runs of rolls are stretches of one diagonal δ of the pairs
/// (element e of diagonal δ ≤ N/2 is the pair (e, e + δ mod N)). Diagonals are scanned
/// [`DIAGONALS`] at a time, row j of the map after row j: their pairs in a row are two short
/// ranges of bits, so the map is read in order.
fn two_finger(
    kin: &Kinematics,
    maps: &dyn MapSource,
    towards: i32,
    lift: f64,
    interrupt: &dyn Fn() -> bool,
) -> Option<(f64, f64)> {
    let n = kin.n() as u32;
    let (mut lambda, mut runs) = (f64::INFINITY, f64::INFINITY);
    let mut roll = |i: u32, j: u32| {
        let mut towards_goal = None;
        if maps.equilibrium(&[i, j]) {
            for d in [1, -1] {
                let Some((dt, _, cost, next)) = kin.forward_roll(&[i, j], d, 0.0) else { continue };
                if dt != 0.0 && maps.equilibrium(ascending(&next).as_slice()) {
                    lambda = lambda.min(cost / dt.abs());
                    if d == towards {
                        towards_goal = Some((cost, dt.abs()));
                    }
                }
            }
        }
        towards_goal
    };
    for first in (1..=n / 2).step_by(DIAGONALS as usize) {
        let group = first..(first + DIAGONALS).min(n / 2 + 1);
        // Elements e < N − δ come as (e, e + δ) in rows j = e + δ; the rest wrap, as (j + δ − N,
        // j) in rows j = e. (For δ = N/2 the diagonal meets each pair twice: it has N/2.)
        let mut ahead: Vec<Diagonal> = group.clone().map(|_| Diagonal::default()).collect();
        let mut wrapped: Vec<Diagonal> = group.clone().map(|_| Diagonal::default()).collect();
        let mut rolling = vec![0u32; group.len()];
        for j in 0..n {
            if interrupt() {
                return None;
            }
            for (x, delta) in group.clone().enumerate() {
                if j >= delta {
                    let e = roll(j - delta, j);
                    rolling[x] += e.is_some() as u32;
                    ahead[x].push(e);
                }
                if 2 * delta != n && j + delta >= n {
                    let e = roll(j + delta - n, j);
                    rolling[x] += e.is_some() as u32;
                    wrapped[x].push(e);
                }
            }
        }
        for (x, delta) in group.enumerate() {
            let mut diagonal = std::mem::take(&mut ahead[x]);
            diagonal.edges.append(&mut wrapped[x].edges);
            diagonal.looped = rolling[x] == if 2 * delta == n { n / 2 } else { n };
            // Most diagonals hold no run cheaper than the best so far: one pass says so.
            if below(&diagonal, lift, runs) {
                runs = least_ratio(&diagonal, lift, runs);
            }
        }
    }
    Some((lambda, runs))
}

/// Whether a run of `diagonal` has C + r − λ·T < 0, or, for a loop, the lap has C − λ·T < 0.
fn below(diagonal: &Diagonal, lift: f64, lambda: f64) -> bool {
    if !lambda.is_finite() {
        return diagonal.edges.iter().any(|e| !e.1.is_nan());
    }
    diagonal.lap(lambda).0 < 0.0 || diagonal.least_run(lambda).0 + lift < 0.0
}

impl Diagonal {
    fn push(&mut self, edge: Option<(f64, f64)>) {
        match edge {
            Some(e) => self.edges.push(e),
            // A gap first too: the list's ends must not join across it.
            None if self.edges.last().is_none_or(|e| !e.1.is_nan()) => self.edges.push((0.0, f64::NAN)),
            None => {}
        }
    }

    /// (C − λ·T, C, T) of one lap of a loop; 0s otherwise.
    fn lap(&self, lambda: f64) -> (f64, f64, f64) {
        if !self.looped {
            return (0.0, 0.0, 0.0);
        }
        let (c, t) = self.edges.iter().fold((0.0, 0.0), |(c, t), e| (c + e.0, t + e.1));
        (c - lambda * t, c, t)
    }

    /// (C − λ·T, C, T) of the run least in C − λ·T (Kadane). The first and the last run of the
    /// list meet across its ends unless a gap parts them, so two laps are scanned (for a loop: a
    /// least run with a lap of non-negative sum taken out is no longer than a lap).
    fn least_run(&self, lambda: f64) -> (f64, f64, f64) {
        let (mut run, mut least) = ((0.0f64, 0.0, 0.0), (f64::INFINITY, 0.0, 0.0));
        for &(c, t) in self.edges.iter().cycle().take(2 * self.edges.len()) {
            if t.is_nan() {
                run = (0.0, 0.0, 0.0);
                continue;
            }
            let w = c - lambda * t;
            run = if run.0 < 0.0 { (run.0 + w, run.1 + c, run.2 + t) } else { (w, c, t) };
            if run.0 < least.0 {
                least = run;
            }
        }
        least
    }
}

/// The least ratio of `diagonal` ([`below`]), known to be below `upper`, by Dinkelbach's
/// iteration: λ ← the ratio of the run least in C + r − λ·T, until none is negative. Returned low
/// by 4·L·ε relative (L edges: the rounding of sums of up to L positive terms, and of the last
/// test), since a lower bound is what the heuristic needs.
fn least_ratio(diagonal: &Diagonal, lift: f64, upper: f64) -> f64 {
    let mut lambda = upper;
    if !lambda.is_finite() {
        let &(c, t) = diagonal.edges.iter().find(|e| !e.1.is_nan()).expect("a diagonal below ∞ rolls");
        lambda = (c + lift) / t;
    }
    loop {
        let (w, c, t) = diagonal.lap(lambda);
        let next = if w < 0.0 {
            c / t
        } else {
            let (w, c, t) = diagonal.least_run(lambda);
            if w + lift >= 0.0 {
                break;
            }
            (c + lift) / t
        };
        if next >= lambda {
            break;
        }
        lambda = next;
    }
    lambda * (1.0 - 4.0 * f64::EPSILON * diagonal.edges.len().max(1) as f64)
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
