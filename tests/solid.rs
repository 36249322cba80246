//! The spatial model (SPEC §5) against its oracles: two fingers on a sphere hold it exactly when
//! the chord lies in both friction pyramids; answers are monotone in µ and in the pyramid's edge
//! count, adhesion makes every feasible tuple a member, and without an external wrench the
//! torque reference does not matter. Three- and four-finger tuples agree with an LP built from
//! the raw contacts.

use gaitmap::model::solid::{SolidContact, SolidParams, SolidProblem, Vec3};
use gaitmap::model::AdhesionModel;
use microlp::{ComparisonOp, OptimizationDirection};

fn params(mu: f64, pull_off: f64, edges: usize) -> SolidParams {
    SolidParams { mu, pull_off, adhesion_model: AdhesionModel::Exact, wext: [0.0; 6], radius: 1.0, edges }
}

/// N contacts on a sphere of radius 10 at the origin, spread by the golden angle.
fn sphere(n: usize) -> Vec<SolidContact> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let s = (1.0 - z * z).sqrt();
            let u = Vec3::new(s * (golden * i as f64).cos(), s * (golden * i as f64).sin(), z);
            SolidContact { p: u * 10.0, normal: u, reachable: true }
        })
        .collect()
}

/// The contract's tangent basis (u, v) of a contact, written out again.
fn basis(nu: &Vec3) -> (Vec3, Vec3, Vec3) {
    let n = -nu;
    let a = if nu.x.abs() < 0.9 { Vec3::x() } else { Vec3::y() };
    let u = (a - n * a.dot(&n)).normalize();
    (n, u, n.cross(&u))
}

/// Margin by which direction d lies inside the m-edge pyramid of µ at normal ν (negative:
/// outside): the regular m-gon of circumradius µ against d's trace on the plane n·x = 1.
fn pyramid_margin(d: &Vec3, nu: &Vec3, mu: f64, m: usize) -> f64 {
    let (n, u, v) = basis(nu);
    let h = d.dot(&n);
    if h <= 0.0 {
        return -1.0;
    }
    let (x, y) = (d.dot(&u) / h, d.dot(&v) / h);
    (0..m)
        .map(|j| {
            let t = std::f64::consts::PI * (2 * j + 1) as f64 / m as f64;
            mu * (std::f64::consts::PI / m as f64).cos() - (x * t.cos() + y * t.sin())
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn two_fingers_hold_a_sphere_iff_the_chord_lies_in_both_pyramids() {
    let contacts = sphere(160);
    let (mut held, mut not, mut near) = (0, 0, 0);
    for (mu, m) in [(0.3, 8), (0.6, 4), (1.0, 16), (0.15, 6)] {
        let p = SolidProblem::new(&contacts, params(mu, 0.0, m), Vec3::zeros());
        for j in 1..contacts.len() as u32 {
            for i in 0..j {
                let (a, b) = (&contacts[i as usize], &contacts[j as usize]);
                if !p.compatible(i, j) {
                    assert!(!p.equilibrium(&[i, j]));
                    continue;
                }
                let d = (b.p - a.p).normalize();
                let margin = pyramid_margin(&d, &a.normal, mu, m).min(pyramid_margin(&-d, &b.normal, mu, m));
                if margin.abs() < 1e-6 {
                    near += 1;
                    continue;
                }
                assert_eq!(p.equilibrium(&[i, j]), margin > 0.0, "µ = {mu}, m = {m}, pair {i},{j}: margin {margin}");
                if margin > 0.0 {
                    held += 1;
                } else {
                    not += 1;
                }
            }
        }
    }
    assert!(held > 1000 && not > 1000 && near < 50, "{held} held, {not} not, {near} on a boundary");
}

#[test]
fn maps_grow_with_mu_and_with_the_edges_and_adhesion_holds_every_feasible_tuple() {
    let contacts = sphere(40);
    let n = contacts.len() as u32;
    let triples: Vec<[u32; 3]> =
        (2..n).flat_map(|k| (1..k).flat_map(move |j| (0..j).map(move |i| [i, j, k]))).step_by(7).collect();
    let build = |mu, f, m| SolidProblem::new(&contacts, params(mu, f, m), Vec3::zeros());
    let (low, high, coarse, fine) = (build(0.2, 0.0, 8), build(0.4, 0.0, 8), build(0.3, 0.0, 4), build(0.3, 0.0, 8));
    let sticky = build(0.2, 1.5, 8);
    let (mut grown, mut members) = (0, 0);
    for t in &triples {
        let (a, b) = (low.equilibrium(t), high.equilibrium(t));
        assert!(!a || b, "{t:?} in M3 at µ = 0.2 but not at 0.4");
        grown += (b && !a) as usize;
        assert!(!coarse.equilibrium(t) || fine.equilibrium(t), "{t:?}: M3(4 edges) ⊄ M3(8 edges)");
        let feasible = (0..3).all(|x| (x + 1..3).all(|y| sticky.compatible(t[x], t[y])));
        assert_eq!(sticky.equilibrium(t), feasible, "{t:?}: with adhesion every feasible tuple holds");
        members += a as usize;
    }
    assert!(grown > 10 && members > 10, "the comparison is empty: {members} members, {grown} grown");
}

#[test]
fn without_an_external_wrench_the_torque_reference_does_not_matter() {
    let contacts = sphere(30);
    let n = contacts.len() as u32;
    for (mu, f) in [(0.3, 0.0), (0.3, 1.0)] {
        let here = SolidProblem::new(&contacts, params(mu, f, 8), Vec3::zeros());
        let there = SolidProblem::new(&contacts, params(mu, f, 8), Vec3::new(3.0, -2.0, 7.0));
        for k in 2..n {
            for j in 1..k {
                for i in 0..j {
                    assert_eq!(here.equilibrium(&[i, j, k]), there.equilibrium(&[i, j, k]), "{i},{j},{k}");
                    assert_eq!(here.regrasp(&[i, j], k), there.regrasp(&[i, j], k), "({i},{j}), {k}");
                }
            }
        }
    }
}

/// Is there a force in each pyramid, not all zero, with Σ forces = 0 and Σ torques = 0 about
/// the origin? Built from the raw contacts and the contract's basis, with no gaitmap code.
fn lp_holds(contacts: &[SolidContact], tuple: &[u32], mu: f64, m: usize) -> bool {
    let mut lp = microlp::Problem::new(OptimizationDirection::Minimize);
    let mut cols = Vec::new();
    for &i in tuple {
        let c = &contacts[i as usize];
        let (n, u, v) = basis(&c.normal);
        for j in 0..m {
            let phi = std::f64::consts::TAU * j as f64 / m as f64;
            let e = n + (u * phi.cos() + v * phi.sin()) * mu;
            let t = c.p.cross(&e);
            cols.push((lp.add_var(0.0, (0.0, f64::INFINITY)), [e.x, e.y, e.z, t.x / 10.0, t.y / 10.0, t.z / 10.0]));
        }
    }
    for r in 0..6 {
        let row: Vec<_> = cols.iter().map(|(x, w)| (*x, w[r])).collect();
        lp.add_constraint(&row, ComparisonOp::Eq, 0.0);
    }
    let row: Vec<_> = cols.iter().map(|(x, _)| (*x, 1.0)).collect();
    lp.add_constraint(&row, ComparisonOp::Eq, 1.0);
    lp.solve().is_ok()
}

#[test]
fn three_and_four_finger_grasps_agree_with_an_lp() {
    // An ellipsoid-like spread: the sphere's contacts squashed, normals recomputed.
    let contacts: Vec<SolidContact> = sphere(36)
        .into_iter()
        .map(|c| {
            let p = Vec3::new(c.p.x * 1.5, c.p.y, c.p.z * 0.7);
            let normal = Vec3::new(p.x / 2.25, p.y, p.z / 0.49).normalize();
            SolidContact { p, normal, reachable: true }
        })
        .collect();
    let p = SolidProblem::new(&contacts, params(0.3, 0.0, 6), Vec3::zeros());
    let n = contacts.len() as u32;
    let (mut members, mut checked) = (0, 0);
    let mut rng = fastrand::Rng::with_seed(2);
    for _ in 0..1500 {
        let k = rng.usize(3..=4);
        let mut t: Vec<u32> = Vec::new();
        while t.len() < k {
            let i = rng.u32(0..n);
            if !t.contains(&i) {
                t.push(i);
            }
        }
        t.sort_unstable();
        let feasible = (0..k).all(|a| (a + 1..k).all(|b| p.compatible(t[a], t[b])));
        if !feasible {
            assert!(!p.equilibrium(&t));
            continue;
        }
        let member = p.equilibrium(&t);
        assert_eq!(member, lp_holds(&contacts, &t, 0.3, 6), "{t:?}");
        members += member as usize;
        checked += 1;
    }
    assert!(members > 50 && checked - members > 50, "{members} of {checked} members");
}
