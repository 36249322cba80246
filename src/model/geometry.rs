//! Reference geometry in f64: distance from a point to a convex hull or a convex cone of at
//! most eight wrenches, by exhaustive enumeration of supports.
//!
//! The closest point of a polytope (cone) to q lies in the relative interior of one face, so
//! it is the projection of q onto the affine (linear) span of an independent subset of the
//! generators whose barycentric (conic) coefficients are all ≥ 0. Enumerating every such
//! subset and keeping the nearest valid projection gives the exact distance, with no pivoting
//! rules and no iteration: slow, but short enough to check by reading. These distances are the
//! truth every fast backend must reproduce.

use super::Wrench;

/// A tuple is a member when its target lies within this distance of the hull (cone), in
/// wrench space with unit generators. Documented in docs/MODEL.md.
pub const MEMBER_TOL: f64 = 1e-9;

/// Coefficients may be this far below zero and still count (rounding of exact zeros).
const COEFF_EPS: f64 = 1e-12;

/// Distance from `q` to conv(`points`), `points.len() ≤ 8`.
///
/// Every candidate is an explicit point Σ λ_i p_i with λ ≥ −`COEFF_EPS`, Σλ = 1, so even an
/// ill-conditioned subset can only over-estimate the distance, never under-estimate it.
pub fn hull_distance(points: &[Wrench], q: &Wrench) -> f64 {
    let mut best = f64::INFINITY;
    for mask in 1u32..(1 << points.len()) {
        let (s, size) = select(points, mask);
        let lambda: Option<[f64; 4]> = match size {
            1 => Some([1.0, 0.0, 0.0, 0.0]),
            2 => {
                // Segment: project q on the line a + t(b − a).
                let d = s[1] - s[0];
                let t = (q - s[0]).dot(&d) / d.norm_squared();
                Some([1.0 - t, t, 0.0, 0.0])
            }
            3 => {
                // Triangle: barycentric coordinates of q's projection on its plane.
                let (e1, e2, w) = (s[1] - s[0], s[2] - s[0], q - s[0]);
                let n = e1.cross(&e2);
                let nn = n.norm_squared();
                let (l1, l2) = (w.cross(&e2).dot(&n) / nn, e1.cross(&w).dot(&n) / nn);
                Some([1.0 - l1 - l2, l1, l2, 0.0])
            }
            4 => {
                // Tetrahedron: barycentric coordinates from signed volumes.
                let r = [s[0] - q, s[1] - q, s[2] - q, s[3] - q];
                let v = [
                    det(&r[1], &r[2], &r[3]),
                    -det(&r[0], &r[2], &r[3]),
                    det(&r[0], &r[1], &r[3]),
                    -det(&r[0], &r[1], &r[2]),
                ];
                let total: f64 = v.iter().sum();
                Some(v.map(|x| x / total))
            }
            _ => None,
        };
        let Some(lambda) = lambda.filter(|l| l.iter().all(|x| x.is_finite() && *x >= -COEFF_EPS)) else { continue };
        let x = s.iter().zip(&lambda).fold(Wrench::zeros(), |acc, (p, l)| acc + p * *l);
        best = best.min((x - q).norm());
    }
    best
}

/// Distance from `q` to cone(`gens`) = {Σ α_j g_j : α ≥ 0}, `gens.len() ≤ 8`. Candidates
/// are explicit points Σ α_j g_j with α ≥ −`COEFF_EPS`, as for [`hull_distance`].
///
/// Unlike barycentric λ (at most 1), conic α are unbounded: near-antiparallel pairs or nearly
/// coplanar triples need α ~ 1/δ, and rounding Σ α g then errs by ~ε Σ|α| in any direction,
/// which could make a target look closer than it is. Each candidate's distance is therefore
/// raised by a bound on that rounding, so the result never under-estimates: an ill-conditioned
/// face can only make a tuple a non-member, never a false member.
pub fn cone_distance(gens: &[Wrench], q: &Wrench) -> f64 {
    let mut best = q.norm(); // the apex, α = 0
    for mask in 1u32..(1 << gens.len()) {
        let (g, size) = select(gens, mask);
        let alpha: Option<[f64; 3]> = match size {
            1 => Some([q.dot(&g[0]) / g[0].norm_squared(), 0.0, 0.0]),
            2 => {
                // Project q on the plane of g0, g1 and solve in it.
                let n = g[0].cross(&g[1]);
                let nn = n.norm_squared();
                let x = q - n * (q.dot(&n) / nn);
                Some([x.cross(&g[1]).dot(&n) / nn, g[0].cross(&x).dot(&n) / nn, 0.0])
            }
            3 => {
                // Cramer's rule: q = Σ α_j g_j.
                let d = det(&g[0], &g[1], &g[2]);
                Some([det(q, &g[1], &g[2]) / d, det(&g[0], q, &g[2]) / d, det(&g[0], &g[1], q) / d])
            }
            _ => None,
        };
        let Some(alpha) = alpha.filter(|a| a.iter().all(|x| x.is_finite() && *x >= -COEFF_EPS)) else { continue };
        let x = g.iter().zip(&alpha).fold(Wrench::zeros(), |acc, (v, a)| acc + v * *a);
        let d = (x - q).norm();
        if d < best {
            // |g| ≤ max(1, |g|²): no square root for the (unit) generators used here.
            let weight: f64 = g.iter().zip(&alpha).take(size).map(|(v, a)| a.abs() * v.norm_squared().max(1.0)).sum();
            best = best.min(d + ROUNDING * size as f64 * weight);
        }
    }
    best
}

/// Per-term bound on the rounding of a sum of products Σ α_j g_j, relative to Σ|α_j||g_j|:
/// a few units of f64 rounding per operation, with margin for the norm.
const ROUNDING: f64 = 4.0 * f64::EPSILON;

/// det[a b c] = a · (b × c).
pub fn det(a: &Wrench, b: &Wrench, c: &Wrench) -> f64 {
    a.dot(&b.cross(c))
}

/// The first (up to) four generators picked by `mask`, and how many `mask` picks.
fn select(v: &[Wrench], mask: u32) -> ([Wrench; 4], usize) {
    let mut out = [Wrench::zeros(); 4];
    let mut size = 0;
    for (i, w) in v.iter().enumerate() {
        if mask >> i & 1 == 1 {
            if size < 4 {
                out[size] = *w;
            }
            size += 1;
        }
    }
    (out, size)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(x: f64, y: f64, z: f64) -> Wrench {
        Wrench::new(x, y, z)
    }

    #[test]
    fn hull_of_tetrahedron_around_origin_contains_it() {
        let pts = [w(1., 1., 1.), w(-1., -1., 1.), w(-1., 1., -1.), w(1., -1., -1.)];
        assert!(hull_distance(&pts, &Wrench::zeros()) < 1e-12);
        let shifted: Vec<Wrench> = pts.iter().map(|p| p + w(3., 0., 0.)).collect();
        assert!((hull_distance(&shifted, &Wrench::zeros()) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn flat_hull_and_segment() {
        // Origin on a segment (degenerate hull) is inside; beside it is not.
        let seg = [w(1., 0., 0.), w(-1., 0., 0.)];
        assert!(hull_distance(&seg, &Wrench::zeros()) < 1e-15);
        assert!((hull_distance(&seg, &w(0., 0.5, 0.)) - 0.5).abs() < 1e-15);
    }

    #[test]
    fn cone_membership_and_distance() {
        let gens = [w(1., 0., 0.), w(0., 1., 0.), w(0., 0., 1.)];
        assert!(cone_distance(&gens, &w(0.2, 0.3, 0.5)) < 1e-14); // the rounding bound only
        assert!((cone_distance(&gens, &w(-1., 0., 0.)) - 1.0).abs() < 1e-15);
        // A planar cone (two generators) holds only vectors in its plane.
        let flat = [w(1., 0., 0.), w(0., 1., 0.)];
        assert!(cone_distance(&flat, &w(1., 1., 0.)) < 1e-14);
        assert!((cone_distance(&flat, &w(1., 1., 1.)) - 1.0).abs() < 1e-12);
    }
}

#[cfg(test)]
mod conditioning {
    use super::*;

    /// Near-antiparallel generators span a wedge of angle π − δ whose interior directions need
    /// coefficients ~1/δ, and rounding Σ α g then errs by ~ε/δ in every direction. A target just
    /// off the wedge's plane must never look closer than it is (a false member).
    #[test]
    fn ill_conditioned_wedges_never_under_estimate() {
        let mut rng = 0x9e3779b97f4a7c15u64;
        let mut uniform = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for e in 3..=12 {
            let delta = 10f64.powi(-e);
            for _ in 0..300 {
                // A random orthonormal frame (u, v, n): the wedge lies in the (u, v) plane.
                let a = Wrench::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5).normalize();
                let u = a;
                let v = u.cross(&Wrench::new(uniform() - 0.5, uniform() - 0.5, uniform() - 0.5)).normalize();
                let n = u.cross(&v);
                let g0 = u;
                let g1 = (u * -delta.cos() + v * delta.sin()).normalize();
                let h = 3e-9;
                let q = (v + n * h).normalize();
                let exact = (q - v * q.dot(&v) - u * q.dot(&u)).norm(); // its out-of-plane part
                let got = cone_distance(&[g0, g1], &q);
                assert!(got >= exact * (1.0 - 1e-3), "δ = {delta:e}: distance {got:e} below the true {exact:e}");
            }
        }
    }
}
