//! The documented input domain (docs/MODEL.md, "Input domain"): contact sets and parameters
//! outside it are rejected with a message, because f64 (and the f32 certificates of the fast
//! backends) can no longer decide them reliably — huge or tiny magnitudes overflow or
//! underflow, a contour far from the origin loses its shape to rounding, a flat contour has
//! no centroid and inward normals describe a different part.

use super::{ContactSet, Params, Vec2};

/// Most contacts in one set (indices are u32 and ranks are u64).
pub const MAX_CONTACTS: usize = 1 << 24;
/// Largest |x|, |y| of a contact.
pub const MAX_COORD: f64 = 1e9;
/// Smallest and largest extent L = max |p_i − o| of a contact set.
pub const EXTENT: (f64, f64) = (1e-9, 1e9);
/// Largest max |p_i| / L: a contour further from the coordinate origin loses precision.
pub const MAX_OFFSET: f64 = 1e6;
/// Smallest |area| / L² of the polygon through the contacts.
pub const MIN_AREA: f64 = 1e-6;
/// Finger radius range relative to L.
pub const RADIUS: (f64, f64) = (1e-6, 1e3);
/// Non-zero forces (f_po, F_x, F_y, T_z / L) lie in this range of magnitudes.
pub const FORCE: (f64, f64) = (1e-15, 1e15);
/// Largest friction coefficient (the cone is a half-plane long before).
pub const MAX_MU: f64 = 1e6;

/// Area centroid o and extent L of the polygon through the contacts, or why the set is
/// outside the domain.
pub fn frame(set: &ContactSet) -> Result<(Vec2, f64), String> {
    let n = set.len();
    if n < 3 {
        return Err(format!("need at least 3 contacts, found {n}"));
    }
    if n > MAX_CONTACTS {
        return Err(format!("{n} contacts (at most {MAX_CONTACTS})"));
    }
    let finite = |c: &super::Contact| [c.p.x, c.p.y, c.normal.x, c.normal.y, c.s].iter().all(|v| v.is_finite());
    if let Some(i) = set.contacts.iter().position(|c| !finite(c)) {
        return Err(format!("contact {i} is not finite (the shape's values overflow in f64)"));
    }
    if let Some((i, c)) =
        set.contacts.iter().enumerate().find(|(_, c)| !(c.p.x.abs() <= MAX_COORD && c.p.y.abs() <= MAX_COORD))
    {
        return Err(format!(
            "contact {i} at ({}, {}) is outside |x|, |y| ≤ {}",
            show(c.p.x),
            show(c.p.y),
            show(MAX_COORD)
        ));
    }
    let points: Vec<Vec2> = set.contacts.iter().map(|c| c.p).collect();
    let area = signed_area(&points);
    let (origin, l) = set.frame();
    if !(l >= EXTENT.0 && l <= EXTENT.1) {
        return Err(format!(
            "the contour's extent L = {} is outside [{}, {}]; rescale the units",
            show(l),
            show(EXTENT.0),
            show(EXTENT.1)
        ));
    }
    if area.is_nan() || area.abs() < MIN_AREA * l * l {
        return Err(format!(
            "the contour encloses no area (|area| = {} for an extent of {}): the contacts are collinear \
             or the contour folds back on itself",
            show(area.abs()),
            show(l)
        ));
    }
    let far = set.contacts.iter().map(|c| c.p.norm()).fold(0.0, f64::max);
    if far > MAX_OFFSET * l {
        return Err(format!(
            "the contour (extent {}) lies {} from the coordinate origin; move it closer (at most {} times \
             its extent)",
            show(l),
            show(far),
            show(MAX_OFFSET)
        ));
    }
    inward_normals(set, area)?;
    Ok((origin, l))
}

/// Signed area of the closed polygon through `points` (positive counter-clockwise), summed
/// relative to point 0 so that a small contour far from the origin keeps its area.
pub fn signed_area(points: &[Vec2]) -> f64 {
    (1..points.len().saturating_sub(1))
        .map(|i| {
            let (a, b) = (points[i] - points[0], points[i + 1] - points[0]);
            a.x * b.y - b.x * a.y
        })
        .sum::<f64>()
        / 2.0
}

/// Normals must point out of the contour: compared with the outward normal of the chord
/// through each contact's neighbours, most of them must agree.
fn inward_normals(set: &ContactSet, area: f64) -> Result<(), String> {
    let c = &set.contacts;
    let n = c.len();
    let orientation = area.signum();
    let inward = (0..n)
        .filter(|&i| {
            let chord = c[(i + 1) % n].p - c[(i + n - 1) % n].p;
            let outward = Vec2::new(chord.y, -chord.x) * orientation;
            outward.dot(&c[i].normal) < 0.0
        })
        .count();
    if 2 * inward > n {
        return Err(format!(
            "the normals point into the part at {inward} of {n} contacts; give outward unit normals \
             (negate nx and ny)"
        ));
    }
    Ok(())
}

/// A finger radius `r` against a part of extent `l`.
pub fn check_radius(r: f64, l: f64) -> crate::Result<()> {
    // L is computed, so a radius at a documented bound of a part of round size (1e-6 on
    // circle:1, whose L rounds to 1 + 2⁻⁵²) must not fall outside by an ulp.
    let slack = 1.0 + 1e-12;
    if r >= RADIUS.0 * l / slack && r <= RADIUS.1 * l * slack {
        return Ok(());
    }
    Err(crate::Error::param(
        "--radius",
        format!("{} is outside [{}, {}] times the part's size {}", show(r), show(RADIUS.0), show(RADIUS.1), show(l)),
    ))
}

/// Check parameters against a contact set of extent `l`.
pub fn check_params(params: &Params, l: f64) -> crate::Result<()> {
    let [fx, fy, tz] = params.wext;
    check_physics(params.mu, params.pull_off, params.radius, &[fx, fy], &[tz], l, l)
}

/// Check µ, f_po, r and the force and torque components of w_ext (torques are divided by L,
/// as in the wrench) against a part of size `size` (the finger radius) and torque scale `l`:
/// the checks of both dimensions (the same length for a planar part).
pub fn check_physics(
    mu: f64,
    pull_off: f64,
    radius: f64,
    forces: &[f64],
    torques: &[f64],
    size: f64,
    l: f64,
) -> crate::Result<()> {
    let param = crate::Error::param;
    check_radius(radius, size)?;
    let wext =
        forces.iter().map(|&f| ("--wext", "", f)).chain(torques.iter().map(|&t| ("--wext", " (torque / L)", t / l)));
    for (name, what, v) in std::iter::once(("--adhesion", "", pull_off)).chain(wext) {
        if v != 0.0 && !(v.abs() >= FORCE.0 && v.abs() <= FORCE.1) {
            return Err(param(
                name,
                format!(
                    "{}{what} is outside 0 ∪ [{}, {}] in magnitude; rescale the units",
                    show(v),
                    show(FORCE.0),
                    show(FORCE.1)
                ),
            ));
        }
    }
    if mu > MAX_MU {
        let msg = format!("{} (at most {}; the cone is a half-plane long before)", show(mu), show(MAX_MU));
        return Err(param("--mu", msg));
    }
    Ok(())
}

/// `v` finite and > 0 (a radius, a duration), else an error naming the argument `name`.
pub fn finite_positive(name: &str, v: f64) -> crate::Result<()> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(crate::Error::param(name, format!("{} (must be a finite number > 0)", show(v))))
    }
}

/// A number as messages show it: plain between 1e-4 and 1e9, else in exponent form, so
/// that 1e200 does not print 200 digits.
pub fn show(v: f64) -> String {
    if v == 0.0 || (v.abs() >= 1e-4 && v.abs() < 1e9) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}
