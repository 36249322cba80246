//! A cheap search for a certificate of "no" on solids, in f32: the CPU twin of `separate` in
//! shaders/solid.wgsl, and the CPU backend's last try before a cone test's fit (hull tests have
//! cheaper certificates there: [`crate::backend::cpu::solid`]).
//!
//! A test asks whether the origin lies in the convex hull of a point set P in R⁶: the tuple's
//! unit edge wrenches for the hull test (b = 0), and the same plus −b̂ for a cone test, since
//! a direction y with p·y < 0 for every p of P ∪ {−b̂} has g·y < 0 on every generator and
//! b̂·y > 0 (a strict separation of b̂ from the cone, which exists exactly when the origin is
//! outside conv(P ∪ {−b̂})). Gilbert's algorithm walks towards the point x of conv(P) nearest
//! the origin; its support value s·x = min_p p·x says at every step how far P lies on x's side,
//! so the search stops as soon as y = −x/|x| has every p·y ≤ −margin. It never says "yes":
//! tuples it cannot separate within [`SEARCH_ITERATIONS`] go to the next certificate or the
//! fit. The shader's version starts from the tuple's first point (its threads share no
//! previous direction) and confirms its direction in a pass of its own. A direction it returns is
//! checked again (in f64 by [`crate::model::solid::SolidProblem::separates`] on the CPU, against
//! a derived band on the GPU) before it decides anything, so how it was found does not matter.

use super::shared::SEARCH_ITERATIONS;

/// A point of R⁶ in f32.
pub(crate) type P6 = [f32; 6];

fn dot(a: &P6, b: &P6) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// A unit y with p·y ≤ −`margin` for every point (the points' hull then lies at least that far
/// from the origin), or `None`. The walk starts at the point of largest p·`warm` — where the
/// nearest point lies when `warm` separated a neighbouring tuple — or else at the first point.
pub(crate) fn separate(points: &[P6], warm: Option<&P6>, margin: f32) -> Option<P6> {
    let first = match warm {
        Some(w) => {
            (0..points.len()).fold(0, |best, j| if dot(&points[j], w) > dot(&points[best], w) { j } else { best })
        }
        None => 0,
    };
    let mut x = *points.get(first)?;
    for _ in 0..SEARCH_ITERATIONS {
        let xx = dot(&x, &x);
        if xx.is_nan() || xx <= 1e-12 {
            return None; // the origin is (nearly) in the hull: likely a member
        }
        let (s, sx) =
            points.iter().map(|p| (p, dot(p, &x))).fold((&x, f32::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
        let length = xx.sqrt();
        if sx >= margin * length {
            return Some(x.map(|v| -v / length));
        }
        let d: P6 = std::array::from_fn(|r| x[r] - s[r]);
        let (gap, dd) = (xx - sx, dot(&d, &d));
        if dd <= 0.0 || gap <= 0.0 {
            return None; // no progress (a NaN goes on to fail the test above)
        }
        let step = (gap / dd).min(1.0);
        x = std::array::from_fn(|r| x[r] - step * d[r]);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit(v: P6) -> P6 {
        let n = dot(&v, &v).sqrt();
        v.map(|c| c / n)
    }

    #[test]
    fn separates_a_cap_and_gives_up_around_the_origin() {
        // Points in a cap around e0: separated by −e0-ish directions with a margin.
        let cap: Vec<P6> = (0..12)
            .map(|j| {
                let a = j as f32 * 0.5;
                unit([1.0, 0.3 * a.cos(), 0.3 * a.sin(), 0.1 * (j % 3) as f32, -0.05, 0.02])
            })
            .collect();
        let y = separate(&cap, None, 1e-3).expect("a cap separates");
        assert!((dot(&y, &y) - 1.0).abs() < 1e-5);
        assert!(cap.iter().all(|p| dot(p, &y) <= -1e-3));
        // Warm from its own answer: separates at once, again.
        assert!(separate(&cap, Some(&y), 1e-3).is_some());
        // Add the opposite points: the origin is inside, no certificate.
        let both: Vec<P6> = cap.iter().flat_map(|p| [*p, p.map(|c| -c)]).collect();
        assert_eq!(separate(&both, None, 1e-6), None);
        assert_eq!(separate(&[], None, 1e-6), None);
    }
}
