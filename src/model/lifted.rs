//! A direction of "no" for the hull test of three point contacts, built in their plane and
//! lifted into space, where the small fit would need thousands of operations to find one.
//!
//! A functional y = (A, Lω) on wrenches (f, (p − o) × f / L) gives f·w(p), with
//! w(p) = A + ω × (p − o) the velocity field of a rigid motion. So y separates the edge wrenches
//! of the contacts exactly when w(p_i) has a negative product with every edge of pyramid i.
//! Write w on the contacts' plane Π (unit normal z) as an in-plane part, the velocity field of
//! a planar motion (V, ω_z), and an out-of-plane part h(p)·z, where h is an affine function on
//! Π that three values at the three contacts fix (the rest of A and ω). For an in-plane part
//! u_i, some h_i works at contact i exactly when u_i has a negative product with every force of
//! the pyramid that lies in Π (Farkas, in one dimension): with the section's two bounding rays
//! r, r′, when u_i·r < 0 and u_i·r′ < 0. That is the planar problem: a planar motion t with
//! t·(r, (d_i × r)) < 0 for the (at most six) planar wrenches of the rays, which three
//! contacts pose in R³. Its solution, the h_i from one-dimensional intervals, and the affine
//! interpolation are closed forms.
//!
//! The direction is a proposal: the caller checks it with the margins of
//! `SolidProblem::separates_hull`, so a rounding or a near-tie costs only the fall-back.

use super::balance::Plane;
use super::solid::{Vec3, Wrench6};
use nalgebra::{Matrix2, Vector2, Vector3};

/// A direction proposed to separate the edge wrenches of three point contacts at `positions`,
/// with pyramid edges `pyramids`, from the origin (wrench torques taken about `origin` and
/// divided by `scale`); `None` where the construction finds none (module docs).
pub(crate) fn lifted_direction(
    positions: [Vec3; 3],
    pyramids: [&[Vec3]; 3],
    origin: &Vec3,
    scale: f64,
) -> Option<Wrench6> {
    let plane = Plane::new(positions)?;
    let z = plane.normal();
    let d = plane.corners;
    // Lengths in units of the triangle's size, so that the motion's parts weigh alike.
    let size = d.iter().map(|c| c.norm()).fold(0.0, f64::max);
    let mut rays = [Vector3::zeros(); 6];
    let mut count = 0;
    for (corner, edges) in d.iter().zip(pyramids) {
        for r in plane.section(edges).into_iter().flatten() {
            let g = Vector3::new(r.x, r.y, corner.perp(&r) / size);
            rays[count] = g.try_normalize(0.0)?;
            count += 1;
        }
    }
    let t = planar_motion(&rays[..count])?;
    // The in-plane velocity at each contact, and the out-of-plane speed that clears its pyramid.
    let (v, spin) = (Vector2::new(t.x, t.y), t.z / size);
    // The motion's own scale (any, where no section constrains it), for the one-sided bounds.
    let speed = Some(t.norm()).filter(|&s| s > 0.0).unwrap_or(1.0);
    let mut h = [0.0; 3];
    let mut u = [Vec3::zeros(); 3];
    for i in 0..3 {
        let flat = v + Vector2::new(-d[i].y, d[i].x) * spin;
        u[i] = plane.axes[0] * flat.x + plane.axes[1] * flat.y;
        h[i] = clearing(&u[i], &z, pyramids[i], u[i].norm().max(speed))?;
    }
    // h(q) = h₀ + α q_y − β q_x in plane coordinates q relative to p₀, from ω_t = α a₀ + β a₁.
    let m = Matrix2::new(d[1].y, -d[1].x, d[2].y, -d[2].x);
    let ab = m.try_inverse()? * Vector2::new(h[1] - h[0], h[2] - h[0]);
    let omega = z * spin + plane.axes[0] * ab.x + plane.axes[1] * ab.y;
    let at_p0 = u[0] + z * h[0];
    let a = at_p0 + omega.cross(&(origin - positions[0]));
    let b = omega * scale;
    Wrench6::from_column_slice(&[a.x, a.y, a.z, b.x, b.y, b.z]).try_normalize(0.0)
}

/// A planar motion t with t·g < 0 for every unit `rays` wrench g: −Σg where that serves, else
/// the sum of the extreme rays of {t : t·g ≤ 0} (normalised cross products of two g that every
/// other g lies on one side of), which lies inside that cone where it is pointed and has an
/// inside; `None` where neither is strict (the g span no open half-space, or only a plane).
fn planar_motion(rays: &[Vector3<f64>]) -> Option<Vector3<f64>> {
    let strict = |t: &Vector3<f64>| rays.iter().all(|g| t.dot(g) < 0.0);
    let t = -rays.iter().sum::<Vector3<f64>>();
    if strict(&t) {
        return Some(t);
    }
    let mut sum = Vector3::zeros();
    for a in 0..rays.len() {
        for b in a + 1..rays.len() {
            let Some(c) = rays[a].cross(&rays[b]).try_normalize(1e-9) else { continue };
            let dots = rays.iter().map(|g| g.dot(&c));
            let (least, most) = dots.fold((0.0f64, 0.0f64), |(l, m), x| (l.min(x), m.max(x)));
            if most <= 1e-12 {
                sum += c;
            } else if least >= -1e-12 {
                sum -= c;
            }
        }
    }
    strict(&sum).then_some(sum)
}

/// The middle of the speeds s along z for which u + s·z has a negative product with every
/// edge of the pyramid, or the speed `reach` beyond the one bound where the pyramid lies on one
/// side of the plane; `None` where there is none.
fn clearing(u: &Vec3, z: &Vec3, pyramid: &[Vec3], reach: f64) -> Option<f64> {
    let (mut low, mut high) = (f64::NEG_INFINITY, f64::INFINITY);
    for e in pyramid {
        let (across, along) = (e.dot(z), e.dot(u));
        if across > 0.0 {
            high = high.min(-along / across);
        } else if across < 0.0 {
            low = low.max(-along / across);
        } else if along >= 0.0 {
            return None;
        }
    }
    let s = match (low.is_finite(), high.is_finite()) {
        (true, true) if low < high => 0.5 * (low + high),
        (true, false) => low + reach,
        (false, true) => high - reach,
        (false, false) => 0.0,
        _ => return None,
    };
    s.is_finite().then_some(s)
}
