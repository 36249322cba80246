//! The spatial model (SPEC §5) against its oracles: two fingers on a sphere hold it exactly when
//! the chord lies in both friction pyramids; answers are monotone in µ and in the pyramid's edge
//! count, adhesion makes every feasible tuple a member, and without an external wrench the
//! torque reference does not matter. Three- and four-finger tuples agree with an LP built from
//! the raw contacts.

use gaitmap::model::solid::{SolidContact, SolidParams, SolidProblem, Vec3};
use gaitmap::model::AdhesionModel;
use microlp::{ComparisonOp, OptimizationDirection};

fn params(mu: f64, pull_off: f64, edges: usize) -> SolidParams {
    SolidParams { mu, pull_off, adhesion_model: AdhesionModel::Exact, wext: [0.0; 6], radius: 1.0, edges, torsion: 0.0 }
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

/// An ellipsoid-like spread: the sphere's contacts stretched by 1.5 along x and by `z` along z,
/// normals recomputed.
fn squashed(n: usize, z: f64) -> Vec<SolidContact> {
    sphere(n)
        .into_iter()
        .map(|c| {
            let p = Vec3::new(c.p.x * 1.5, c.p.y, c.p.z * z);
            SolidContact { p, normal: Vec3::new(p.x / 2.25, p.y, p.z / (z * z)).normalize(), reachable: true }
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

/// One LP variable per pyramid edge of `tuple`'s contacts, with its wrench (e, p × e / l).
fn pyramid_columns(
    lp: &mut microlp::Problem,
    contacts: &[SolidContact],
    tuple: &[u32],
    mu: f64,
    m: usize,
    l: f64,
) -> Vec<(microlp::Variable, [f64; 6])> {
    let mut cols = Vec::new();
    for &i in tuple {
        let c = &contacts[i as usize];
        let (n, u, v) = basis(&c.normal);
        for j in 0..m {
            let phi = std::f64::consts::TAU * j as f64 / m as f64;
            let e = n + (u * phi.cos() + v * phi.sin()) * mu;
            let t = c.p.cross(&e) / l;
            cols.push((lp.add_var(0.0, (0.0, f64::INFINITY)), [e.x, e.y, e.z, t.x, t.y, t.z]));
        }
    }
    cols
}

/// Is there a force in each pyramid, not all zero, with Σ forces = 0 and Σ torques = 0 about
/// the origin? Built from the raw contacts and the contract's basis, with no gaitmap code.
fn lp_holds(contacts: &[SolidContact], tuple: &[u32], mu: f64, m: usize) -> bool {
    let mut lp = microlp::Problem::new(OptimizationDirection::Minimize);
    let cols = pyramid_columns(&mut lp, contacts, tuple, mu, m, 10.0);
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
    agree_with_the_lp(&squashed(36, 0.7), 0.3, 6, 2);
}

/// Held-out contact sets from the samplers the LP test above did not see: the bundled peanut
/// mesh (with unreachable contacts at r = 3) and a box-like superquadric (flat faces).
#[test]
fn grasps_on_meshes_and_superquadrics_agree_with_an_lp() {
    use gaitmap::model::mesh::Mesh;
    use gaitmap::model::solid_shape::SolidShape;
    let peanut = Mesh::read(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/peanut.obj"))).unwrap();
    agree_with_the_lp(&peanut.sample(40, 3.0).unwrap().contacts, 0.5, 8, 3);
    let boxy = SolidShape::parse("superquadric:9,7,5,0.3,0.3").unwrap().sample(36, 1.0).unwrap();
    agree_with_the_lp(&boxy.contacts, 0.4, 4, 4);
}

/// Random feasible three- and four-finger tuples of `contacts` decided as the LP decides them
/// (no adhesion, so the torque reference does not matter), with members and non-members both.
fn agree_with_the_lp(contacts: &[SolidContact], mu: f64, m: usize, seed: u64) {
    let p = SolidProblem::new(contacts, params(mu, 0.0, m), Vec3::zeros());
    let n = contacts.len() as u32;
    let (mut members, mut checked) = (0, 0);
    let mut rng = fastrand::Rng::with_seed(seed);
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
        assert_eq!(member, lp_holds(contacts, &t, mu, m), "{t:?}");
        members += member as usize;
        checked += 1;
    }
    assert!(members > 50 && checked - members > 50, "{members} of {checked} members");
}

/// Is there a force in each pyramid of `tuple` with Σ (f, p × f / l) = b? Raw contacts only.
/// `None` when microlp claims a solution that does not meet the constraints (it does, rarely,
/// report "proven optimal" with a residual of order 1): the oracle's own answer is checked.
fn lp_reaches(contacts: &[SolidContact], tuple: &[u32], mu: f64, m: usize, b: &[f64; 6], l: f64) -> Option<bool> {
    let mut lp = microlp::Problem::new(OptimizationDirection::Minimize);
    let cols = pyramid_columns(&mut lp, contacts, tuple, mu, m, l);
    for (r, &target) in b.iter().enumerate() {
        let row: Vec<_> = cols.iter().map(|(x, w)| (*x, w[r])).collect();
        lp.add_constraint(&row, ComparisonOp::Eq, target);
    }
    let Ok(outcome) = lp.solve() else { return Some(false) };
    let solution = outcome.into_solution().ok()?;
    let met = (0..6).all(|r| {
        let sum: f64 = cols.iter().map(|(x, w)| solution.var_value(*x) * w[r]).sum();
        (sum - b[r]).abs() <= 1e-7
    });
    met.then_some(true)
}

/// With an external wrench and adhesion, under both adhesion models: M3 and D4 (three fingers
/// stay; two cannot resist a torque about the line through them, so D3 is empty here) against
/// LPs whose targets b_M, b_D are written out from SPEC §1.
#[test]
fn loaded_grasps_and_both_adhesion_models_agree_with_an_lp() {
    let contacts = sphere(24);
    let l = 10.0; // every contact is 10 from the origin
    let wext = [0.3, -0.2, 0.5, 0.4, 0.1, -0.3];
    let pull = |i: u32| {
        let c = &contacts[i as usize];
        let (f, t) = (-c.normal, c.p.cross(&-c.normal) / l);
        [f.x, f.y, f.z, t.x, t.y, t.z]
    };
    let n = contacts.len() as u32;
    let (mut members, mut removable, mut checked, mut unsure) = (0, 0, 0, 0);
    for model in [AdhesionModel::Exact, AdhesionModel::Eq7] {
        let (mu, f_po, m) = (0.5, 0.4, 6);
        let prm = SolidParams { mu, pull_off: f_po, adhesion_model: model, wext, radius: 1.0, edges: m, torsion: 0.0 };
        let p = SolidProblem::new(&contacts, prm, Vec3::zeros());
        let target = |pulling: &[u32]| {
            let mut b = [-wext[0], -wext[1], -wext[2], -wext[3] / l, -wext[4] / l, -wext[5] / l];
            for &i in pulling {
                let g = pull(i);
                (0..6).for_each(|r| b[r] += f_po * g[r]);
            }
            b
        };
        for k in (2..n).step_by(3) {
            for j in 1..k {
                for i in (0..j).step_by(2) {
                    let t = [i, j, k];
                    if !(p.compatible(i, j) && p.compatible(i, k) && p.compatible(j, k)) {
                        continue;
                    }
                    let lifted = (k + 5) % n;
                    let pulling: Vec<u32> = match model {
                        AdhesionModel::Exact => vec![i, j, k, lifted],
                        AdhesionModel::Eq7 => vec![lifted],
                    };
                    let lp = |tuple: &[u32], b: &[f64; 6]| lp_reaches(&contacts, tuple, mu, m, b, l);
                    let (Some(member), Some(resists)) = (lp(&t, &target(&t)), lp(&t, &target(&pulling))) else {
                        unsure += 1;
                        continue;
                    };
                    assert_eq!(p.equilibrium(&t), member, "{model:?}: M3 {t:?}");
                    let apart = t.iter().all(|&x| p.compatible(x, lifted));
                    let expected = member && apart && resists;
                    assert_eq!(p.regrasp(&t, lifted), expected, "{model:?}: D4 {t:?}, {lifted}");
                    let (holds, resists) = (member && apart, expected);
                    members += holds as usize;
                    removable += resists as usize;
                    checked += 1;
                }
            }
        }
    }
    assert!(unsure * 20 < checked, "microlp's answer failed its own check {unsure} times in {checked}");
    assert!(members > 20 && checked - members > 20, "{members} of {checked} in M3");
    assert!(removable > 5 && members - removable > 5, "{removable} of {members} feasible members in D4");
}

#[test]
fn sampled_solids_lie_on_their_surfaces_spread_by_area() {
    use gaitmap::model::solid_shape::SolidShape;
    let sphere = SolidShape::parse("sphere:10").unwrap().sample(2000, 1.0).unwrap().contacts;
    assert_eq!(sphere.len(), 2000);
    for c in &sphere {
        assert!((c.p.norm() - 10.0).abs() <= 1e-12 && (c.normal - c.p / 10.0).norm() <= 1e-12 && c.reachable);
    }
    let (a, b, cz) = (30.0, 20.0, 8.0);
    let shape = SolidShape::parse("ellipsoid:30,20,8").unwrap();
    let points = shape.sample(3000, 1.0).unwrap().contacts;
    assert_eq!(points.len(), 3000);
    assert_eq!(points, shape.sample(3000, 1.0).unwrap().contacts, "sampling is deterministic");
    for c in &points {
        let level = (c.p.x / a).powi(2) + (c.p.y / b).powi(2) + (c.p.z / cz).powi(2);
        let normal = Vec3::new(c.p.x / (a * a), c.p.y / (b * b), c.p.z / (cz * cz)).normalize();
        assert!((level - 1.0).abs() <= 1e-12 && (c.normal - normal).norm() <= 1e-12);
    }
    let mut distinct: Vec<_> = points.iter().map(|c| [c.p.x.to_bits(), c.p.y.to_bits(), c.p.z.to_bits()]).collect();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), points.len(), "a point was picked twice");
    // The share of the area in each octant-like sector and in the flat belt |z| < C/2, by a fine
    // midpoint rule over (θ, φ) written here, against the sampled shares.
    let area = |inside: &dyn Fn(&Vec3) -> bool| {
        let (steps, mut part, mut all) = (800, 0.0, 0.0);
        for i in 0..steps {
            let theta = std::f64::consts::PI * (i as f64 + 0.5) / steps as f64;
            for j in 0..2 * steps {
                let phi = std::f64::consts::PI * (j as f64 + 0.5) / steps as f64;
                let u = Vec3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
                let w = theta.sin() * Vec3::new(u.x / a, u.y / b, u.z / cz).norm();
                all += w;
                if inside(&Vec3::new(u.x * a, u.y * b, u.z * cz)) {
                    part += w;
                }
            }
        }
        part / all
    };
    let regions: [&dyn Fn(&Vec3) -> bool; 3] =
        [&|p: &Vec3| p.z.abs() < cz / 2.0, &|p: &Vec3| p.x > 0.0 && p.y > 0.0, &|p: &Vec3| p.x.abs() > 0.8 * a];
    for (r, inside) in regions.iter().enumerate() {
        let sampled = points.iter().filter(|c| inside(&c.p)).count() as f64 / points.len() as f64;
        let exact = area(inside);
        assert!((sampled - exact).abs() <= 0.01, "region {r}: {sampled} of the samples against {exact} of the area");
    }
    for bad in
        ["sphere:-1", "sphere:x", "sphere:1,2", "ellipsoid:1,2", "ellipsoid:1,1,1e9", "cube:1", "sphere", "sphere:inf"]
    {
        assert!(SolidShape::parse(bad).is_err(), "{bad} parsed");
    }
}

/// Soft fingers: the torsion generators only add to the cones, so the maps grow with γ; they
/// let two fingers resist a torque about the line through them, so with adhesion D3 is no longer
/// empty; and dry three-finger grasps with torsion agree with an LP that writes the moment
/// ±γ·n about each normal out from the raw contacts.
#[test]
fn soft_fingers_add_torsion() {
    let contacts = squashed(40, 0.6);
    let with = |torsion: f64, pull_off: f64| {
        SolidProblem::new(&contacts, SolidParams { torsion, ..params(0.4, pull_off, 8) }, Vec3::zeros())
    };
    let (point, soft) = (with(0.0, 1.0), with(0.5, 1.0));
    let n = contacts.len() as u32;
    let (mut d3_point, mut d3_soft) = (0, 0);
    for i in 0..n {
        for j in i + 1..n {
            for rho in (0..n).filter(|&r| r != i && r != j) {
                d3_point += point.regrasp(&[i, j], rho) as usize;
                d3_soft += soft.regrasp(&[i, j], rho) as usize;
                assert!(!point.regrasp(&[i, j], rho) || soft.regrasp(&[i, j], rho));
            }
        }
    }
    assert_eq!(d3_point, 0, "point contacts cannot resist the twist about their line");
    assert!(d3_soft > 100, "soft fingers can: {d3_soft}");
    let (dry_point, dry_soft) = (with(0.0, 0.0), with(0.5, 0.0));
    let mut rng = fastrand::Rng::with_seed(7);
    let (mut grown, mut checked) = (0, 0);
    for _ in 0..600 {
        let mut t = [rng.u32(0..n), rng.u32(0..n), rng.u32(0..n)];
        t.sort_unstable();
        if t[0] == t[1] || t[1] == t[2] || !dry_soft.feasible(&t) {
            continue;
        }
        let (a, b) = (dry_point.equilibrium(&t), dry_soft.equilibrium(&t));
        assert!(!a || b, "{t:?}: torsion only adds");
        assert_eq!(b, lp_holds_soft(&contacts, &t, 0.4, 8, 0.5), "{t:?}");
        grown += (b && !a) as usize;
        checked += 1;
    }
    assert!(grown > 5 && checked > 300, "{grown} of {checked} grew");
}

/// [`lp_holds`] with soft fingers: each contact adds the moment τ_i·n_i/L with |τ_i| ≤ γ·f_n,i
/// (f_n,i = Σ_j α_ij, the edges' normal components being 1), as two non-negative variables: the
/// soft-finger set written from its definition, not from gaitmap's generators.
fn lp_holds_soft(contacts: &[SolidContact], tuple: &[u32], mu: f64, m: usize, gamma: f64) -> bool {
    let l = 10.0;
    let mut lp = microlp::Problem::new(OptimizationDirection::Minimize);
    let cols = pyramid_columns(&mut lp, contacts, tuple, mu, m, l);
    let mut rows: Vec<Vec<(microlp::Variable, f64)>> =
        (0..6).map(|r| cols.iter().map(|(x, w)| (*x, w[r])).collect()).collect();
    for (k, &i) in tuple.iter().enumerate() {
        let n = -contacts[i as usize].normal;
        let (plus, minus) = (lp.add_var(0.0, (0.0, f64::INFINITY)), lp.add_var(0.0, (0.0, f64::INFINITY)));
        for r in 0..3 {
            rows[3 + r].push((plus, n[r] / l));
            rows[3 + r].push((minus, -n[r] / l));
        }
        // τ₊ + τ₋ ≤ γ·f_n of this contact.
        let mut cap: Vec<_> = cols[k * m..(k + 1) * m].iter().map(|(x, _)| (*x, -gamma)).collect();
        cap.extend([(plus, 1.0), (minus, 1.0)]);
        lp.add_constraint(&cap, ComparisonOp::Le, 0.0);
    }
    for row in rows {
        lp.add_constraint(&row, ComparisonOp::Eq, 0.0);
    }
    let row: Vec<_> = cols.iter().map(|(x, _)| (*x, 1.0)).collect();
    lp.add_constraint(&row, ComparisonOp::Eq, 1.0);
    lp.solve().is_ok()
}

/// The two-contact certificate: the moment about the line through two contacts vanishes on all
/// of their edge wrenches (to rounding), wherever the torque reference lies and whatever µ.
#[test]
fn the_line_through_two_contacts_annihilates_their_wrenches() {
    let contacts = squashed(60, 0.7);
    for (mu, origin) in [(0.3, Vec3::zeros()), (1.7, Vec3::new(2.0, -1.0, 0.5))] {
        let p = SolidProblem::new(&contacts, params(mu, 0.0, 8), origin);
        for (i, j) in [(0u32, 1u32), (3, 40), (10, 59), (22, 23)] {
            let y = p.line_direction(i, j).expect("distinct contacts");
            assert!((y.norm() - 1.0).abs() < 1e-12);
            for g in p.records[i as usize].edges.iter().chain(&p.records[j as usize].edges) {
                assert!(g.dot(&y).abs() < 1e-14, "g·y = {:e} for ({i}, {j})", g.dot(&y));
            }
            // A third contact's wrenches do have a moment about the line.
            let k = (j + 7) % 60;
            assert!(p.records[k as usize].edges.iter().any(|g| g.dot(&y).abs() > 1e-3));
        }
        assert_eq!(p.line_direction(5, 5), None);
    }
}

/// Without load M_k is monotone in the fingers: a feasible triple with a pair in M₂ is in M₃,
/// as the LP (which knows nothing of pairs) agrees; and some triples hold without such a pair.
#[test]
fn a_grasp_holds_when_two_of_its_fingers_do() {
    let contacts = squashed(40, 0.7);
    let p = SolidProblem::new(&contacts, params(0.6, 0.0, 8), Vec3::zeros());
    let (mut by_pair, mut without) = (0, 0);
    for a in 0..40u32 {
        for b in a + 1..40 {
            for c in b + 1..40 {
                let t = [a, b, c];
                if !p.feasible(&t) {
                    continue;
                }
                let pair = [[a, b], [a, c], [b, c]].iter().any(|q| p.equilibrium(q));
                if pair {
                    by_pair += 1;
                    assert!(p.equilibrium(&t), "{t:?} has a holding pair");
                } else if p.equilibrium(&t) {
                    without += 1;
                }
            }
        }
    }
    assert!(by_pair > 100 && without > 100, "{by_pair} by a pair, {without} without");
    // The LP on a sample of the triples held by a pair.
    let mut checked = 0;
    for a in (0..40u32).step_by(3) {
        for b in a + 1..40 {
            let c = (b * 7 + a) % 40;
            let mut t = [a, b, c];
            t.sort();
            if t[0] == t[1] || t[1] == t[2] || !p.feasible(&t) || !p.equilibrium(&[t[0], t[1]]) {
                continue;
            }
            assert!(lp_holds(&contacts, &t, 0.6, 8), "{t:?}");
            checked += 1;
        }
    }
    assert!(checked > 5, "{checked} checked");
}

/// Three balanced forces strictly inside their pyramids certify "yes" without a fit
/// (`SolidProblem::balanced`): only where the reference's fit, certified, finds the origin in
/// the hull, and where the origin is 10⁻⁶ deep by an LP (no gaitmap code) in the directions
/// that matter: ± each eigenvector of Σ g gᵀ (the hull's thin directions) and the thinnest of
/// 400 random ones, every one of which has support ≥ 10⁻⁶. On spheres, ellipsoids, a box-like
/// superquadric and the peanut mesh, point and soft fingers, m = 4 to 12, it finds every member
/// of point contacts that no pair holds on these sets (at least half for soft fingers, where
/// some need torsion). On a great circle of a sphere the hull lies within about µ of a
/// two-dimensional subspace: it must say no for µ below 10⁻⁶, and says yes for large µ; it
/// says no for collinear contacts; four contacts hold where three of them do, and tuples of
/// other sizes never.
#[test]
fn balanced_forces_certify_only_deep_members() {
    let mut rng = fastrand::Rng::with_seed(91);
    for (set, (contacts, mu, m, torsion)) in five_sets().iter().enumerate() {
        let p = SolidProblem::new(contacts, SolidParams { torsion: *torsion, ..params(*mu, 0.0, *m) }, Vec3::zeros());
        let (mut certified, mut unpaired, mut alone) = (0, 0, 0);
        for t in feasible_triples(&p) {
            let paired = p.some_pair_held(&t);
            if !p.balanced(&t) {
                unpaired += (!paired && p.equilibrium(&t)) as usize;
                continue;
            }
            certified += 1;
            unpaired += !paired as usize;
            alone += !paired as usize;
            let case = format!("set {set}, {t:?}");
            if certified % 5 == 0 {
                let lp = if *torsion > 0.0 {
                    lp_holds_soft(contacts, &t, *mu, *m, *torsion)
                } else {
                    lp_holds(contacts, &t, *mu, *m)
                };
                assert!(lp, "{case}: balanced, but the LP finds no balance");
                assert_deep(&p, &t, &mut rng, &case);
            }
        }
        let least = if *torsion > 0.0 { unpaired / 2 } else { unpaired };
        assert!(alone >= least && unpaired > 50, "set {set}: {alone} certified of {unpaired} members no pair holds");
        assert!(certified > alone, "set {set}: members held by a pair are certified too");
    }
    let circle = great_circle();
    for mu in [0.0, 1e-9, 1e-7, 3e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 1e-3, 1e-2, 0.1, 0.5] {
        let p = SolidProblem::new(&circle, params(mu, 0.0, 8), Vec3::zeros());
        let held = p.balanced(&[0, 1, 2]);
        assert!(!held || mu >= 1e-6, "µ = {mu}: the hull is thinner than 10⁻⁶, but certified");
        assert!(held || mu < 0.1, "µ = {mu}: a great circle is held deep inside");
        if held {
            assert_deep(&p, &[0, 1, 2], &mut fastrand::Rng::with_seed(5), &format!("great circle, µ = {mu}"));
        }
    }
    let line = collinear();
    assert!(!SolidProblem::new(&line, params(2.0, 0.0, 8), Vec3::zeros()).balanced(&[0, 1, 2]));
    // Four contacts hold where three of them do (their hull holds the three's); two never.
    let p = SolidProblem::new(&sphere(24), params(0.5, 0.0, 8), Vec3::zeros());
    let mut rng = fastrand::Rng::with_seed(17);
    let mut held = 0;
    for _ in 0..300 {
        let mut t: Vec<u32> = rng.choose_multiple(0..24u32, 4);
        t.sort_unstable();
        let triples = (0..4).any(|skip| {
            let three: Vec<u32> = t.iter().enumerate().filter(|&(k, _)| k != skip).map(|(_, &i)| i).collect();
            p.balanced(&three)
        });
        assert_eq!(p.balanced(&t), triples, "{t:?}");
        if triples && held % 10 == 0 {
            assert_deep(&p, &t, &mut rng, &format!("{t:?}"));
        }
        held += triples as usize;
    }
    assert!(held > 30, "{held} of 300 four-finger tuples held by three balanced forces");
    assert!(!p.balanced(&[0, 11]) && !p.balanced(&[0]) && !p.balanced(&[0, 3, 6, 11, 17]) && !p.balanced(&[]));
}

/// Five sets of 40 contacts with µ, m and a torsion: a sphere, two ellipsoid-like spreads (one
/// of soft fingers), the bundled peanut mesh (unreachable contacts at r = 3) and a box-like
/// superquadric.
fn five_sets() -> Vec<(Vec<SolidContact>, f64, usize, f64)> {
    use gaitmap::model::mesh::Mesh;
    use gaitmap::model::solid_shape::SolidShape;
    let peanut = Mesh::read(std::path::Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/data/peanut.obj"))).unwrap();
    let boxy = SolidShape::parse("superquadric:9,7,5,0.3,0.3").unwrap().sample(40, 1.0).unwrap();
    vec![
        (sphere(40), 0.5, 8, 0.0),
        (squashed(40, 0.7), 0.3, 6, 0.0),
        (squashed(40, 0.6), 1.2, 4, 0.5),
        (peanut.sample(40, 3.0).unwrap().contacts, 0.5, 12, 0.0),
        (boxy.contacts, 0.4, 8, 0.0),
    ]
}

/// Every triple of `p`'s contacts that fingers can hold at once.
fn feasible_triples(p: &SolidProblem) -> impl Iterator<Item = [u32; 3]> + '_ {
    let n = p.records.len() as u32;
    (0..n).flat_map(move |a| (a + 1..n).flat_map(move |b| (b + 1..n).map(move |c| [a, b, c]))).filter(|t| p.feasible(t))
}

/// Three contacts 120° apart on a great circle of a sphere of radius 10, normals outward:
/// held for every µ, by forces towards the centre.
fn great_circle() -> Vec<SolidContact> {
    (0..3)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 3.0;
            let u = Vec3::new(a.cos(), a.sin(), 0.0);
            SolidContact { p: u * 10.0, normal: u, reachable: true }
        })
        .collect()
}

/// Three contacts on a line with one normal.
fn collinear() -> Vec<SolidContact> {
    [-1.0, 0.0, 1.0]
        .iter()
        .map(|&x| SolidContact { p: Vec3::new(x, 0.0, 0.0), normal: Vec3::new(0.0, 1.0, 0.0), reachable: true })
        .collect()
}

/// The origin lies 10⁻⁶ deep in the hull of `tuple`'s edge wrenches, as far as these can tell:
/// the reference's hull fit is certified at distance ≤ 10⁻⁹; the points ±10⁻⁶·e for each
/// eigenvector e of Σ g gᵀ, and 10⁻⁶·y for the thinnest of 400 random directions y, are in the
/// hull by an LP; and every one of those directions has support ≥ 10⁻⁶.
fn assert_deep(p: &SolidProblem, tuple: &[u32], rng: &mut fastrand::Rng, case: &str) {
    use gaitmap::model::convex::{hull_fit, ConeFit, INTERIOR_MARGIN};
    use gaitmap::model::solid::Wrench6;
    let gens: Vec<Wrench6> = tuple.iter().flat_map(|&i| p.records[i as usize].edges.iter().copied()).collect();
    let fit: ConeFit<7> = hull_fit(&gens);
    assert!(fit.certified && fit.distance <= 1e-9, "{case}: the fit says {fit:?}");
    let gram = gens.iter().fold(nalgebra::Matrix6::zeros(), |a, g| a + g * g.transpose());
    let eigen = gram.symmetric_eigen();
    let mut directions: Vec<Wrench6> = eigen.eigenvectors.column_iter().flat_map(|e| [e.into_owned(), -e]).collect();
    let support = |y: &Wrench6| gens.iter().map(|g| g.dot(y)).fold(f64::MIN, f64::max);
    let thinnest = (0..400)
        .map(|_| Wrench6::from_fn(|_, _| rng.f64() * 2.0 - 1.0).normalize())
        .inspect(|y| assert!(support(y) >= INTERIOR_MARGIN, "{case}: support {:e}", support(y)))
        .min_by(|a, b| support(a).total_cmp(&support(b)))
        .unwrap();
    directions.push(thinnest);
    for y in &directions {
        assert!(in_hull(&gens, &(y * INTERIOR_MARGIN)), "{case}: not 10⁻⁶ deep along {y:?}");
    }
}

/// Is `q` in the convex hull of `gens`? An LP with no gaitmap code.
fn in_hull(gens: &[gaitmap::model::solid::Wrench6], q: &gaitmap::model::solid::Wrench6) -> bool {
    let mut lp = microlp::Problem::new(OptimizationDirection::Minimize);
    let vars: Vec<_> = gens.iter().map(|_| lp.add_var(0.0, (0.0, f64::INFINITY))).collect();
    for r in 0..6 {
        let row: Vec<_> = vars.iter().zip(gens).map(|(v, g)| (*v, g[r])).collect();
        lp.add_constraint(&row, ComparisonOp::Eq, q[r]);
    }
    let row: Vec<_> = vars.iter().map(|v| (*v, 1.0)).collect();
    lp.add_constraint(&row, ComparisonOp::Eq, 1.0);
    lp.solve().is_ok()
}

/// Directions lifted from the contacts' plane are certificates of "no": wherever one is found
/// it separates every edge wrench by the margin (checked here on wrenches rebuilt from the raw
/// contacts), the reference says "no" and an LP finds no balance. It finds one for nearly every
/// feasible point-contact non-member, so a construction that lifts badly fails this; never for
/// soft fingers (whose edge wrenches carry moments no force in the plane gives), other tuple sizes, collinear contacts
/// or a great circle, whose contacts are held for every µ. The five sets are taken as point
/// contacts here (the soft one's torsion dropped).
#[test]
fn lifted_directions_separate_only_non_members() {
    for (set, (contacts, mu, m, _)) in five_sets().iter().enumerate() {
        let p = SolidProblem::new(contacts, params(*mu, 0.0, *m), Vec3::zeros());
        let (mut lifted, mut outside) = (0, 0);
        for t in feasible_triples(&p) {
            let (found, held) = (p.lifted_separation(&t), p.equilibrium(&t));
            outside += !held as usize;
            let Some(y) = found else { continue };
            lifted += 1;
            let case = format!("set {set}, {t:?}");
            assert!(!held, "{case}: lifted, but the reference holds it");
            for &i in &t {
                let q = &contacts[i as usize];
                let (nrm, u, v) = basis(&q.normal);
                for j in 0..*m {
                    let phi = std::f64::consts::TAU * j as f64 / *m as f64;
                    let e = nrm + (u * phi.cos() + v * phi.sin()) * *mu;
                    let torque = q.p.cross(&e) / p.torque_scale;
                    let g = gaitmap::model::solid::Wrench6::from_column_slice(&[
                        e.x, e.y, e.z, torque.x, torque.y, torque.z,
                    ]);
                    assert!(g.normalize().dot(&y) <= -0.99e-6, "{case}: edge {j} of {i} is not separated");
                }
            }
            if lifted % 7 == 0 {
                assert!(!lp_holds(contacts, &t, *mu, *m), "{case}: lifted, but the LP finds a balance");
            }
        }
        assert!(lifted * 100 >= outside * 99 && outside > 500, "set {set}: lifted {lifted} of {outside} non-members");
    }
    let circle = great_circle();
    for mu in [0.0, 1e-9, 1e-6, 1e-3, 0.5] {
        let p = SolidProblem::new(&circle, params(mu, 0.0, 8), Vec3::zeros());
        assert!(p.lifted_separation(&[0, 1, 2]).is_none(), "µ = {mu}: a great circle is held");
    }
    let line = collinear();
    assert!(SolidProblem::new(&line, params(0.5, 0.0, 8), Vec3::zeros()).lifted_separation(&[0, 1, 2]).is_none());
    let p = SolidProblem::new(&sphere(24), params(0.5, 0.0, 8), Vec3::zeros());
    assert!(p.lifted_separation(&[0, 1]).is_none() && p.lifted_separation(&[0, 1, 2, 3]).is_none());
    let soft = SolidProblem::new(&sphere(24), SolidParams { torsion: 0.5, ..params(0.5, 0.0, 8) }, Vec3::zeros());
    assert!(soft.lifted_separation(&[0, 5, 11]).is_none());
}
