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

use multiversion::multiversion;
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

/// How deep inside conv(points) the origin must lie for [`simplex_holds_origin`] (a ball of
/// this radius around it in the hull).
pub const INTERIOR_MARGIN: f64 = 1e-6;

/// The interior certificate is for wrenches in space: W = 6, simplices of V = 7 points.
const W: usize = 6;
const V: usize = W + 1;

/// Whether a ball of radius [`INTERIOR_MARGIN`] around the origin lies inside the simplex of
/// `points[simplex]` in R⁶, and so inside conv(`points`): with M the (W+1)×(W+1) matrix of the
/// columns (p_i, 1) and λ = M⁻¹ e_{W+1} the origin's barycentric coordinates, the origin lies
/// λ_i / |∇λ_i| from facet i, ∇λ_i being row i of M⁻¹ without its last column. M⁻¹ is taken
/// from an approximate inverse R with the residual E = I − R·M: where ‖E‖ < 1, ‖M⁻¹ − R‖ ≤
/// ‖R‖‖E‖ / (1 − ‖E‖) (∞-norms, E's own rounding added), and every λ_i and |∇λ_i| is bounded
/// with that. The simplex is proposed by [`around_origin_from`]
/// (`SolidProblem::hull_certificate`). A "no" proves nothing.
///
/// Why it is worth having (docs/BACKENDS.md, "Solids"): where it holds, the certified hull fit
/// cannot end anywhere but at a zero residual, so it is a certificate of the fit's "yes".
pub fn simplex_holds_origin(points: &[SVector<f64, W>], simplex: &[usize; V]) -> bool {
    let m: Square = std::array::from_fn(|r| std::array::from_fn(|c| if r < W { points[simplex[c]][r] } else { 1.0 }));
    let Some(inverse) = invert(&m) else { return false };
    if !m.iter().chain(&inverse).flatten().all(|v| v.is_finite()) {
        return false;
    }
    let residual: Square = std::array::from_fn(|r| {
        std::array::from_fn(|c| (r == c) as u8 as f64 - (0..V).map(|k| inverse[r][k] * m[k][c]).sum::<f64>())
    });
    let norm = |a: &Square| a.iter().map(|row| row.iter().map(|v| v.abs()).sum::<f64>()).fold(0.0, f64::max);
    // The computed residual rounds by at most (V + 1)·ε·‖R‖‖M‖ (∞-norms; |M| entries ≤ 1).
    let e = norm(&residual) + (V as f64 + 1.0) * f64::EPSILON * norm(&inverse) * norm(&m);
    if e.is_nan() || e >= 0.5 {
        return false;
    }
    let off = norm(&inverse) * e / (1.0 - e);
    inverse.iter().all(|row| {
        let lambda = row[W] - off;
        let grad = row[..W].iter().map(|v| v * v).sum::<f64>().sqrt() + (W as f64).sqrt() * off;
        lambda > 0.0 && lambda >= INTERIOR_MARGIN * grad
    })
}

/// A (W + 1)-square matrix by rows.
type Square = [[f64; V]; V];

/// An approximate inverse by Gauss–Jordan elimination with partial pivoting, on fixed-size
/// arrays: the check runs once per member that no pair holds, and took a third less time this
/// way than with nalgebra's LU inverse and products. `None` for a zero pivot;
/// [`simplex_holds_origin`] bounds the inverse's error itself.
fn invert(m: &Square) -> Option<Square> {
    let mut a = *m;
    let mut inv: Square = std::array::from_fn(|r| std::array::from_fn(|c| (r == c) as u8 as f64));
    for col in 0..V {
        let pivot = (col..V).fold(col, |best, r| if a[r][col].abs() > a[best][col].abs() { r } else { best });
        if a[pivot][col] == 0.0 {
            return None;
        }
        a.swap(col, pivot);
        inv.swap(col, pivot);
        let scale = 1.0 / a[col][col];
        for c in 0..V {
            a[col][c] *= scale;
            inv[col][c] *= scale;
        }
        for r in (0..V).filter(|&r| r != col) {
            let f = a[r][col];
            if f != 0.0 {
                for c in 0..V {
                    a[r][c] -= f * a[col][c];
                    inv[r][c] -= f * inv[col][c];
                }
            }
        }
    }
    Some(inv)
}

/// What a small Lawson–Hanson fit of (0, 1) against the lifted points (p, 1) found: proposals
/// for the checks that decide, never decisions.
#[derive(Clone, Debug, PartialEq)]
pub enum Around {
    /// W + 1 points whose simplex holds the origin with every barycentric coordinate positive.
    Simplex([usize; V]),
    /// The fit stopped on the KKT conditions short of the origin, at this point v of the hull
    /// (−v/|v| is a candidate separating direction), on the face of these points.
    Outside(SVector<f64, W>, Face),
    /// The origin reached on fewer points (a boundary), or the fit gave up.
    Unknown,
}

/// The points of a face of a hull: where [`around_origin_from`] stopped short of the origin.
pub type Face = Vec<usize>;

/// The fit of [`Around`], started from the points `start` (distinct indices into `points`, at
/// most W + 1) where the least-squares point of their lifted span lies inside their own hull,
/// and from no point otherwise (or for an empty `start`). Fixed-size active sets, buffers kept
/// per thread; a pure function of `points` and `start`. A tuple's fit started from the face
/// where a sub-tuple's fit stopped needs a few steps instead of W + 1 or more.
pub fn around_origin_from(points: &[SVector<f64, W>], start: &[usize]) -> Around {
    // The lifted points are (p, 1) and the target (0, 1): the residual is (−Σx_a p_a, 1 − Σx_a).
    // The active set's Gram entries p_a·p_b + 1 are kept as points enter and leave, so each
    // least-squares solve factorises them without recomputing a dot product.
    let mut fit = ActiveSet::new();
    let around = SCRATCH.with_borrow_mut(|(inactive, columns, gradient)| {
        inactive.clear();
        inactive.resize(points.len(), true);
        columns.fill(points);
        gradient.resize(columns.len(), 0.0);
        let distinct = (0..start.len()).all(|a| !start[..a].contains(&start[a]));
        if !start.is_empty() && start.len() <= V && distinct && start.iter().all(|&t| t < points.len()) {
            for &t in start {
                fit.enter(points, t);
                inactive[t] = false;
            }
            match fit.least_squares() {
                Some(x) if x[..fit.count].iter().all(|&v| v > 0.0) => fit.x = x,
                _ => {
                    fit = ActiveSet::new();
                    inactive.fill(true);
                }
            }
        }
        fit_from(points, &mut fit, inactive, columns, gradient)
    });
    around.unwrap_or(Around::Unknown)
}

thread_local! {
    /// [`around_origin_from`]'s buffers, kept between calls (it runs millions of times a map).
    static SCRATCH: std::cell::RefCell<(Vec<bool>, Columns, Vec<f64>)> = Default::default();
}

fn fit_from(
    points: &[SVector<f64, W>],
    fit: &mut ActiveSet,
    inactive: &mut [bool],
    columns: &Columns,
    gradient: &mut [f64],
) -> Option<Around> {
    for _ in 0..ITERATIONS_PER_GENERATOR * points.len() + 1 {
        let count = fit.count;
        let spatial = (0..count).fold(SVector::<f64, W>::zeros(), |v, a| v - points[fit.points[a]] * fit.x[a]);
        let last = 1.0 - fit.x[..count].iter().sum::<f64>();
        if (spatial.norm_squared() + last * last).sqrt() <= ZERO_RESIDUAL {
            return Some(if count == V && fit.x.iter().all(|&v| v > 0.0) {
                Around::Simplex(fit.points)
            } else {
                Around::Unknown
            });
        }
        columns.gradients(&spatial.into(), last, gradient);
        let mut entering: Option<(usize, f64)> = None;
        for (j, &w) in gradient[..points.len()].iter().enumerate() {
            if inactive[j] {
                // As a fold that keeps the best unless beaten (a NaN replaces and then stops it).
                if entering.is_none_or(|(_, bw)| bw.partial_cmp(&w).is_none_or(|o| o.is_lt())) {
                    entering = Some((j, w));
                }
            }
        }
        let (t, w) = entering?;
        if w.is_nan() || w <= 1e-14 {
            // KKT: the point Σx_a p_a / Σx_a of the hull is where the lifted fit stopped.
            let total: f64 = fit.x[..count].iter().sum();
            let v = (0..count).fold(SVector::<f64, W>::zeros(), |v, a| v + points[fit.points[a]] * (fit.x[a] / total));
            return Some(if total > 0.0 && v.norm() > 0.0 {
                Around::Outside(v, fit.points[..count].to_vec())
            } else {
                Around::Unknown
            });
        }
        if count == V {
            return None; // a full simplex short of the origin: rounding
        }
        fit.enter(points, t);
        inactive[t] = false;
        loop {
            let s = fit.least_squares()?;
            let count = fit.count;
            if s[..count].iter().all(|&v| v > 0.0) {
                fit.x[..count].copy_from_slice(&s[..count]);
                break;
            }
            let (leaving, step) = (0..count)
                .filter(|&a| s[a] <= 0.0)
                .map(|a| (a, fit.x[a] / (fit.x[a] - s[a])))
                .fold((usize::MAX, f64::INFINITY), |best, c| if c.1 < best.1 { c } else { best });
            if leaving == usize::MAX || !step.is_finite() || fit.points[leaving] == t {
                return None; // the entering point would leave at once: rounding, give up
            }
            let mut keep = [false; V];
            for a in 0..count {
                fit.x[a] += step * (s[a] - fit.x[a]);
                keep[a] = a != leaving && fit.x[a] > 0.0;
            }
            for a in 0..count {
                inactive[fit.points[a]] |= !keep[a];
            }
            fit.retain(&keep);
            if fit.count == 0 {
                break;
            }
        }
    }
    None
}

/// Points of R⁶ in blocks of [`BLOCK`] by coordinate, so that one gradient of the fit is a
/// few vector operations per block (zero points pad the last block).
#[derive(Default)]
struct Columns(Vec<[[f64; BLOCK]; W]>);

/// Points per block of [`Columns`]: one AVX-512 register of f64.
const BLOCK: usize = 8;

impl Columns {
    /// Hold `points`, replacing what was held.
    fn fill(&mut self, points: &[SVector<f64, W>]) {
        self.0.clear();
        self.0.extend(
            points
                .chunks(BLOCK)
                .map(|block| std::array::from_fn(|r| std::array::from_fn(|j| block.get(j).map_or(0.0, |p| p[r])))),
        );
    }

    /// Points held, the padding included.
    fn len(&self) -> usize {
        self.0.len() * BLOCK
    }

    /// p_j·s + last for every point j (the lifted fit's gradient, with s = −Σx_a p_a and last
    /// = 1 − Σx_a).
    fn gradients(&self, s: &[f64; W], last: f64, out: &mut [f64]) {
        block_gradients(&self.0, s, last, out)
    }
}

/// [`Columns::gradients`], summed in coordinate order like a dot product; compiled once per
/// instruction set (no fused multiply-adds, so the sums are the same on each).
#[multiversion(targets("x86_64+avx512f+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
fn block_gradients(blocks: &[[[f64; BLOCK]; W]], s: &[f64; W], last: f64, out: &mut [f64]) {
    for (block, out) in blocks.iter().zip(out.chunks_exact_mut(BLOCK)) {
        for j in 0..BLOCK {
            let mut w = block[0][j] * s[0];
            for r in 1..W {
                w += block[r][j] * s[r];
            }
            out[j] = w + last;
        }
    }
}

/// The active points of [`around_origin_from`]'s fit: their indices, coefficients, lifted Gram
/// matrix p_a·p_b + 1 and its Cholesky factor L (lower triangles), in entry order. Row a of L
/// and of the forward solution z of L·z = 1 depend only on the points up to a, so they are kept
/// while those stay: a point entering costs one row, and a point leaving refactors only the
/// rows after it.
struct ActiveSet {
    points: [usize; V],
    x: [f64; V],
    gram: [[f64; V]; V],
    l: [[f64; V]; V],
    /// 1 / L's diagonal.
    inv_diag: [f64; V],
    z: [f64; V],
    /// Rows of `l` and `z` that are up to date.
    factored: usize,
    count: usize,
}

impl ActiveSet {
    fn new() -> Self {
        ActiveSet {
            points: [0; V],
            x: [0.0; V],
            gram: [[0.0; V]; V],
            l: [[0.0; V]; V],
            inv_diag: [0.0; V],
            z: [0.0; V],
            factored: 0,
            count: 0,
        }
    }

    /// Point `t` enters at coefficient 0.
    fn enter(&mut self, points: &[SVector<f64, W>], t: usize) {
        let c = self.count;
        for b in 0..=c {
            let q = if b == c { t } else { self.points[b] };
            self.gram[c][b] = points[t].dot(&points[q]) + 1.0;
        }
        self.points[c] = t;
        self.x[c] = 0.0;
        self.count += 1;
    }

    /// Keep the points marked in `keep`, in order.
    fn retain(&mut self, keep: &[bool; V]) {
        let mut kept = [0usize; V];
        let mut count = 0;
        for from in (0..self.count).filter(|&a| keep[a]) {
            kept[count] = from;
            self.points[count] = self.points[from];
            self.x[count] = self.x[from];
            for (b, &other) in kept[..=count].iter().enumerate() {
                self.gram[count][b] = self.gram[from][other];
            }
            count += 1;
        }
        let unchanged = (0..count).take_while(|&a| kept[a] == a).count();
        self.factored = self.factored.min(unchanged);
        self.count = count;
    }

    /// Least squares of the target (0, 1) on the lifted active columns (p, 1), by the normal
    /// equations (right-hand side 1) and the Cholesky factorisation; `None` when the Gram
    /// matrix is not positive definite.
    fn least_squares(&mut self) -> Option<[f64; V]> {
        let p = self.count;
        let (l, inv) = (&mut self.l, &mut self.inv_diag);
        // Multiplications by the diagonal's reciprocals, kept with the factor: the divisions
        // were most of a solve's time.
        for a in self.factored..p {
            for b in 0..=a {
                let v = self.gram[a][b] - l[a][..b].iter().zip(&l[b][..b]).map(|(x, y)| x * y).sum::<f64>();
                if a == b {
                    if v.is_nan() || v <= 0.0 {
                        return None;
                    }
                    l[a][a] = v.sqrt();
                    inv[a] = 1.0 / l[a][a];
                } else {
                    l[a][b] = v * inv[b];
                }
            }
            self.z[a] = (1.0 - (0..a).map(|c| l[a][c] * self.z[c]).sum::<f64>()) * inv[a];
            self.factored = a + 1;
        }
        let mut s = self.z;
        for a in (0..p).rev() {
            s[a] = (s[a] - (a + 1..p).map(|c| l[c][a] * s[c]).sum::<f64>()) * inv[a];
        }
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A pseudo-random matrix with entries in (−3, 1) and a last row of ones, like the simplex
    /// check's (entries from a hash of their position, so that the rows are independent).
    fn matrix(seed: f64) -> Square {
        let entry = |k: usize| ((k as f64 * 12.9898 + seed).sin() * 43758.5453).fract() * 2.0 - 1.0;
        std::array::from_fn(|r| std::array::from_fn(|c| if r < W { entry(V * r + c) } else { 1.0 }))
    }

    #[test]
    fn invert_gives_an_inverse_and_nothing_usable_for_singular_matrices() {
        for seed in [0.37, 1.3, 2.9] {
            let m = matrix(seed);
            let inv = invert(&m).expect("invertible");
            for (r, row) in inv.iter().enumerate() {
                for c in 0..V {
                    let v: f64 = row.iter().zip(&m).map(|(x, m_row)| x * m_row[c]).sum();
                    assert!((v - (r == c) as u8 as f64).abs() < 1e-10, "seed {seed}: ({r},{c}) = {v}");
                }
            }
        }
        let mut singular = matrix(0.37);
        singular.iter_mut().for_each(|row| row[3] = row[5]);
        assert!(invert(&singular).is_none_or(|inv| inv.iter().flatten().any(|v| !v.is_finite() || v.abs() > 1e12)));
    }

    #[test]
    fn the_simplex_check_refuses_repeated_and_non_finite_points() {
        // The simplex of e_1, …, e_6 and −(1, …, 1): the origin deep inside, at equal weights.
        let mut points: Vec<SVector<f64, W>> = (0..W).map(|k| SVector::from_fn(|r, _| (r == k) as u8 as f64)).collect();
        points.push(SVector::from_element(-1.0));
        let simplex = std::array::from_fn(|i| i);
        assert!(simplex_holds_origin(&points, &simplex));
        let mut repeated = simplex;
        repeated[6] = 0;
        assert!(!simplex_holds_origin(&points, &repeated));
        points[2][1] = f64::NAN;
        assert!(!simplex_holds_origin(&points, &simplex));
    }
}
