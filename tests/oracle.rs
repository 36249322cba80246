//! The reference backend against analytic results and an independent LP solver.

use crate::common::{all_maps, count, random_params, random_part, Oracle};
use gaitmap::backend::{walk_equilibrium, walk_regrasp};
use gaitmap::index::{bit, Binomials, MapId, MapKind};
use gaitmap::model::{shape::Shape, Params, Problem};
use std::f64::consts::PI;

/// SPEC §1: circle, no adhesion, k = 2: {i, j} ∈ M_2 iff |Δ − π| ≤ 2·atan(µ) and feasible.
#[test]
fn circle_two_finger_oracle() {
    for (n, mu, r) in
        [(72, 0.3, 7.0), (90, 0.05, 2.0), (64, 1.2, 5.0), (101, 0.0, 1.0), (64, 0.0, 3.0), (48, 0.5, 20.0)]
    {
        let radius = 50.0;
        let contacts = Shape::parse(&format!("circle:{radius}")).unwrap().sample(n, r).unwrap();
        let params = Params { mu, pull_off: 0.0, adhesion_model: Default::default(), wext: [0.0; 3], radius: r };
        let problem = Problem::new(&contacts, params);
        let maps = all_maps(&problem, 2);
        let b = Binomials::new(n);
        let mut expected = 0;
        walk_equilibrium(&b, 2, 0..MapId::m(2).bit_count(n).unwrap(), |bit_idx, t| {
            let delta = 2.0 * PI * (t[1] - t[0]) as f64 / n as f64;
            let chord = 2.0 * (radius + r) * (delta / 2.0).sin();
            let feasible = chord >= 2.0 * r * (1.0 - 1e-9);
            let want = feasible && (delta - PI).abs() <= 2.0 * mu.atan() + 1e-12;
            expected += want as u64;
            assert_eq!(bit(&maps[&MapId::m(2)], bit_idx), want, "n={n} mu={mu} {t:?}");
        });
        assert_eq!(count(&maps[&MapId::m(2)]), expected);
        assert_eq!(count(&maps[&MapId::m(1)]), 0, "without adhesion M_1 is empty");
    }
}

/// Every map bit of many random parts and parameters equals the LP oracle's answer.
#[test]
fn reference_matches_lp_oracle() {
    let mut rng = fastrand::Rng::with_seed(7);
    let mut checked = 0u64;
    let mut members = 0u64;
    for case in 0..24 {
        let n = 14 + rng.usize(..10);
        let radius_hint = 3.0 + 3.0 * rng.f64();
        let contacts = random_part(&mut rng, n, radius_hint);
        let mut params = random_params(&mut rng, case % 3 != 0, case % 4 == 1);
        params.radius = radius_hint;
        let problem = Problem::new(&contacts, params);
        let oracle = Oracle::new(&contacts, params);
        let fingers = 3;
        let maps = all_maps(&problem, fingers);
        let b = Binomials::new(n);
        for (id, words) in &maps {
            let bits = 0..id.bit_count(n).unwrap();
            match id.kind {
                MapKind::Equilibrium => walk_equilibrium(&b, id.k, bits, |i, t| {
                    assert_eq!(bit(words, i), oracle.equilibrium(t), "case {case} {id} {t:?} {params:?}");
                    checked += 1;
                }),
                MapKind::Regrasp => walk_regrasp(&b, id.k, bits, |i, rest, rho| {
                    assert_eq!(bit(words, i), oracle.regrasp(rest, rho), "case {case} {id} {rest:?} {rho} {params:?}");
                    checked += 1;
                }),
            }
            members += count(words);
        }
    }
    assert!(checked > 50_000, "checked {checked}");
    assert!(members > 1_000, "too few members ({members}) for the comparison to mean much");
}

/// M_4 and D_4 against the oracle on a few random tuples each (full maps are large).
#[test]
fn four_finger_maps_match_lp_oracle() {
    let mut rng = fastrand::Rng::with_seed(11);
    for case in 0..6 {
        let contacts = random_part(&mut rng, 16, 4.0);
        let mut params = random_params(&mut rng, case % 2 == 0, case == 3);
        params.radius = 4.0;
        let problem = Problem::new(&contacts, params);
        let oracle = Oracle::new(&contacts, params);
        let maps = all_maps(&problem, 4);
        let b = Binomials::new(16);
        walk_equilibrium(&b, 4, 0..MapId::m(4).bit_count(16).unwrap(), |i, t| {
            assert_eq!(bit(&maps[&MapId::m(4)], i), oracle.equilibrium(t), "{t:?}");
        });
        walk_regrasp(&b, 4, 0..MapId::d(4).bit_count(16).unwrap(), |i, rest, rho| {
            assert_eq!(bit(&maps[&MapId::d(4)], i), oracle.regrasp(rest, rho), "{rest:?} {rho}");
        });
    }
}
