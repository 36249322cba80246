//! Consequences of the model that SPEC §1 lists as tests.

use crate::common::{all_maps, count, random_params, random_part};
use gaitmap::backend::{walk_equilibrium, walk_regrasp};
use gaitmap::index::{bit, Binomials, MapId};
use gaitmap::model::{feasible, AdhesionModel, Contact, ContactSet, Params, Problem, Vec2};

fn part_and_params(seed: u64, adhesion: bool) -> (ContactSet, Params) {
    let mut rng = fastrand::Rng::with_seed(seed);
    let contacts = random_part(&mut rng, 26, 4.0);
    let mut params = random_params(&mut rng, adhesion, false);
    params.radius = 4.0;
    (contacts, params)
}

fn subset(a: &[u32], b: &[u32]) -> bool {
    a.iter().zip(b).all(|(x, y)| x & !y == 0)
}

#[test]
fn monotone_in_mu_without_adhesion() {
    for seed in 0..4 {
        let (contacts, mut params) = part_and_params(seed, false);
        let mut prev: Option<std::collections::BTreeMap<MapId, Vec<u32>>> = None;
        for mu in [0.0, 0.1, 0.3, 0.7, 1.5] {
            params.mu = mu;
            let maps = all_maps(&Problem::new(&contacts, params), 3);
            if let Some(p) = &prev {
                for id in MapId::all_for(3) {
                    assert!(subset(&p[&id], &maps[&id]), "seed {seed} {id} not monotone at µ = {mu}");
                }
            }
            prev = Some(maps);
        }
        assert!(count(&prev.unwrap()[&MapId::m(3)]) > 0);
    }
}

#[test]
fn superset_property_when_unloaded() {
    for seed in 0..4 {
        let (contacts, params) = part_and_params(seed, false);
        let problem = Problem::new(&contacts, params);
        let maps = all_maps(&problem, 3);
        let (n, b) = (contacts.len(), Binomials::new(contacts.len()));
        let mut implied = 0;
        walk_equilibrium(&b, 2, 0..MapId::m(2).bit_count(n).unwrap(), |i, t| {
            if bit(&maps[&MapId::m(2)], i) {
                for j in 0..n as u32 {
                    let mut big = vec![t[0], t[1], j];
                    big.sort_unstable();
                    if !t.contains(&j) && feasible(&problem, &big) {
                        assert!(bit(&maps[&MapId::m(3)], b.rank(&big)), "{t:?} + {j}");
                        implied += 1;
                    }
                }
            }
        });
        assert!(implied > 0, "seed {seed}: no M2 member to extend");
    }
}

fn transformed(set: &ContactSet, angle: f64, shift: Vec2) -> ContactSet {
    let rot = nalgebra::Rotation2::new(angle);
    let contacts =
        set.contacts.iter().map(|c| Contact { p: rot * c.p + shift, normal: rot * c.normal, ..*c }).collect();
    ContactSet { contacts, perimeter: set.perimeter }
}

#[test]
fn invariant_under_rigid_motion() {
    for seed in 0..4 {
        for adhesion in [false, true] {
            let (contacts, params) = part_and_params(seed, adhesion);
            let moved = transformed(&contacts, 0.3 + seed as f64, Vec2::new(-40.0, 123.0));
            assert_eq!(
                all_maps(&Problem::new(&contacts, params), 3),
                all_maps(&Problem::new(&moved, params), 3),
                "seed {seed} adhesion {adhesion}"
            );
        }
    }
}

#[test]
fn invariant_under_torque_origin_and_scale() {
    for seed in 0..4 {
        for adhesion in [false, true] {
            let (contacts, params) = part_and_params(seed, adhesion);
            let base = all_maps(&Problem::new(&contacts, params), 3);
            for (o, l) in [(Vec2::new(5.0, -3.0), 10.0), (Vec2::new(-20.0, 7.0), 200.0)] {
                assert_eq!(
                    base,
                    all_maps(&Problem::with_frame(&contacts, params, o, l), 3),
                    "seed {seed} o {o:?} L {l}"
                );
            }
        }
    }
}

#[test]
fn pull_off_value_does_not_matter_without_external_wrench() {
    for seed in 0..4 {
        let (contacts, mut params) = part_and_params(seed, true);
        params.pull_off = 0.5;
        let small = all_maps(&Problem::new(&contacts, params), 3);
        params.pull_off = 10.0;
        assert_eq!(small, all_maps(&Problem::new(&contacts, params), 3), "seed {seed}");
    }
}

#[test]
fn adhesion_makes_every_feasible_tuple_an_equilibrium() {
    for seed in 0..4 {
        let (contacts, params) = part_and_params(seed, true);
        let problem = Problem::new(&contacts, params);
        let maps = all_maps(&problem, 3);
        let (n, b) = (contacts.len(), Binomials::new(contacts.len()));
        for k in 1..=3 {
            walk_equilibrium(&b, k, 0..MapId::m(k).bit_count(n).unwrap(), |i, t| {
                assert_eq!(bit(&maps[&MapId::m(k)], i), feasible(&problem, t), "M{k} {t:?}");
            });
        }
    }
}

#[test]
fn regrasp_without_adhesion_is_feasible_rest_in_equilibrium() {
    for seed in 0..4 {
        let (contacts, params) = part_and_params(seed, false);
        let problem = Problem::new(&contacts, params);
        let maps = all_maps(&problem, 3);
        let (n, b) = (contacts.len(), Binomials::new(contacts.len()));
        walk_regrasp(&b, 3, 0..MapId::d(3).bit_count(n).unwrap(), |i, rest, rho| {
            let mut all = vec![rest[0], rest[1], rho];
            all.sort_unstable();
            let want = !rest.contains(&rho) && feasible(&problem, &all) && bit(&maps[&MapId::m(2)], b.rank(rest));
            assert_eq!(bit(&maps[&MapId::d(3)], i), want, "{rest:?} {rho}");
        });
    }
}

/// eq7 drops the remaining fingers' own adhesion, which only ever helps them (Σ_R G_i n_i
/// lies in their cones), so D_k(eq7) ⊆ D_k(exact); the M maps do not depend on the model.
#[test]
fn eq7_is_a_subset_of_exact() {
    let mut strict = 0;
    for seed in 0..4 {
        let (contacts, mut params) = part_and_params(seed, true);
        params.adhesion_model = AdhesionModel::Exact;
        let exact = all_maps(&Problem::new(&contacts, params), 3);
        params.adhesion_model = AdhesionModel::Eq7;
        let eq7 = all_maps(&Problem::new(&contacts, params), 3);
        for id in MapId::all_for(3) {
            if id.kind == gaitmap::index::MapKind::Equilibrium {
                assert_eq!(exact[&id], eq7[&id], "{id}");
            } else {
                assert!(subset(&eq7[&id], &exact[&id]), "seed {seed} {id}");
                strict += count(&exact[&id]) - count(&eq7[&id]);
            }
        }
    }
    assert!(strict > 0, "the two models never differed: the test would not notice a mix-up");
}
