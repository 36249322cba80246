//! The dimension-generic cone and hull fits (NNLS) against the planar subset enumeration and
//! against an independent LP solver (microlp) in six dimensions, degenerate inputs included;
//! the friction pyramids of SPEC §5.

use gaitmap::model::convex::{
    around_origin_from, cone_fit, hull_fit, simplex_holds_origin, Around, ConeFit, INTERIOR_MARGIN, ZERO_RESIDUAL,
};
use gaitmap::model::geometry::{cone_distance, hull_distance};
use gaitmap::model::pyramid::pyramid_edges;
use microlp::{ComparisonOp, OptimizationDirection};
use nalgebra::SVector;

type V3 = SVector<f64, 3>;
type V6 = SVector<f64, 6>;

fn unit<const W: usize>(rng: &mut fastrand::Rng) -> SVector<f64, W> {
    loop {
        let v = SVector::<f64, W>::from_fn(|_, _| rng.f64() * 2.0 - 1.0);
        if v.norm() > 0.1 {
            return v.normalize();
        }
    }
}

/// Is there α ≥ 0 (with Σα = 1 if `hull`) such that Σ α_j g_j = q? Shares no code with the fit.
fn lp<const W: usize>(gens: &[SVector<f64, W>], q: &SVector<f64, W>, hull: bool) -> bool {
    let mut lp = microlp::Problem::new(OptimizationDirection::Minimize);
    let vars: Vec<_> = gens.iter().map(|_| lp.add_var(0.0, (0.0, f64::INFINITY))).collect();
    for r in 0..W {
        let row: Vec<_> = vars.iter().zip(gens).map(|(v, g)| (*v, g[r])).collect();
        lp.add_constraint(&row, ComparisonOp::Eq, q[r]);
    }
    if hull {
        let row: Vec<_> = vars.iter().map(|v| (*v, 1.0)).collect();
        lp.add_constraint(&row, ComparisonOp::Eq, 1.0);
    }
    lp.solve().is_ok()
}

/// Every fit's own claims hold: α ≥ 0, the residual is q − Σ α g, and the KKT certificate.
fn check<const W: usize>(fit: &ConeFit<W>, gens: &[SVector<f64, W>], q: &SVector<f64, W>, case: &str) {
    assert!(fit.certified, "{case}: the fit is not certified: {fit:?}");
    assert!(fit.alpha.iter().all(|&a| a >= 0.0), "{case}: negative α");
    let r = gens.iter().zip(&fit.alpha).fold(*q, |r, (g, &a)| r - g * a);
    assert!((r - fit.residual).norm() <= 1e-12, "{case}: the residual does not match α");
}

#[test]
fn cone_fits_equal_the_planar_enumeration() {
    let mut rng = fastrand::Rng::with_seed(7);
    for case in 0..4000 {
        let gens: Vec<V3> = (0..rng.usize(1..=8)).map(|_| unit(&mut rng)).collect();
        let q: V3 = unit(&mut rng);
        let fit = cone_fit(&gens, &q);
        check(&fit, &gens, &q, &format!("case {case}"));
        let exact = cone_distance(&gens, &q);
        assert!((fit.distance - exact).abs() <= 1e-9, "case {case}: NNLS {} against {exact}", fit.distance);
    }
}

#[test]
fn hull_fits_decide_like_the_planar_enumeration() {
    let mut rng = fastrand::Rng::with_seed(11);
    let (mut inside, mut outside) = (0, 0);
    for case in 0..4000 {
        let points: Vec<V3> = (0..rng.usize(1..=8)).map(|_| unit(&mut rng)).collect();
        let fit: ConeFit<4> = hull_fit(&points);
        let exact = hull_distance(&points, &V3::zeros());
        if exact > 1e-6 {
            assert!(fit.distance > 1e-9, "case {case}: the origin is {exact} outside, the fit says in");
            outside += 1;
        } else if exact <= 1e-12 {
            assert!(fit.distance <= 1e-9, "case {case}: the origin is inside, the fit is {} off", fit.distance);
            inside += 1;
        }
        assert!(fit.certified, "case {case}: not certified");
    }
    assert!(inside > 400 && outside > 400, "too few of either kind: {inside} in, {outside} out");
}

/// Random six-dimensional cones of 6 to 32 generators (k ≤ 4 fingers, m ≤ 8 edges), targets
/// inside (positive combinations) and anywhere; degenerate families besides.
#[test]
fn cone_and_hull_fits_agree_with_an_lp_in_six_dimensions() {
    let mut rng = fastrand::Rng::with_seed(3);
    let (mut members, mut others, mut near) = (0, 0, 0);
    for case in 0..3000 {
        let n = rng.usize(6..=32);
        let mut gens: Vec<V6> = (0..n).map(|_| unit(&mut rng)).collect();
        match case % 5 {
            // Repeated generators.
            1 => {
                for j in 0..n / 2 {
                    gens[n - 1 - j] = gens[j];
                }
            }
            // Generators in a three-dimensional subspace.
            2 => gens.iter_mut().for_each(|g| {
                g[3] = 0.0;
                g[4] = 0.0;
                g[5] = 0.0;
                *g = g.normalize();
            }),
            // Antipodal pairs: the cone holds whole lines.
            3 => {
                for j in 0..n / 2 {
                    gens[n - 1 - j] = -gens[j];
                }
            }
            _ => {}
        }
        let hull = case % 7 == 0;
        let q: V6 = if rng.bool() {
            gens.iter().map(|g| g * rng.f64()).sum::<V6>() / if hull { 1.0 } else { n as f64 }
        } else {
            unit(&mut rng)
        };
        let (distance, label) = if hull {
            let shifted: Vec<V6> = gens.iter().map(|g| g - q).collect();
            let fit: ConeFit<7> = hull_fit(&shifted);
            assert!(fit.certified, "case {case}: hull fit not certified");
            (fit.distance, "hull")
        } else {
            let fit = cone_fit(&gens, &q);
            check(&fit, &gens, &q, &format!("case {case}"));
            (fit.distance, "cone")
        };
        // Targets within rounding of the boundary are left to neither side.
        if distance > 1e-9 && distance < 1e-6 {
            near += 1;
            continue;
        }
        let feasible = lp(&gens, &q, hull);
        assert_eq!(distance <= 1e-9, feasible, "case {case} ({label}, n = {n}): distance {distance}, LP {feasible}");
        if feasible {
            members += 1;
        } else {
            others += 1;
        }
    }
    assert!(members > 500 && others > 500, "too few of either kind: {members} in, {others} out");
    assert!(near < 30, "{near} targets lay within rounding of a boundary");
}

/// Thin wedges: a target just inside the face between two generators a small angle apart. A
/// fit that stops on a small gradient g·r instead of a small cosine would stop at the first
/// generator, about 5·10⁻⁹ away.
#[test]
fn targets_inside_thin_wedges_are_found_inside() {
    let mut rng = fastrand::Rng::with_seed(9);
    for case in 0..2000 {
        let a: V6 = unit(&mut rng);
        let side: V6 = (unit::<6>(&mut rng) - a * a.dot(&unit(&mut rng))).normalize();
        let side = (side - a * a.dot(&side)).normalize();
        let theta = 10f64.powf(-4.0 + 2.0 * rng.f64());
        let b = a * theta.cos() + side * theta.sin();
        let q = (a + b * 10f64.powf(-8.0 + 3.0 * rng.f64())).normalize();
        let fit = cone_fit(&[a, b], &q);
        assert!(fit.certified && fit.distance <= ZERO_RESIDUAL, "case {case}: θ = {theta}: {fit:?}");
    }
    // The planar instance, against the enumeration.
    let (g1, g2) = (V3::new(1.0, 0.0, 0.0), V3::new(0.01f64.cos(), 0.01f64.sin(), 0.0));
    let q = (g1 + g2 * 5e-7).normalize();
    let fit = cone_fit(&[g1, g2], &q);
    assert!(fit.certified && fit.distance <= ZERO_RESIDUAL && cone_distance(&[g1, g2], &q) <= 1e-12, "{fit:?}");
}

/// A target reached only through generators that nearly cancel (coefficients ~10⁸) is not
/// certified: its recomputed residual would round by about the margin of the CPU backend's
/// separation certificates. A plain fit of the same target is.
#[test]
fn fits_whose_generators_cancel_are_not_certified() {
    let (a, b) = (V3::new(1.0, 0.0, 0.0), V3::new(-1.0, 1e-8, 0.0).normalize());
    let fit = cone_fit(&[a, b], &V3::new(0.0, 1.0, 0.0));
    assert!(fit.distance < 1e-6 && !fit.certified, "{fit:?}");
    let plain = cone_fit(&[a, V3::new(0.0, 1.0, 0.0)], &V3::new(0.0, 1.0, 0.0));
    assert!(plain.certified && plain.distance <= ZERO_RESIDUAL, "{plain:?}");
}

#[test]
fn non_finite_inputs_are_not_certified() {
    let g = V6::from_fn(|r, _| r as f64);
    for bad in [f64::NAN, f64::INFINITY, 1e300] {
        let mut h = g;
        h[2] = bad;
        let fit = cone_fit(&[g.normalize(), h * 1e300], &g.normalize());
        assert!(!fit.certified && fit.distance.is_nan(), "{bad}: {fit:?}");
    }
}

#[test]
fn the_hull_of_an_antipodal_pair_holds_the_origin_and_a_lone_point_does_not() {
    let g: V6 = V6::from_fn(|r, _| (r + 1) as f64).normalize();
    let pair: ConeFit<7> = hull_fit(&[g, -g]);
    assert!(pair.certified && pair.distance <= 1e-12, "{pair:?}");
    assert!((pair.alpha[0] - pair.alpha[1]).abs() <= 1e-12);
    let lone: ConeFit<7> = hull_fit(&[g]);
    assert!(lone.certified && lone.distance > 0.5, "{lone:?}");
    // The empty cone is its apex.
    let empty = cone_fit::<6>(&[], &g);
    assert!(empty.certified && (empty.distance - 1.0).abs() <= 1e-15);
}

#[test]
fn pyramid_edges_lie_on_the_cone_and_nest() {
    let mut rng = fastrand::Rng::with_seed(5);
    for case in 0..2000 {
        // Normals near the basis switch (|ν_x| = 0.9) included.
        let nu: SVector<f64, 3> = if case % 4 == 0 {
            let x = if rng.bool() { 0.9 } else { -0.9 } + (rng.f64() - 0.5) * 1e-9;
            let t = rng.f64() * std::f64::consts::TAU;
            let s = (1.0 - x * x).sqrt();
            SVector::<f64, 3>::new(x, s * t.cos(), s * t.sin())
        } else {
            unit(&mut rng)
        };
        let mu = rng.f64() * 2.0;
        let m = rng.usize(3..=16);
        let edges = pyramid_edges(&nu, mu, m);
        assert_eq!(edges.len(), m);
        for e in &edges {
            // n·e = 1 and the tangential part has length µ: on the circular cone.
            assert!((e.dot(&-nu) - 1.0).abs() <= 1e-12, "case {case}: n·e = {}", e.dot(&-nu));
            assert!(((e + nu).norm() - mu).abs() <= 1e-12, "case {case}: off the cone");
        }
        // Distinct directions, evenly spread: neighbouring edges all at the same distance.
        let gap = (edges[1 % m] - edges[0]).norm();
        assert!(edges.iter().zip(edges.iter().cycle().skip(1)).all(|(a, b)| ((a - b).norm() - gap).abs() <= 1e-12));
        let double = pyramid_edges(&nu, mu, 2 * m);
        assert!(
            (0..m).all(|j| edges[j] == double[2 * j]),
            "case {case}: the 2m-edge pyramid does not hold the m-edge one"
        );
    }
    // The fixed basis: ν = −e_z gives n = e_z, u = e_x, v = e_y.
    let e = pyramid_edges(&SVector::<f64, 3>::new(0.0, 0.0, -1.0), 0.5, 4);
    assert_eq!(e[0], SVector::<f64, 3>::new(0.5, 0.0, 1.0));
    assert!((e[1] - SVector::<f64, 3>::new(0.0, 0.5, 1.0)).norm() <= 1e-16);
}

/// The interior certificate from a cold start: the simplex the small fit proposes, checked.
fn origin_deep_inside(points: &[V6]) -> bool {
    matches!(around_origin_from(points, &[]), Around::Simplex(s) if simplex_holds_origin(points, &s))
}

/// The interior certificate says "deep inside" only where the origin is in the hull (an LP
/// agrees) and every direction has a point at least the margin beyond it; it finds most random
/// clouds that surround the origin, and never a cloud with the origin on its boundary or a flat
/// one.
#[test]
fn the_interior_certificate_is_sound_and_finds_surrounded_origins() {
    let mut rng = fastrand::Rng::with_seed(77);
    let mut found = 0;
    let rounds = 300;
    for round in 0..rounds {
        let n = 14 + round % 30;
        let points: Vec<V6> = (0..n).map(|_| unit::<6>(&mut rng)).collect();
        let surrounds = lp(&points, &V6::zeros(), true);
        if origin_deep_inside(&points) {
            found += 1;
            assert!(surrounds, "round {round}: certified, but the LP finds the origin outside");
            for _ in 0..200 {
                let w = unit::<6>(&mut rng);
                let support = points.iter().map(|p| p.dot(&w)).fold(f64::NEG_INFINITY, f64::max);
                assert!(support >= INTERIOR_MARGIN, "round {round}: direction with support {support:e}");
            }
        }
    }
    assert!(found > rounds / 2, "only {found} of {rounds} clouds certified");
    // The origin on the boundary: a closed half-space's points, the boundary ones included.
    let mut half: Vec<V6> = (0..40).map(|_| unit::<6>(&mut rng)).map(|p| if p[0] < 0.0 { -p } else { p }).collect();
    half.extend((0..12).map(|_| {
        let mut p = unit::<6>(&mut rng);
        p[0] = 0.0;
        p.normalize()
    }));
    assert!(!origin_deep_inside(&half));
    // A flat cloud (no point leaves x₅ = 0), however it surrounds the origin within its plane.
    let flat: Vec<V6> = (0..40)
        .map(|_| {
            let mut p = unit::<6>(&mut rng);
            p[5] = 0.0;
            p.normalize()
        })
        .collect();
    assert!(!origin_deep_inside(&flat));
    assert!(!origin_deep_inside(&[]));
}

/// The small fit started from the face where the fit on part of the points stopped: where it
/// proposes a simplex the check holds only for surrounded origins, as from a cold start; it
/// finds about as many; and a start that is no face (out of range, repeated, too many points)
/// is the cold start.
#[test]
fn the_fit_started_from_a_face_proposes_as_well() {
    let mut rng = fastrand::Rng::with_seed(78);
    let (mut cold, mut warm) = (0, 0);
    for round in 0..300 {
        let n = 16 + round % 24;
        let points: Vec<V6> = (0..n).map(|_| unit::<6>(&mut rng)).collect();
        // The face of the points after the first eight, shifted past them.
        let face = match around_origin_from(&points[8..], &[]) {
            Around::Outside(_, face) => face,
            _ => Vec::new(),
        };
        let start: Vec<usize> = face.iter().map(|j| j + 8).collect();
        let holds = |a: Around| matches!(a, Around::Simplex(s) if simplex_holds_origin(&points, &s));
        let surrounds = lp(&points, &V6::zeros(), true);
        let from_face = around_origin_from(&points, &start);
        if holds(from_face) {
            warm += 1;
            assert!(surrounds, "round {round}: certified from the face, but the LP finds the origin outside");
        }
        cold += origin_deep_inside(&points) as usize;
        for bad in [vec![n], vec![0, 0], (0..8).collect::<Vec<_>>()] {
            assert_eq!(
                around_origin_from(&points, &bad),
                around_origin_from(&points, &[]),
                "round {round}: start {bad:?}"
            );
        }
    }
    assert!(warm * 10 >= cold * 9 && cold > 0, "from a face {warm}, cold {cold}");
}
