//! Object contours and uniform arc-length sampling (`gaitmap sample`).
//!
//! Analytic shapes are star-shaped polar curves r(φ), sampled counter-clockwise from φ = 0;
//! file shapes are closed polygons (CSV or SVG). Sample 0 sits at the shape's parameter 0.

use super::polyline::Polygon;
use super::reach::mark_reachable;
use super::{Contact, ContactSet, Vec2};
use crate::{Error, Result};
use std::f64::consts::TAU;
use std::path::Path;

/// A closed planar contour.
#[derive(Clone, Debug)]
pub enum Shape {
    /// `circle:R`.
    Circle(f64),
    /// `ellipse:A,B`, `superellipse:A,B,P` and `fourier:R,a1,b1,...`.
    Polar(Polar),
    /// A closed polygon from a CSV of `x,y` rows or an SVG path.
    Polygon(Polygon),
}

/// Star-shaped curves given by their radius r(φ) > 0.
#[derive(Clone, Debug)]
pub enum Polar {
    /// x²/A² + y²/B² = 1.
    Ellipse(f64, f64),
    /// |x/A|^P + |y/B|^P = 1, P ≥ 1.
    Superellipse(f64, f64, f64),
    /// r(φ) = R·(1 + Σ_j a_j cos jφ + b_j sin jφ).
    Fourier(f64, Vec<(f64, f64)>),
}

impl Polar {
    fn radius(&self, phi: f64) -> f64 {
        match self {
            Polar::Ellipse(a, b) => a * b / ((b * phi.cos()).powi(2) + (a * phi.sin()).powi(2)).sqrt(),
            Polar::Superellipse(a, b, p) => {
                ((phi.cos() / a).abs().powf(*p) + (phi.sin() / b).abs().powf(*p)).powf(-1.0 / p)
            }
            Polar::Fourier(r, coeffs) => {
                let h: f64 = coeffs
                    .iter()
                    .enumerate()
                    .map(|(j, (a, b))| {
                        let m = (j + 1) as f64 * phi;
                        a * m.cos() + b * m.sin()
                    })
                    .sum();
                r * (1.0 + h)
            }
        }
    }

    /// r, r', r'' at φ (five-point central differences; the curves are smooth).
    fn derivatives(&self, phi: f64) -> (f64, f64, f64) {
        let h = 1e-4;
        let f = |k: f64| self.radius(phi + k * h);
        let (m2, m1, z, p1, p2) = (f(-2.0), f(-1.0), f(0.0), f(1.0), f(2.0));
        let d1 = (m2 - 8.0 * m1 + 8.0 * p1 - p2) / (12.0 * h);
        let d2 = (-m2 + 16.0 * m1 - 30.0 * z + 16.0 * p1 - p2) / (12.0 * h * h);
        (z, d1, d2)
    }

    fn speed(&self, phi: f64) -> f64 {
        let (r, d1, _) = self.derivatives(phi);
        (r * r + d1 * d1).sqrt()
    }

    /// Position, outward normal and curvature at φ.
    fn frame(&self, phi: f64) -> (Vec2, Vec2, f64) {
        let (r, d1, d2) = self.derivatives(phi);
        let (c, s) = (phi.cos(), phi.sin());
        let radial = Vec2::new(c, s);
        let perp = Vec2::new(-s, c);
        let g1 = radial * d1 + perp * r;
        let g2 = radial * (d2 - r) + perp * (2.0 * d1);
        let speed = g1.norm();
        let t = g1 / speed;
        let kappa = (g1.x * g2.y - g1.y * g2.x) / speed.powi(3);
        (radial * r, Vec2::new(t.y, -t.x), kappa)
    }
}

/// Gauss–Legendre nodes and weights on [−1, 1], for arc-length integrals.
const GAUSS5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

fn arc(shape: &Polar, a: f64, b: f64) -> f64 {
    let (m, h) = ((a + b) / 2.0, (b - a) / 2.0);
    GAUSS5.iter().map(|(x, w)| w * shape.speed(m + h * x)).sum::<f64>() * h
}

impl Shape {
    /// Parse a shape spec: `circle:R`, `ellipse:A,B`, `superellipse:A,B,P`,
    /// `fourier:R,a1,b1,...`, `polygon:FILE.csv`, `svg:FILE.svg`, or a path ending in
    /// `.csv` / `.svg`.
    pub fn parse(spec: &str) -> Result<Shape> {
        let bad = |msg: String| spec_error(spec, msg);
        match Shape::file_of(spec) {
            Some((path, true)) => return Ok(Shape::Polygon(Polygon::from_svg(path)?)),
            Some((path, false)) => return Ok(Shape::Polygon(Polygon::from_csv(path)?)),
            None => {}
        }
        let (name, nums) = named_numbers(
            spec,
            "expected NAME:ARGS (circle, ellipse, superellipse, fourier) or a .csv/.svg file; solids: sphere:R, \
                 ellipsoid:A,B,C, superquadric:A,B,C,E1,E2 or a .obj/.stl mesh",
        )?;
        let positive = |v: &[f64]| positive_sizes(spec, v);
        let shape = match (name, nums.len()) {
            ("circle", 1) => {
                positive(&nums)?;
                Shape::Circle(nums[0])
            }
            ("ellipse", 2) => {
                positive(&nums)?;
                Shape::Polar(Polar::Ellipse(nums[0], nums[1]))
            }
            ("superellipse", 3) => {
                positive(&nums)?;
                if !(1.0..=100.0).contains(&nums[2]) {
                    return Err(bad("exponent P must be in [1, 100] (P < 1 has cusps with no normal; past 100 the \
                         corners overflow f64, and P = 100 is already a rounded rectangle)"
                        .into()));
                }
                Shape::Polar(Polar::Superellipse(nums[0], nums[1], nums[2]))
            }
            ("fourier", m) if m >= 1 && m % 2 == 1 => {
                positive(&nums[..1])?;
                let coeffs = nums[1..].chunks(2).map(|c| (c[0], c[1])).collect();
                let polar = Polar::Fourier(nums[0], coeffs);
                let min_r = (0..4096).map(|j| polar.radius(TAU * j as f64 / 4096.0)).fold(f64::INFINITY, f64::min);
                if min_r <= 0.0 {
                    return Err(bad("r(φ) must stay > 0 (the coefficients make the contour cross its centre)".into()));
                }
                Shape::Polar(polar)
            }
            ("circle" | "ellipse" | "superellipse" | "fourier", m) => {
                return Err(bad(format!("wrong number of values ({m})")))
            }
            _ => return Err(bad(format!("unknown shape '{name}'"))),
        };
        Ok(shape)
    }

    /// The polygon file a spec names, if any, and whether it is SVG (else CSV).
    pub fn file_of(spec: &str) -> Option<(&Path, bool)> {
        if let Some(path) = spec.strip_prefix("polygon:") {
            Some((Path::new(path), false))
        } else if let Some(path) = spec.strip_prefix("svg:") {
            Some((Path::new(path), true))
        } else if spec.ends_with(".csv") || spec.ends_with(".svg") {
            Some((Path::new(spec), spec.ends_with(".svg")))
        } else {
            None
        }
    }

    /// Sample `n` contacts uniformly in arc length, counter-clockwise from parameter 0, and
    /// mark which a finger disc of radius `radius` can reach.
    pub fn sample(&self, n: usize, radius: f64) -> Result<ContactSet> {
        if !(3..=super::domain::MAX_CONTACTS).contains(&n) {
            return Err(Error::param("--samples", format!("{n} (need 3..={})", super::domain::MAX_CONTACTS)));
        }
        super::domain::finite_positive("--radius", radius)?;
        let (contacts, perimeter, outline) = match self {
            Shape::Circle(r) => {
                let contacts = (0..n)
                    .map(|i| {
                        let phi = TAU * i as f64 / n as f64;
                        let nu = Vec2::new(phi.cos(), phi.sin());
                        Contact { s: r * phi, p: nu * *r, normal: nu, curvature: 1.0 / r, reachable: true }
                    })
                    .collect();
                let m = outline_points(n);
                let outline = (0..m)
                    .map(|j| Vec2::new((TAU * j as f64 / m as f64).cos(), (TAU * j as f64 / m as f64).sin()) * *r)
                    .collect();
                (contacts, TAU * r, outline)
            }
            Shape::Polar(polar) => sample_polar(polar, n),
            Shape::Polygon(poly) => {
                let (c, p) = poly.sample(n);
                (c, p, poly.vertices.clone())
            }
        };
        let mut set = ContactSet { contacts, perimeter };
        let (_, l) = super::domain::frame(&set).map_err(|m| Error::param("--shape", m))?;
        super::domain::check_radius(radius, l)?;
        mark_reachable(&mut set, &outline, radius);
        Ok(set)
    }
}

/// A `--shape` error about `spec`.
pub(crate) fn spec_error(spec: &str, msg: String) -> Error {
    Error::param("--shape", format!("'{}': {msg}", abbreviate(spec)))
}

/// Split a `NAME:V1,V2,…` shape spec into its name and finite numbers (`expected`: what to say
/// when there is no colon).
pub(crate) fn named_numbers<'a>(spec: &'a str, expected: &str) -> Result<(&'a str, Vec<f64>)> {
    let (name, args) = spec.split_once(':').ok_or_else(|| spec_error(spec, expected.into()))?;
    let nums: Vec<f64> = args
        .split(',')
        .map(|a| {
            a.trim().parse::<f64>().map_err(|_| spec_error(spec, format!("'{}' is not a number", abbreviate(a.trim()))))
        })
        .collect::<Result<_>>()?;
    if nums.iter().any(|v| !v.is_finite()) {
        return Err(spec_error(spec, "values must be finite".into()));
    }
    Ok((name, nums))
}

/// Sizes in a shape spec must be > 0.
pub(crate) fn positive_sizes(spec: &str, v: &[f64]) -> Result<()> {
    if v.iter().all(|&x| x > 0.0) {
        Ok(())
    } else {
        Err(spec_error(spec, "sizes must be > 0".into()))
    }
}

/// A spec as quoted in messages: at most 60 characters.
fn abbreviate(spec: &str) -> String {
    match spec.char_indices().nth(60) {
        Some((at, _)) => format!("{}… ({} characters)", &spec[..at], spec.chars().count()),
        None => spec.to_string(),
    }
}

/// Points of the fine outline used for arc length and reachability: 64 per sample, within
/// bounds that keep memory at a few hundred MB for the largest sets.
fn outline_points(n: usize) -> usize {
    (64 * n).clamp(16384, 1 << 24)
}

fn sample_polar(polar: &Polar, n: usize) -> (Vec<Contact>, f64, Vec<Vec2>) {
    let m = outline_points(n);
    let grid: Vec<f64> = (0..=m).map(|j| TAU * j as f64 / m as f64).collect();
    let mut cum = vec![0.0; m + 1];
    for j in 0..m {
        cum[j + 1] = cum[j] + arc(polar, grid[j], grid[j + 1]);
    }
    let perimeter = cum[m];
    let contacts = (0..n)
        .map(|i| {
            let s = perimeter * i as f64 / n as f64;
            let j = cum.partition_point(|&c| c <= s).saturating_sub(1).min(m - 1);
            let frac = (s - cum[j]) / (cum[j + 1] - cum[j]);
            let mut phi = grid[j] + frac * (grid[j + 1] - grid[j]);
            for _ in 0..4 {
                let err = cum[j] + arc(polar, grid[j], phi) - s;
                phi -= err / polar.speed(phi);
            }
            let (p, normal, curvature) = polar.frame(phi);
            Contact { s, p, normal, curvature, reachable: true }
        })
        .collect();
    let outline = grid[..m].iter().map(|&phi| polar.frame(phi).0).collect();
    (contacts, perimeter, outline)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipse_perimeter_and_normals() {
        let set = Shape::parse("ellipse:30,20").unwrap().sample(200, 1.0).unwrap();
        // Ramanujan's approximation is accurate to ~1e-9 here.
        let (a, b) = (30.0f64, 20.0f64);
        let h = ((a - b) / (a + b)).powi(2);
        let ram = std::f64::consts::PI * (a + b) * (1.0 + 3.0 * h / (10.0 + (4.0 - 3.0 * h).sqrt()));
        assert!((set.perimeter - ram).abs() < 1e-6, "{} vs {ram}", set.perimeter);
        let c = &set.contacts[0];
        assert!((c.p - Vec2::new(30.0, 0.0)).norm() < 1e-9);
        assert!((c.normal - Vec2::new(1.0, 0.0)).norm() < 1e-9);
        assert!((c.curvature - 30.0 / 400.0).abs() < 1e-6);
        // Uniform arc length: consecutive chord lengths are nearly equal.
        let d0 = (set.contacts[1].p - set.contacts[0].p).norm();
        let d1 = (set.contacts[50].p - set.contacts[49].p).norm();
        assert!((d0 - d1).abs() < 1e-3 * d0);
    }

    #[test]
    fn bad_specs_are_rejected() {
        for s in [
            "circle",
            "circle:-1",
            "circle:1,2",
            "blob:3",
            "fourier:10,0.5",
            "fourier:10,-1.5,0",
            "superellipse:1,1,0.5",
            "circle:nan",
        ] {
            assert!(Shape::parse(s).is_err(), "{s}");
        }
    }
}
