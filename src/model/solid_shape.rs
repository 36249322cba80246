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
}

impl SolidShape {
    /// Whether `spec` names a solid (so that commands taking `--shape` can tell the two
    /// dimensions apart by the name alone).
    pub fn names_solid(spec: &str) -> bool {
        ["sphere:", "ellipsoid:"].iter().any(|p| spec.trim_start().starts_with(p))
    }

    /// Parse `sphere:R` or `ellipsoid:A,B,C` (positive, finite lengths), with the planar shapes'
    /// number rules and messages ([`super::shape::Shape::parse`]).
    pub fn parse(spec: &str) -> Result<SolidShape> {
        let (name, nums) = named_numbers(spec, "expected NAME:ARGS (sphere:R, ellipsoid:A,B,C)")?;
        positive_sizes(spec, &nums)?;
        match (name, nums.as_slice()) {
            ("sphere", &[r]) => Ok(SolidShape::Sphere { r }),
            ("ellipsoid", &[a, b, c]) if a.max(b).max(c) <= MAX_AXIS_RATIO * a.min(b).min(c) => {
                Ok(SolidShape::Ellipsoid { a, b, c })
            }
            ("ellipsoid", &[_, _, _]) => Err(spec_error(
                spec,
                format!("the longest semi-axis may be at most {MAX_AXIS_RATIO} times the shortest"),
            )),
            ("sphere" | "ellipsoid", v) => Err(spec_error(spec, format!("wrong number of values ({})", v.len()))),
            _ => Err(spec_error(spec, format!("unknown solid '{name}' (sphere:R, ellipsoid:A,B,C)"))),
        }
    }

    /// `n` contacts on the surface with the volume centroid (the coordinate origin), for
    /// 4 ≤ n ≤ [`domain::MAX_CONTACTS`] and a finer lattice of at most [`MAX_LATTICE`] points.
    pub fn sample_set(&self, n: usize) -> Result<SolidSet> {
        if !(4..=domain::MAX_CONTACTS).contains(&n) {
            return Err(Error::param(
                "--samples",
                format!("{n} (a solid takes 4..={} contacts)", domain::MAX_CONTACTS),
            ));
        }
        if let SolidShape::Ellipsoid { .. } = self {
            if self.lattice_points(n) > MAX_LATTICE {
                return Err(Error::param(
                    "--samples",
                    format!(
                        "{n} contacts on this ellipsoid need a lattice of {} points (at most {MAX_LATTICE}): fewer \
                         samples or a rounder ellipsoid",
                        self.lattice_points(n)
                    ),
                ));
            }
        }
        Ok(SolidSet { contacts: self.sample(n), centroid: Some(Vec3::zeros()) })
    }

    /// Points of the finer lattice an ellipsoid's `n` contacts are picked from.
    fn lattice_points(&self, n: usize) -> u64 {
        match *self {
            SolidShape::Sphere { .. } => n as u64,
            SolidShape::Ellipsoid { a, b, c } => {
                let ratio = (a.max(b).max(c) / a.min(b).min(c)).ceil() as u64;
                n as u64 * OVERSAMPLE as u64 * ratio
            }
        }
    }

    /// `n` contacts on the surface, in lattice order (from +z to −z).
    pub fn sample(&self, n: usize) -> Vec<SolidContact> {
        match *self {
            SolidShape::Sphere { r } => {
                (0..n).map(|i| lattice(i, n)).map(|u| SolidContact { p: u * r, normal: u, reachable: true }).collect()
            }
            SolidShape::Ellipsoid { a, b, c } => {
                let fine = self.lattice_points(n) as usize;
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
        }
    }
}

/// Point `i` of the `n`-point Fibonacci lattice on the unit sphere.
fn lattice(i: usize, n: usize) -> Vec3 {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let z = 1.0 - (2 * i + 1) as f64 / n as f64;
    let s = (1.0 - z * z).max(0.0).sqrt();
    let phi = golden * i as f64;
    Vec3::new(s * phi.cos(), s * phi.sin(), z)
}
