//! A certificate of "yes" for the hull test of three contacts that needs no fit: three forces
//! in balance, each strictly inside its friction pyramid (docs/BACKENDS.md, "Solids").
//!
//! Three forces balance only in one plane, along lines through one point. So with X a point of
//! the contacts' plane and λ its barycentric coordinates in their triangle, the forces
//! f_i = ±λ_i (X − p_i) balance whatever X and the sign are: Σ f_i = ±(X − Σ λ_i p_i) = 0,
//! and Σ (p_i − o) × f_i = ±(X − o) × (X − o) = 0. X is put where the contacts' inward normals,
//! projected into the plane, come nearest to meeting (least squares: on a sphere, the projection
//! of its centre), or found by clipping ([`Forces`]).
//!
//! A force strictly inside its pyramid is a combination of all the pyramid's edges with
//! positive weights, so 0 = Σ α_j g_j with every α_j > 0 on the tuple's n unit edge wrenches g_j.
//! Let σ_G² be at most the least eigenvalue of Σ g_j g_jᵀ, and r = Σ α_j g_j as rounded. Every
//! v with |v| ≤ ρ = σ_G·α_min − |r| is Σ γ_j g_j with γ = α + β ≥ 0, β the least-norm solution
//! of Gβ = v − r (|β| ≤ (ρ + |r|)/σ_G = α_min), and Σ γ ≤ C = Σ α + √n·α_min. So v/C lies in
//! the hull of the g_j and the origin (the hull itself, which holds the origin), and the ball
//! of radius ρ/C about the origin lies in the hull. Where that is at least [`INTERIOR_MARGIN`], the
//! reference's certified fit can end only at "yes", as for the simplex certificate; the
//! reference asks this same function where its fit is not certified.

use super::convex::INTERIOR_MARGIN;
use super::pyramid::tangent_basis;
use super::solid::{Vec3, Wrench6};
use nalgebra::{Matrix2, Vector2};

/// What the certificate needs of one contact, computed once from its edge wrenches (so they
/// must not change after: `SolidProblem::new` builds both).
#[derive(Clone, Debug)]
pub(crate) struct Frame {
    /// The inward normal n.
    n: Vec3,
    /// The pyramid's tangent basis ([`tangent_basis`]).
    u: Vec3,
    v: Vec3,
    /// For each edge wrench, its weight in one unit of the pyramid edge it comes from: |G e_j|
    /// before normalising, halved for each of a soft finger's two.
    scales: Vec<f64>,
    /// Σ g gᵀ over the contact's unit edge wrenches.
    gram: Square6,
    /// The pyramid's edges e_k, in order around its axis.
    pub(super) pyramid: Vec<Vec3>,
}

type Square6 = [[f64; 6]; 6];

impl Frame {
    /// The frame of a contact with outward normal `outward`, whose edge wrenches are `edges`
    /// (unit) with `scales` as [`Frame::scales`].
    pub(crate) fn new(outward: &Vec3, edges: &[Wrench6], scales: Vec<f64>, pyramid: &[Vec3]) -> Frame {
        let (n, u, v) = tangent_basis(outward);
        let mut gram = [[0.0; 6]; 6];
        for g in edges {
            for (r, row) in gram.iter_mut().enumerate() {
                for (c, x) in row.iter_mut().enumerate() {
                    *x += g[r] * g[c];
                }
            }
        }
        Frame { n, u, v, scales, gram, pyramid: pyramid.to_vec() }
    }
}

/// Whether three balanced forces strictly inside their pyramids put the origin at least
/// [`INTERIOR_MARGIN`] deep inside the hull of the edge wrenches (module docs). `positions`,
/// `frames` and `edges` are the three contacts'; `mu` and `corners`
/// ([`super::pyramid::section_corners`]) their pyramids'. A pure function: "no" proves nothing.
pub(crate) fn balanced(
    positions: [Vec3; 3],
    frames: [&Frame; 3],
    edges: [&[Wrench6]; 3],
    mu: f64,
    corners: &[Vector2<f64>],
    how: Forces,
) -> bool {
    let Some(plane) = Plane::new(positions) else { return false };
    if corners.len() < 3 {
        return false;
    }
    let holds = |forces: [Vec3; 3]| certifies(&forces, frames, edges, mu, corners);
    match how {
        Forces::NearAxes => plane.nearest_axes(frames).is_some_and(|x| holds(plane.forces(x))),
        Forces::InsidePyramids => plane.inside_pyramids(frames, |x, sign| holds(plane.forces(x).map(|f| f * sign))),
    }
}

/// Where [`balanced`] puts X.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Forces {
    /// Where the normals projected into the contacts' plane come nearest to meeting: a few
    /// dozen operations, and right on spheres.
    NearAxes,
    /// The mean of the vertices of the region where every force lies inside its pyramid, for
    /// each of the seven regions the triangle's side lines cut the plane into (out to
    /// [`REACH`]) and both signs: up to 14 clippings, and an X wherever such a region has an
    /// inside.
    InsidePyramids,
}

/// [`balanced`] for the forces `forces`.
fn certifies(
    forces: &[Vec3; 3],
    frames: [&Frame; 3],
    edges: [&[Wrench6]; 3],
    mu: f64,
    corners: &[Vector2<f64>],
) -> bool {
    // Each force's pyramid coordinates first, so that a force outside its pyramid costs no
    // weights: f = (f·n) Σ_k a_k e_k with a_k = s/m + b [k = j] + b′ [k = j + 1], where
    // t = f/(f·n) − n = µ(b ω_j + b′ ω_{j+1}) in the sector of edges j and j + 1, s = 1 − b − b′.
    let m = corners.len();
    let mut sectors = [(0.0, 0, 0.0, 0.0, 0.0); 3];
    for ((f, frame), sector) in forces.iter().zip(frames).zip(&mut sectors) {
        let normal = f.dot(&frame.n);
        if !positive(normal) {
            return false;
        }
        let t = f / normal - frame.n;
        let x = Vector2::new(t.dot(&frame.u), t.dot(&frame.v)) / mu;
        if !x.iter().all(|v| v.is_finite()) {
            return false;
        }
        // The sector: beside the nearest corner, on the side x lies.
        let near = (0..m).fold(0, |best, k| if corners[k].dot(&x) > corners[best].dot(&x) { k } else { best });
        let j = if corners[near].perp(&x) >= 0.0 { near } else { (near + m - 1) % m };
        let (w0, w1) = (&corners[j], &corners[(j + 1) % m]);
        let det = w0.perp(w1);
        let (b0, b1) = ((x.perp(w1) / det).max(0.0), (w0.perp(&x) / det).max(0.0));
        let s = 1.0 - b0 - b1;
        if !positive(s) {
            return false;
        }
        *sector = (normal, j, b0, b1, s / m as f64);
    }
    let (mut least, mut total, mut residual, mut count) = (f64::INFINITY, 0.0, Wrench6::zeros(), 0usize);
    for ((&(normal, j, b0, b1, base), frame), contact) in sectors.iter().zip(frames).zip(edges) {
        let twins = contact.len() / m;
        for (g, (wrench, scale)) in contact.iter().zip(&frame.scales).enumerate() {
            let k = g / twins;
            let a = base + if k == j { b0 } else { 0.0 } + if k == (j + 1) % m { b1 } else { 0.0 };
            let alpha = normal * a * scale;
            least = least.min(alpha);
            total += alpha;
            residual += wrench * alpha;
        }
        count += contact.len();
    }
    let gram = std::array::from_fn(|r| std::array::from_fn(|c| frames.iter().map(|f| f.gram[r][c]).sum()));
    deep_inside(&Weights { least, total, count, residual }, gram)
}

/// Positive weights α_j on n edge wrenches g_j (|g_j| ≤ 1), by their sums.
struct Weights {
    /// α_min.
    least: f64,
    /// Σ α_j as summed.
    total: f64,
    /// n.
    count: usize,
    /// r = Σ α_j g_j as summed.
    residual: Wrench6,
}

/// Whether weights `w` on wrenches whose Σ g gᵀ is `gram` (as summed) put the ball of radius
/// INTERIOR_MARGIN about the origin in their hull: ρ/C ≥ INTERIOR_MARGIN (module docs), with
/// rounding.
fn deep_inside(w: &Weights, gram: Square6) -> bool {
    if !(w.least > 0.0 && w.total.is_finite() && w.residual.iter().all(|v| v.is_finite())) {
        return false;
    }
    // Rounding: each residual component sums n products with |g| ≤ 1, so |r| is off by at most
    // about n·u·Σα in all (u = ε/2; 3·n·ε is six times that); Σα by a relative n·u.
    let n = w.count as f64;
    let r = w.residual.norm() * (1.0 + 1e-12) + 3.0 * n * f64::EPSILON * w.total;
    let c = w.total * (1.0 + 1e-12) + n.sqrt() * w.least;
    // The least σ_G with ρ/C ≥ INTERIOR_MARGIN.
    let floor = (INTERIOR_MARGIN * c + r) / w.least * (1.0 + 1e-9);
    least_eigenvalue_at_least(gram, floor * floor * (1.0 + 1e-9))
}

/// The contacts' plane: an orthonormal basis, in which points are given relative to p₀, and
/// the triangle's corners so.
pub(super) struct Plane {
    pub(super) axes: [Vec3; 2],
    pub(super) corners: [Vector2<f64>; 3],
}

/// Most vertices of a region clipped by six half-planes ([`Plane::clipped`]).
const MOST_VERTICES: usize = 4 + 6;

/// How far the regions outside the triangle reach, in lengths of its sides: where X lies
/// farther, the forces are nearly parallel.
const REACH: f64 = 64.0;

impl Plane {
    /// `None` for (nearly) collinear contacts.
    pub(super) fn new(p: [Vec3; 3]) -> Option<Plane> {
        let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
        let normal = e1.cross(&e2);
        if !positive(normal.norm() - 1e-9 * e1.norm() * e2.norm()) {
            return None;
        }
        let x = e1.normalize();
        let axes = [x, normal.normalize().cross(&x)];
        Some(Plane { axes, corners: [Vector2::zeros(), flat(&axes, &e1), flat(&axes, &e2)] })
    }

    fn flat(&self, d: &Vec3) -> Vector2<f64> {
        flat(&self.axes, d)
    }

    /// The forces λ_i (X − p_i) for X at plane coordinates `x` (module docs): they balance, and
    /// so do their opposites.
    fn forces(&self, x: Vector2<f64>) -> [Vec3; 3] {
        let c = &self.corners;
        let l = Matrix2::from_columns(&[c[1], c[2]]).try_inverse().map_or(Vector2::repeat(f64::NAN), |m| m * x);
        let lambda = [1.0 - l.x - l.y, l.x, l.y];
        std::array::from_fn(|i| {
            let d = x - c[i];
            (self.axes[0] * d.x + self.axes[1] * d.y) * lambda[i]
        })
    }

    /// Where the normals projected into the plane come nearest to meeting (least squares), or
    /// `None` where a normal is (nearly) perpendicular to the plane or the projections are
    /// parallel.
    fn nearest_axes(&self, frames: [&Frame; 3]) -> Option<Vector2<f64>> {
        let (mut m, mut rhs) = (Matrix2::zeros(), Vector2::zeros());
        for (q, frame) in self.corners.iter().zip(frames) {
            let d = self.flat(&frame.n).try_normalize(1e-3)?;
            let off = Matrix2::identity() - d * d.transpose();
            m += off;
            rhs += off * q;
        }
        Some(m.try_inverse()? * rhs)
    }

    /// Whether `holds` accepts the forces ±λ_i (X − p_i) (these balance too: `sign`) at a point
    /// X where every one lies in its pyramid, tried in the triangle (every λ_i > 0), beyond each
    /// side (one λ_i < 0) and beyond each corner (two), out to [`REACH`], with both signs: X is
    /// the mean of the vertices of the region clipped by the pyramids' wedges, which lies
    /// inside wherever the clipped region has an inside.
    fn inside_pyramids(&self, frames: [&Frame; 3], holds: impl Fn(Vector2<f64>, f64) -> bool) -> bool {
        let [Some(a), Some(b), Some(c)] = frames.map(|f| self.wedge(f)) else { return false };
        let wedges = [a, b, c];
        let c = &self.corners;
        let region = |r: usize| -> ([Vector2<f64>; 4], usize, [f64; 3]) {
            if r == 0 {
                return ([c[0], c[1], c[2], c[2]], 3, [1.0; 3]);
            }
            let (i, beyond_side) = ((r - 1) / 2, r % 2 == 1);
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let mut signs = [1.0; 3];
            signs[i] = -1.0;
            if beyond_side {
                ([c[j], c[j] + (c[j] - c[i]) * REACH, c[k] + (c[k] - c[i]) * REACH, c[k]], 4, signs)
            } else {
                ([c[i], c[i] + (c[i] - c[k]) * REACH, c[i] + (c[i] - c[j]) * REACH, c[i]], 3, signs.map(|s| -s))
            }
        };
        (0..7).any(|r| {
            let (corners, count, signs) = region(r);
            [1.0, -1.0].into_iter().any(|sign| {
                self.clipped(&corners[..count], signs.map(|s| s * sign), &wedges).is_some_and(|x| holds(x, sign))
            })
        })
    }

    /// The directions of the plane inside a pyramid: a wedge, as the normals a, a′ of the two
    /// half-planes d·a ≥ 0, d·a′ ≥ 0 that bound it; `None` where the plane misses the pyramid's
    /// inside (no edge strictly on one side of it, or none strictly on the other).
    fn wedge(&self, frame: &Frame) -> Option<[Vector2<f64>; 2]> {
        let [b1, b2] = self.section(&frame.pyramid)?;
        let turn = b1.perp(&b2);
        if !(turn != 0.0) {
            return None;
        }
        let o = turn.signum();
        Some([Vector2::new(-b1.y, b1.x) * o, Vector2::new(b2.y, -b2.x) * o])
    }

    /// The unit normal of the plane, axes[0] × axes[1].
    pub(super) fn normal(&self) -> Vec3 {
        self.axes[0].cross(&self.axes[1])
    }

    /// The rays that bound the pyramid of edges `e` within the plane, where its edges cross it
    /// going up and coming down; `None` where no edge lies strictly on one side, or none
    /// strictly on the other.
    pub(super) fn section(&self, e: &[Vec3]) -> Option<[Vector2<f64>; 2]> {
        let z = self.normal();
        let m = e.len();
        let (mut enter, mut leave) = (None, None);
        for k in 0..m {
            let (a, b) = (e[k].dot(&z), e[(k + 1) % m].dot(&z));
            let crossing = || self.flat(&(e[k] + (e[(k + 1) % m] - e[k]) * (a / (a - b))));
            if a > 0.0 && b <= 0.0 {
                leave = Some(crossing());
            } else if a <= 0.0 && b > 0.0 {
                enter = Some(crossing());
            }
        }
        Some([enter?, leave?])
    }

    /// The mean of the vertices of `region` (convex) clipped to the X with
    /// sign_i·(X − p_i) in wedge i for each contact i.
    fn clipped(
        &self,
        region: &[Vector2<f64>],
        signs: [f64; 3],
        wedges: &[[Vector2<f64>; 2]; 3],
    ) -> Option<Vector2<f64>> {
        let mut polygon = [Vector2::zeros(); MOST_VERTICES];
        let mut next = [Vector2::zeros(); MOST_VERTICES];
        polygon[..region.len()].copy_from_slice(region);
        let mut count = region.len();
        for ((corner, wedge), sign) in self.corners.iter().zip(wedges).zip(signs) {
            for h in wedge {
                let h = h * sign;
                let side = |x: &Vector2<f64>| (x - corner).dot(&h);
                if polygon[..count].iter().all(|x| side(x) >= 0.0) {
                    continue;
                }
                let mut kept = 0;
                for a in 0..count {
                    let (x, y) = (polygon[a], polygon[(a + 1) % count]);
                    let (sx, sy) = (side(&x), side(&y));
                    // Rounding can make a clipped region a little non-convex: give up rather
                    // than overflow.
                    if sx >= 0.0 {
                        *next.get_mut(kept)? = x;
                        kept += 1;
                    }
                    if (sx >= 0.0) != (sy >= 0.0) {
                        *next.get_mut(kept)? = x + (y - x) * (sx / (sx - sy));
                        kept += 1;
                    }
                }
                if kept < 3 {
                    return None;
                }
                std::mem::swap(&mut polygon, &mut next);
                count = kept;
            }
        }
        Some(polygon[..count].iter().sum::<Vector2<f64>>() / count as f64)
    }
}

/// Whether the least eigenvalue of `a` = Σ g gᵀ (as summed) is at least `t`: a Cholesky
/// factorisation of `a` less (t + slack)·I completes with positive pivots.
/// The slack covers the rounding of the sums (‖ΔA‖₂ ≤ 6·(n + 3)·u·n, n ≤ 384 wrenches of unit
/// length, trace n) and the factorisation's backward error (γ₇·trace, Higham Thm 10.3).
fn least_eigenvalue_at_least(mut a: Square6, t: f64) -> bool {
    let trace: f64 = (0..6).map(|i| a[i][i]).sum();
    let shift = t + 1e-12 * (1.0 + trace);
    if !shift.is_finite() {
        return false;
    }
    for (i, row) in a.iter_mut().enumerate() {
        row[i] -= shift;
    }
    for j in 0..6 {
        let pivot = a[j][j] - (0..j).map(|k| a[j][k] * a[j][k]).sum::<f64>();
        if !positive(pivot) {
            return false;
        }
        let d = pivot.sqrt();
        a[j][j] = d;
        for i in j + 1..6 {
            a[i][j] = (a[i][j] - (0..j).map(|k| a[i][k] * a[j][k]).sum::<f64>()) / d;
        }
    }
    true
}

/// x > 0, false for NaN.
fn positive(x: f64) -> bool {
    x > 0.0
}

/// `d`'s coordinates in the plane of `axes`.
fn flat(axes: &[Vec3; 2], d: &Vec3) -> Vector2<f64> {
    Vector2::new(d.dot(&axes[0]), d.dot(&axes[1]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The seven vertices of a regular simplex around the origin in R⁶, scaled by `s`: its
    /// inradius, the origin's depth, is s/6.
    fn simplex(s: f64) -> Vec<Wrench6> {
        // The unit vectors e_i − c (c the centroid of e_1..e_7 in R⁷), written in an orthonormal
        // basis of the hyperplane x·1 = 0.
        let basis: Vec<nalgebra::SVector<f64, 7>> = (0..6)
            .map(|k| {
                let mut b = nalgebra::SVector::<f64, 7>::zeros();
                for i in 0..=k {
                    b[i] = 1.0;
                }
                b[k + 1] = -((k + 1) as f64);
                b.normalize()
            })
            .collect();
        (0..7)
            .map(|i| {
                let mut e = nalgebra::SVector::<f64, 7>::repeat(-1.0 / 7.0);
                e[i] += 1.0;
                let e = e.normalize() * s;
                Wrench6::from_fn(|k, _| basis[k].dot(&e))
            })
            .collect()
    }

    fn weights(points: &[Wrench6], alpha: &[f64]) -> (Weights, Square6) {
        let residual = points.iter().zip(alpha).fold(Wrench6::zeros(), |r, (g, a)| r + g * *a);
        let gram = std::array::from_fn(|r| std::array::from_fn(|c| points.iter().map(|g| g[r] * g[c]).sum()));
        let least = alpha.iter().copied().fold(f64::INFINITY, f64::min);
        (Weights { least, total: alpha.iter().sum(), count: points.len(), residual }, gram)
    }

    /// On a regular simplex with equal weights the bound is σ_G·α_min/C = 0.672 times the true
    /// depth (σ_G = √(7/6)·s, α = 1/7, C = 1 + √7/7): a simplex 1.45·10⁻⁶ deep fails and one
    /// 1.55·10⁻⁶ deep passes, so a bound a few per cent too bold, or too timid, fails this.
    /// Weights that do not balance, a flat simplex and weights that are not positive fail.
    #[test]
    fn the_depth_bound_is_sound_and_tight_on_a_regular_simplex() {
        let check = |depth: f64| {
            let points = simplex(6.0 * depth);
            let (w, gram) = weights(&points, &[1.0 / 7.0; 7]);
            deep_inside(&w, gram)
        };
        assert!(!check(1.45e-6) && !check(0.5e-6));
        assert!(check(1.55e-6) && check(0.1));
        // Weights that leave a residual beyond what the ball allows.
        let points = simplex(1.0);
        let mut alpha = [1.0 / 7.0; 7];
        assert!(deep_inside(&weights(&points, &alpha).0, weights(&points, &alpha).1));
        alpha[0] *= 3.0;
        assert!(!deep_inside(&weights(&points, &alpha).0, weights(&points, &alpha).1));
        // A flat simplex (the last coordinate zero): no ball around the origin in R⁶.
        let flat: Vec<Wrench6> =
            points.iter().map(|g| Wrench6::from_fn(|k, _| if k < 5 { g[k] } else { 0.0 })).collect();
        let (w, gram) = weights(&flat, &[1.0 / 7.0; 7]);
        assert!(!deep_inside(&w, gram));
        // Non-finite or non-positive weights.
        let (mut w, gram) = weights(&points, &[1.0 / 7.0; 7]);
        w.least = 0.0;
        assert!(!deep_inside(&w, gram));
        w.least = f64::NAN;
        assert!(!deep_inside(&w, gram));
    }
}
