//! Analytic solids sampled into surface contacts (SPEC §5): `sphere:R` and `ellipsoid:A,B,C`,
//! centred at the origin (their volume centroid), deterministic and close to uniform by area.
//!
//! A sphere takes the Fibonacci lattice: point i of N at height z = 1 − (2i + 1)/N and
//! longitude i times the golden angle, which is uniform by area (Archimedes: area is uniform
//! in z). An ellipsoid is the image of the sphere under S = diag(A, B, C), which stretches area
//! by ABC·|S⁻¹u| at the direction u. It takes a lattice 16·⌈longest/shortest axis⌉ times
//! finer, weighs each point by that stretch, and picks N of them at evenly spaced quantiles of
//! the running weight: no lattice point then weighs more than a quantile step, so none is
//! picked twice. Both are convex, so every contact is reachable.

use super::domain;
use super::mesh::Mesh;
use super::shape::{named_numbers, positive_sizes, spec_error};
use super::solid::{SolidContact, SolidSet, Vec3};
use crate::{Error, Result};

/// Lattice points per contact sampled on an ellipsoid, per unit of its axis ratio.
const OVERSAMPLE: usize = 16;
/// Most points of an ellipsoid's finer lattice (about ten seconds of sampling).
pub const MAX_LATTICE: u64 = 1 << 30;
/// Largest ratio of an ellipsoid's axes (the finer lattice grows with it).
pub const MAX_AXIS_RATIO: f64 = 1000.0;

/// An analytic solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SolidShape {
    /// A sphere.
    Sphere {
        /// Radius R.
        r: f64,
    },
    /// The ellipsoid x²/A² + y²/B² + z²/C² = 1.
    Ellipsoid {
        /// Semi-axis A along x.
        a: f64,
        /// Semi-axis B along y.
        b: f64,
        /// Semi-axis C along z.
        c: f64,
    },
    /// The superquadric (|x/A|^(2/E2) + |y/B|^(2/E2))^(E2/E1) + |z/C|^(2/E1) = 1: E = 1 an
    /// ellipsoid, E → 0 a box, E = 2 an octahedron, E > 2 pinched (not convex).
    Superquadric {
        /// Semi-axes along x, y, z.
        axes: [f64; 3],
        /// Exponents E1 (north–south) and E2 (around z).
        e: [f64; 2],
    },
}

/// Exponents a superquadric may have.
pub const EXPONENTS: (f64, f64) = (0.1, 3.0);

/// The solid shape specs, as messages list them.
const SOLIDS: &str = "sphere:R, ellipsoid:A,B,C, superquadric:A,B,C,E1,E2, or a .obj/.stl mesh";

impl SolidShape {
    /// Whether `spec` names a solid (so that commands taking `--shape` can tell the two
    /// dimensions apart by the name alone).
    pub fn names_solid(spec: &str) -> bool {
        ["sphere:", "ellipsoid:", "superquadric:"].iter().any(|p| spec.trim_start().starts_with(p))
    }

    /// Parse `sphere:R`, `ellipsoid:A,B,C` or `superquadric:A,B,C,E1,E2` (positive, finite
    /// lengths; exponents in [`EXPONENTS`]), with the planar shapes' number rules and messages
    /// ([`super::shape::Shape::parse`]).
    pub fn parse(spec: &str) -> Result<SolidShape> {
        let (name, nums) = named_numbers(spec, &format!("expected NAME:ARGS ({SOLIDS})"))?;
        // A superquadric's last two values are exponents, checked against their own range.
        positive_sizes(spec, &nums[..nums.len().min(3)])?;
        match (name, nums.as_slice()) {
            ("sphere", &[r]) => Ok(SolidShape::Sphere { r }),
            ("ellipsoid", &[a, b, c]) if a.max(b).max(c) <= MAX_AXIS_RATIO * a.min(b).min(c) => {
                Ok(SolidShape::Ellipsoid { a, b, c })
            }
            ("ellipsoid", &[_, _, _]) => Err(spec_error(
                spec,
                format!("the longest semi-axis may be at most {MAX_AXIS_RATIO} times the shortest"),
            )),
            ("superquadric", &[a, b, c, e1, e2]) => {
                if a.max(b).max(c) > MAX_AXIS_RATIO * a.min(b).min(c) {
                    return Err(spec_error(
                        spec,
                        format!("the longest semi-axis may be at most {MAX_AXIS_RATIO} times the shortest"),
                    ));
                }
                if ![e1, e2].iter().all(|e| (EXPONENTS.0..=EXPONENTS.1).contains(e)) {
                    let (lo, hi) = EXPONENTS;
                    return Err(spec_error(spec, format!("the exponents E1, E2 must lie in [{lo}, {hi}]")));
                }
                Ok(SolidShape::Superquadric { axes: [a, b, c], e: [e1, e2] })
            }
            ("sphere" | "ellipsoid" | "superquadric", v) => {
                Err(spec_error(spec, format!("wrong number of values ({})", v.len())))
            }
            _ => Err(spec_error(spec, format!("unknown solid '{name}' ({SOLIDS})"))),
        }
    }

    /// `n` contacts on the surface with the volume centroid (the coordinate origin; for a
    /// superquadric its tessellation's, the origin up to rounding), for
    /// 4 ≤ n ≤ [`domain::MAX_CONTACTS`] and a finer lattice of at most [`MAX_LATTICE`] points;
    /// reachability for fingers of `radius` (every contact of a convex solid; a superquadric is
    /// sampled on its tessellation, [`SolidShape::tessellate`]).
    pub fn sample(&self, n: usize, radius: f64) -> Result<SolidSet> {
        if !(4..=domain::MAX_CONTACTS).contains(&n) {
            return Err(Error::param(
                "--samples",
                format!("{n} (a solid takes 4..={} contacts)", domain::MAX_CONTACTS),
            ));
        }
        if self.lattice_points(n) > MAX_LATTICE {
            return Err(Error::param(
                "--samples",
                format!(
                    "{n} contacts on this solid need a lattice of {} points (at most {MAX_LATTICE}): fewer samples or a \
                     rounder solid",
                    self.lattice_points(n)
                ),
            ));
        }
        let extent = match *self {
            SolidShape::Sphere { r } => r,
            SolidShape::Ellipsoid { a, b, c } | SolidShape::Superquadric { axes: [a, b, c], .. } => a.max(b).max(c),
        };
        domain::check_radius(radius, extent)?;
        let contacts = match *self {
            SolidShape::Superquadric { .. } => {
                if n > super::mesh::MAX_SAMPLES {
                    let most = super::mesh::MAX_SAMPLES;
                    return Err(Error::param("--samples", format!("{n} (a superquadric takes 4..={most} contacts)")));
                }
                return self.tessellate(n).map_err(|m| Error::param("--shape", m))?.sample(n, radius);
            }
            SolidShape::Sphere { r } => {
                (0..n).map(|i| lattice(i, n)).map(|u| SolidContact { p: u * r, normal: u, reachable: true }).collect()
            }
            SolidShape::Ellipsoid { a, b, c } => ellipsoid(n, [a, b, c], self.lattice_points(n) as usize),
        };
        Ok(SolidSet { contacts, centroid: Some(Vec3::zeros()) })
    }

    /// A superquadric's surface as a closed mesh of about 32 triangles per contact: rings of
    /// constant latitude η and meridians of longitude ω, through (A·c(η)^E1·c(ω)^E2,
    /// B·c(η)^E1·s(ω)^E2, C·s(η)^E1) with c(t)^e = sgn(cos t)|cos t|^e and s likewise.
    pub fn tessellate(&self, n: usize) -> std::result::Result<Mesh, String> {
        let SolidShape::Superquadric { axes: [a, b, c], e: [e1, e2] } = *self else {
            return Err("only superquadrics are tessellated".into());
        };
        let rows = ((8 * n) as f64).sqrt().ceil().max(16.0) as usize;
        let cols = 2 * rows;
        let pow = |t: f64, e: f64| t.signum() * t.abs().powf(e);
        let pi = std::f64::consts::PI;
        let mut vertices = vec![Vec3::new(0.0, 0.0, -c)];
        for i in 1..rows {
            let eta = -pi / 2.0 + pi * i as f64 / rows as f64;
            let (ce, se) = (pow(eta.cos(), e1), pow(eta.sin(), e1));
            for j in 0..cols {
                let omega = 2.0 * pi * j as f64 / cols as f64;
                vertices.push(Vec3::new(a * ce * pow(omega.cos(), e2), b * ce * pow(omega.sin(), e2), c * se));
            }
        }
        vertices.push(Vec3::new(0.0, 0.0, c));
        let ring = |i: usize, j: usize| (1 + (i - 1) * cols + j % cols) as u32;
        let top = vertices.len() as u32 - 1;
        let mut triangles = Vec::with_capacity(2 * rows * cols);
        for j in 0..cols {
            triangles.push([0, ring(1, j + 1), ring(1, j)]);
            triangles.push([ring(rows - 1, j), ring(rows - 1, j + 1), top]);
            for i in 1..rows - 1 {
                let (p, q, r, s) = (ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j));
                triangles.push([p, q, r]);
                triangles.push([p, r, s]);
            }
        }
        Mesh::new(vertices, triangles)
    }

    /// Points of the finer lattice an ellipsoid's `n` contacts are picked from.
    fn lattice_points(&self, n: usize) -> u64 {
        match *self {
            SolidShape::Sphere { .. } => n as u64,
            SolidShape::Superquadric { .. } => n as u64,
            SolidShape::Ellipsoid { a, b, c } => {
                let ratio = (a.max(b).max(c) / a.min(b).min(c)).ceil() as u64;
                n as u64 * OVERSAMPLE as u64 * ratio
            }
        }
    }
}

/// `n` contacts on the ellipsoid of semi-axes `[a, b, c]`, picked from a `fine` lattice by
/// area weight, in lattice order (from +z to −z).
fn ellipsoid(n: usize, [a, b, c]: [f64; 3], fine: usize) -> Vec<SolidContact> {
    let stretch = |u: &Vec3| Vec3::new(u.x / a, u.y / b, u.z / c).norm();
    let total: f64 = (0..fine).map(|i| stretch(&lattice(i, fine))).sum();
    let (mut run, mut out) = (0.0, Vec::with_capacity(n));
    for u in (0..fine).map(|i| lattice(i, fine)) {
        run += stretch(&u);
        // Take the lattice point where the running weight passes (k + ½)/n of the total.
        if out.len() < n && run >= (out.len() as f64 + 0.5) / n as f64 * total {
            let p = Vec3::new(u.x * a, u.y * b, u.z * c);
            let normal = Vec3::new(u.x / a, u.y / b, u.z / c).normalize();
            out.push(SolidContact { p, normal, reachable: true });
        }
    }
    out
}

/// Point `i` of the `n`-point Fibonacci lattice on the unit sphere.
fn lattice(i: usize, n: usize) -> Vec3 {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let z = 1.0 - (2 * i + 1) as f64 / n as f64;
    let s = (1.0 - z * z).max(0.0).sqrt();
    let phi = golden * i as f64;
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}
