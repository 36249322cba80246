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

/// Subsets whose normalised Gram determinant (squared sine-volume) is below this are treated
/// as dependent and skipped: a smaller subset spans the same face.
const INDEPENDENCE_EPS: f64 = 1e-22;

/// Coefficients may be this far below zero and still count (rounding of exact zeros).
const COEFF_EPS: f64 = 1e-12;

/// Distance from `q` to conv(`points`), `points.len() ≤ 8`.
pub fn hull_distance(points: &[Wrench], q: &Wrench) -> f64 {
    let mut best = f64::INFINITY;
    for mask in 1u32..(1 << points.len()) {
        let (sel, size) = select(points, mask);
        if size > 4 {
            continue;
        }
        let base = sel[0];
        let mut dirs = [Wrench::zeros(); 3];
        for (d, s) in dirs.iter_mut().zip(&sel[1..size]) {
            *d = s - base;
        }
        let Some(mu) = project(&dirs[..size - 1], &(q - base)) else {
            continue;
        };
        let lambda0 = 1.0 - mu.iter().sum::<f64>();
        if lambda0 < -COEFF_EPS || mu.iter().any(|&m| m < -COEFF_EPS) {
            continue;
        }
        let x = dirs.iter().zip(&mu).fold(base, |acc, (d, m)| acc + d * *m);
        best = best.min((x - q).norm());
    }
    best
}

/// Distance from `q` to cone(`gens`) = {Σ α_j g_j : α ≥ 0}, `gens.len() ≤ 8`.
pub fn cone_distance(gens: &[Wrench], q: &Wrench) -> f64 {
    let mut best = q.norm(); // the apex, α = 0
    for mask in 1u32..(1 << gens.len()) {
        let (sel, size) = select(gens, mask);
        if size > 3 {
            continue;
        }
        let Some(alpha) = project(&sel[..size], q) else {
            continue;
        };
        if alpha.iter().any(|&a| a < -COEFF_EPS) {
            continue;
        }
        let x = sel
            .iter()
            .zip(&alpha)
            .fold(Wrench::zeros(), |acc, (g, a)| acc + g * *a);
        best = best.min((x - q).norm());
    }
    best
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

/// Least-squares coefficients of `q` on the columns `dirs` (at most three; normal
/// equations), zero-padded to three, or `None` when the columns are (numerically) dependent.
/// Unused rows of the 3×3 Gram matrix are set to the identity, which leaves the determinant
/// and the used coefficients unchanged and keeps everything on the stack.
fn project(dirs: &[Wrench], q: &Wrench) -> Option<[f64; 3]> {
    let d = dirs.len();
    let mut gram = nalgebra::Matrix3::<f64>::identity();
    let mut rhs = nalgebra::Vector3::<f64>::zeros();
    let mut scale = 1.0;
    for i in 0..d {
        for j in 0..d {
            gram[(i, j)] = dirs[i].dot(&dirs[j]);
        }
        rhs[i] = dirs[i].dot(q);
        scale *= dirs[i].norm_squared();
    }
    if d > 0 && (scale == 0.0 || gram.determinant() <= INDEPENDENCE_EPS * scale) {
        return None;
    }
    let x = gram.lu().solve(&rhs)?;
    Some([x[0], x[1], x[2]])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn w(x: f64, y: f64, z: f64) -> Wrench {
        Wrench::new(x, y, z)
    }

    #[test]
    fn hull_of_tetrahedron_around_origin_contains_it() {
        let pts = [
            w(1., 1., 1.),
            w(-1., -1., 1.),
            w(-1., 1., -1.),
            w(1., -1., -1.),
        ];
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
        assert!(cone_distance(&gens, &w(0.2, 0.3, 0.5)) < 1e-15);
        assert!((cone_distance(&gens, &w(-1., 0., 0.)) - 1.0).abs() < 1e-15);
        // A planar cone (two generators) holds only vectors in its plane.
        let flat = [w(1., 0., 0.), w(0., 1., 0.)];
        assert!(cone_distance(&flat, &w(1., 1., 0.)) < 1e-15);
        assert!((cone_distance(&flat, &w(1., 1., 1.)) - 1.0).abs() < 1e-12);
    }
}
