//! The planner: optimal against Dijkstra, admissible heuristic, valid plans, on-demand = file.

use gaitmap::backend::Reference;
use gaitmap::generate::{generate, Request};
use gaitmap::model::{shape::Shape, AdhesionModel, ContactSet, Params, Problem};
use gaitmap::plan::{plan, validate, FileMaps, Kinematics, OnDemandMaps, Plan, PlanRequest};
use gaitmap::store::{MapFile, Output};
use std::sync::atomic::AtomicBool;

fn params(mu: f64, pull_off: f64) -> Params {
    Params { mu, pull_off, adhesion_model: AdhesionModel::Exact, wext: [0.0; 3], radius: 7.0 }
}

fn request(rotate: f64, heuristic: bool) -> PlanRequest {
    PlanRequest {
        rotate_deg: rotate,
        fingers: 3,
        start: None,
        seeds: 16,
        heuristic,
        max_expansions: 2_000_000,
        weight: 1.0,
    }
}

fn cases() -> Vec<(ContactSet, Params, f64)> {
    let part = Shape::parse("data/part.csv").unwrap().sample(72, 7.0).unwrap();
    let ellipse = Shape::parse("ellipse:45,30").unwrap().sample(60, 7.0).unwrap();
    vec![
        (part.clone(), params(0.3, 0.0), 400.0),
        (part.clone(), params(0.3, 1.5), -300.0),
        (ellipse.clone(), params(0.2, 0.0), 400.0),
        (ellipse.clone(), params(0.4, 0.0), 250.0),
        (ellipse, params(0.2, 1.0), 300.0),
    ]
}

fn solve(contacts: &ContactSet, p: Params, req: &PlanRequest) -> Plan {
    let problem = Problem::new(contacts, p);
    let maps = OnDemandMaps::new(&problem, 3).unwrap();
    plan(&Kinematics::new(contacts, p.radius), &maps, req).unwrap()
}

#[test]
fn a_star_is_optimal_and_its_heuristic_admissible() {
    let mut regrasping = 0;
    for (i, (contacts, p, rot)) in cases().into_iter().enumerate() {
        let astar = solve(&contacts, p, &request(rot, true));
        let dijkstra = solve(&contacts, p, &request(rot, false));
        assert!(
            (astar.totals.cost - dijkstra.totals.cost).abs() < 1e-9 * (1.0 + dijkstra.totals.cost),
            "case {i}: A* {} vs Dijkstra {}",
            astar.totals.cost,
            dijkstra.totals.cost
        );
        regrasping += (astar.totals.regrasps > 0) as usize;
        // h ≤ the cost still to pay, at every state of the optimal plan.
        let lambda = astar.search["cost_per_radian_bound"].as_f64().unwrap();
        assert!(lambda > 0.0);
        let goal = rot.abs().to_radians();
        let sign = rot.signum();
        let mut left = astar.totals.cost;
        let mut theta = 0.0f64;
        for st in &astar.steps {
            assert!(lambda * (goal - sign * theta).max(0.0) <= left + 1e-9, "case {i}: h exceeds the remaining cost");
            left -= st.cost;
            theta = st.theta_deg.to_radians();
        }
    }
    assert!(regrasping >= 2, "too few cases need a re-grasp for the comparison to mean much");
}

#[test]
fn plans_validate_and_on_demand_equals_file() {
    let dir = tempfile::tempdir().unwrap();
    for (i, (contacts, p, rot)) in cases().into_iter().enumerate() {
        let path = dir.path().join(format!("{i}.gmap"));
        let req = Request { contacts: &contacts, params: p, fingers: 3, shape: None };
        generate(&req, &Reference, &Output::new(&path, &[], false).unwrap(), &|_| {}, &AtomicBool::new(false)).unwrap();
        let file = MapFile::open(&path, true).unwrap();
        let maps = FileMaps::new(&file);
        let kin = Kinematics::new(&file.meta().contacts.to_set(), p.radius);
        let from_file = plan(&kin, &maps, &request(rot, true)).unwrap();
        let errs = validate(&from_file, &kin, &maps);
        assert!(errs.is_empty(), "case {i}: {errs:?}");
        let on_demand = solve(&contacts, p, &request(rot, true));
        assert_eq!(
            (&from_file.start, &from_file.steps, &from_file.totals),
            (&on_demand.start, &on_demand.steps, &on_demand.totals),
            "case {i}"
        );
        // A tampered plan is caught.
        let mut bad = from_file.clone();
        if let Some(st) = bad.steps.iter_mut().find(|s| s.action == "roll") {
            st.contacts[0].index = (st.contacts[0].index + 5) % contacts.len() as u32;
            assert!(!validate(&bad, &kin, &maps).is_empty(), "case {i}: tampering unnoticed");
        }
    }
}

#[test]
fn adhesion_never_needs_more_regrasps() {
    let part = Shape::parse("data/part.csv").unwrap().sample(72, 7.0).unwrap();
    for mu in [0.2, 0.3] {
        for rot in [147.0, 220.0, 400.0, 720.0] {
            let without = solve(&part, params(mu, 0.0), &request(rot, true));
            let with = solve(&part, params(mu, 1.5), &request(rot, true));
            assert!(
                with.totals.regrasps <= without.totals.regrasps,
                "µ = {mu}, {rot}°: {} with adhesion, {} without",
                with.totals.regrasps,
                without.totals.regrasps
            );
        }
    }
}
