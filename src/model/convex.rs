//! Dimension-generic convex geometry in f64: the distance from a target to the cone of a set
//! of generators, by the Lawson–Hanson active-set method for non-negative least squares
//! (NNLS), for any wrench dimension W (3 planar, 6 in space).
//!
//! The planar reference ([`super::geometry`]) enumerates every subset of at most eight
//! generators; in space a k = 4 grasp with m = 8 pyramid edges has 32, and 2³² subsets are out
//! of reach. NNLS visits a short sequence of faces instead: the operation order is fixed (the
//! entering generator is the one of largest gradient, the lowest index among equals), a
//! generator that would leave again at once is set aside until the point moves (the usual
//! guard against cycling under rounding), and the iterations are bounded. It returns the
//! coefficients α ≥ 0, the residual r = q − Σ α_j g_j recomputed from them, and whether the
//! Karush–Kuhn–Tucker conditions hold for r's direction y = r/|r|: every unit generator has
//! g_j · y ≤ [`KKT_TOL`] (none could still bring the point closer), and |g_j · y| ≤ [`KKT_TOL`]
//! on the generators in use; or the residual is at most [`ZERO_RESIDUAL`]. The test is on the
//! direction, not on g_j · r: a gradient bound alone lets a fit stop at a distance of about
//! KKT_TOL / sin θ from a face with a thin dihedral angle θ, far from the true distance.
//!
//! The distance is always an upper bound (α is feasible); certified, it is the least up to the
//! slack KKT_TOL in the angle between y and the cone's polar.
//!
//! Whether the origin lies in the convex hull of points p_i (SPEC §1: b = 0, "not all zero") is
//! the same question one dimension up: (0, 1) ∈ cone{(p_i, 1)} ([`hull_fit`]).

use nalgebra::{DMatrix, DVector, SVector};

/// Cosines g_j · y (unit generators, y the residual's direction) at or below this certify that
/// no generator can bring the point closer.
pub const KKT_TOL: f64 = 1e-9;

/// Residuals at or below this (targets of unit scale) end the fit: the target lies within it
/// of the cone (α is the witness, no certificate needed), a hundredth of the planar membership
/// tolerance 10⁻⁹. Below about 10⁻¹², r's direction is only the rounding of the least-squares
/// steps, so no angle test could certify it anyway.
pub const ZERO_RESIDUAL: f64 = 1e-11;

/// Largest Σ α_j |g_j| of a certified fit, relative to |q| (at least 1). The residual recomputed
/// from α rounds by about ε times this weight, so the reported distance is within 10⁻¹⁰ of the
/// true distance of α's point; a fit whose generators cancel harder than this (internal forces
/// a million times the load) is numerically meaningless, and is not certified.
pub const MAX_WEIGHT: f64 = 1e6;

/// Outer iterations allowed per generator (Lawson and Hanson's 3n, with room).
const ITERATIONS_PER_GENERATOR: usize = 4;

/// The nearest point of a cone to a target, as NNLS found it.
#[derive(Clone, Debug, PartialEq)]
pub struct ConeFit<const W: usize> {
    /// α_j ≥ 0, one per generator.
    pub alpha: Vec<f64>,
    /// q − Σ α_j g_j, summed in generator order.
    pub residual: SVector<f64, W>,
    /// |residual|: the distance from the target to the cone when `certified`.
    pub distance: f64,
    /// The inputs are finite and the KKT conditions hold within [`KKT_TOL`] (module docs).
    pub certified: bool,
}

/// The point of cone(`gens`) = {Σ α_j g_j : α ≥ 0} nearest to `q` (Lawson–Hanson NNLS).
pub fn cone_fit<const W: usize>(gens: &[SVector<f64, W>], q: &SVector<f64, W>) -> ConeFit<W> {
    let n = gens.len();
    let mut x = vec![0.0; n];
    if !q.iter().chain(gens.iter().flat_map(|g| g.iter())).all(|v| v.is_finite()) {
        return ConeFit { alpha: x, residual: *q, distance: f64::NAN, certified: false };
    }
    let mut passive = vec![false; n];
    // Set aside after entering and leaving at once; cleared whenever x moves.
    let mut barred = vec![false; n];
    for _ in 0..ITERATIONS_PER_GENERATOR * n + 1 {
        let r = residual(gens, q, &x);
        let (length, y) = (r.norm(), r.normalize());
        if length <= ZERO_RESIDUAL {
            break;
        }
        let entering = (0..n)
            .filter(|&j| !passive[j] && !barred[j])
            .map(|j| (j, cosine(&gens[j], &y)))
            .filter(|&(_, w)| w > KKT_TOL)
            .fold(None, |best: Option<(usize, f64)>, (j, w)| match best {
                Some((_, bw)) if bw >= w => best,
                _ => Some((j, w)),
            });
        let Some((t, _)) = entering else { break };
        passive[t] = true;
        let mut first = true;
        loop {
            let s = least_squares(gens, q, &passive);
            if (0..n).all(|j| !passive[j] || s[j] > 0.0) {
                x = s;
                barred.fill(false);
                break;
            }
            if first && s[t] <= 0.0 {
                // The entering generator would leave at once: rounding, not progress.
                passive[t] = false;
                barred[t] = true;
                break;
            }
            first = false;
            // Step from x towards s as far as every coefficient stays ≥ 0; the one that reaches
            // 0 first leaves (explicitly: rounding may leave it a hair above).
            let (leaving, step) = (0..n)
                .filter(|&j| passive[j] && s[j] <= 0.0)
                .map(|j| (j, x[j] / (x[j] - s[j])))
                .fold((usize::MAX, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best });
            if leaving == usize::MAX || !step.is_finite() {
                // Only a non-finite least-squares solution gets here: give up uncertified.
                let r = residual(gens, q, &x);
                return ConeFit { alpha: x, distance: r.norm(), residual: r, certified: false };
            }
            for j in 0..n {
                x[j] += step * (s[j] - x[j]);
                if passive[j] && (j == leaving || x[j] <= 0.0) {
                    x[j] = 0.0;
                    passive[j] = false;
                }
            }
            barred.fill(false);
            if !passive.iter().any(|&p| p) {
                break;
            }
        }
    }
    let r = residual(gens, q, &x);
    let (length, y) = (r.norm(), r.normalize());
    let weight: f64 = gens.iter().zip(&x).map(|(g, a)| a * g.norm()).sum();
    let certified = weight <= MAX_WEIGHT * q.norm().max(1.0)
        && (length <= ZERO_RESIDUAL
            || (0..n).all(|j| {
                let w = cosine(&gens[j], &y);
                w <= KKT_TOL && (x[j] == 0.0 || w >= -KKT_TOL)
            }));
    ConeFit { alpha: x, distance: length, residual: r, certified }
}

/// Whether the origin lies in conv(`points`), as a cone fit one dimension up: (0, 1) against
/// the lifted points (p_i, 1). The fit's distance d_L is 0 exactly when it does; normalised,
/// α / Σα are the barycentric coefficients. d_L is not the hull distance d_H, but
/// d_H / √(1 + d_H²) ≤ d_L ≤ d_H, so the two agree to 10⁻¹⁸ relative at 10⁻⁹.
pub fn hull_fit<const W: usize, const V: usize>(points: &[SVector<f64, W>]) -> ConeFit<V> {
    const { assert!(V == W + 1, "the lifted dimension is W + 1") };
    let lifted: Vec<SVector<f64, V>> =
        points.iter().map(|p| SVector::<f64, V>::from_fn(|r, _| if r < W { p[r] } else { 1.0 })).collect();
    cone_fit(&lifted, &SVector::<f64, V>::from_fn(|r, _| if r < W { 0.0 } else { 1.0 }))
}

/// g · y / |g| for a unit y (0 for a zero generator, which can bring nothing closer).
fn cosine<const W: usize>(g: &SVector<f64, W>, y: &SVector<f64, W>) -> f64 {
    let length = g.norm();
    if length == 0.0 {
        0.0
    } else {
        g.dot(y) / length
    }
}

/// q − Σ α_j g_j, in generator order.
fn residual<const W: usize>(gens: &[SVector<f64, W>], q: &SVector<f64, W>, x: &[f64]) -> SVector<f64, W> {
    gens.iter().zip(x).fold(*q, |r, (g, &a)| if a == 0.0 { r } else { r - g * a })
}

/// Unconstrained least squares over the passive generators (zero elsewhere), by SVD: columns
/// that rounding makes dependent get the least-norm solution instead of a blow-up.
fn least_squares<const W: usize>(gens: &[SVector<f64, W>], q: &SVector<f64, W>, passive: &[bool]) -> Vec<f64> {
    let cols: Vec<usize> = (0..gens.len()).filter(|&j| passive[j]).collect();
    let a = DMatrix::from_fn(W, cols.len(), |r, c| gens[cols[c]][r]);
    let b = DVector::from_fn(W, |r, _| q[r]);
    let s = a.svd(true, true).solve(&b, 1e-14).expect("SVD with U and V computed");
    let mut out = vec![0.0; gens.len()];
    for (c, &j) in cols.iter().enumerate() {
        out[j] = s[c];
    }
    out
}
