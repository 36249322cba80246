//! Friction pyramids for point contacts in space (SPEC §5): the circular Coulomb cone replaced
//! by the inscribed pyramid of m edges, with a tangent basis fixed by the normal alone so that
//! maps are reproducible bit for bit.

use nalgebra::{Vector2, Vector3};

/// The m edges of the friction pyramid at a contact with outward unit normal ν, friction µ:
/// with n = −ν (the push direction), a = e_x if |ν_x| < 0.9 else e_y, u = normalise(a − (a·n)n),
/// v = n × u, edge j = n + µ(cos(2πj/m)·u + sin(2πj/m)·v) for j = 0..m−1. Each edge lies on the
/// circular cone (at angle atan µ from n), and the edges for 2m contain those for m exactly:
/// edge j of m is edge 2j of 2m, since 2πj/m and 2π·2j/(2m) round alike.
pub fn pyramid_edges(outward: &Vector3<f64>, mu: f64, m: usize) -> Vec<Vector3<f64>> {
    let (n, u, v) = tangent_basis(outward);
    section_corners(m).iter().map(|w| n + (u * w.x + v * w.y) * mu).collect()
}

/// The corners ω_j = (cos 2πj/m, sin 2πj/m) of the pyramid's section in its tangent basis.
pub fn section_corners(m: usize) -> Vec<Vector2<f64>> {
    (0..m)
        .map(|j| {
            let phi = std::f64::consts::TAU * j as f64 / m as f64;
            Vector2::new(phi.cos(), phi.sin())
        })
        .collect()
}

/// The push direction n = −ν and the tangent basis u, v of [`pyramid_edges`].
pub fn tangent_basis(outward: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
    let n = -outward;
    let a = if outward.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
    let u = (a - n * a.dot(&n)).normalize();
    (n, u, n.cross(&u))
}
