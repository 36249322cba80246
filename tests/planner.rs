//! The planner: optimal against Dijkstra, admissible heuristic, valid plans, on-demand = file.

use gaitmap::backend::Reference;
use gaitmap::generate::{generate, Request};
use gaitmap::model::{shape::Shape, AdhesionModel, ContactSet, Object, Params, Physics, Problem};
use gaitmap::plan::{
    plan, validate, Action, FileMaps, Kinematics, MapSource, Objective, OnDemandMaps, Plan, PlanRequest,
    DEFAULT_MAX_MEMORY,
};
use gaitmap::store::{MapFile, Output};
use gaitmap::Error;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

fn params(mu: f64, pull_off: f64) -> Params {
    Params { mu, pull_off, adhesion_model: AdhesionModel::Exact, wext: [0.0; 3], radius: 7.0 }
}

fn request(rotate: f64, heuristic: bool) -> PlanRequest<'static> {
    PlanRequest {
        rotate_deg: rotate,
        fingers: 3,
        start: None,
        seeds: 16,
        heuristic,
        max_expansions: 2_000_000,
        max_memory: DEFAULT_MAX_MEMORY,
        weight: 1.0,
        objective: Objective::Distance,
        interrupt: None,
        progress: None,
    }
}

fn cases() -> Vec<(ContactSet, Params, f64)> {
    let part = Shape::parse("data/part.csv").unwrap().sample(72, 7.0).unwrap();
    let ellipse = Shape::parse("ellipse:45,30").unwrap().sample(60, 7.0).unwrap();
    vec![
        (part.clone(), params(0.3, 0.0), 400.0),
        (part.clone(), params(0.3, 0.0), -720.0),
        (part.clone(), params(0.3, 1.5), -300.0),
        (ellipse.clone(), params(0.2, 0.0), 400.0),
        (ellipse.clone(), params(0.4, 0.0), 250.0),
        (ellipse, params(0.2, 1.0), 300.0),
    ]
}

fn solve(contacts: &ContactSet, p: Params, req: &PlanRequest) -> Plan {
    let problem = Problem::new(contacts, p);
    let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
    plan(&Kinematics::new(contacts, p.radius), &maps, req).unwrap()
}

#[test]
fn a_star_is_optimal_and_its_heuristic_admissible() {
    let (mut regrasping, mut most) = (0, 0);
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
        most = most.max(astar.totals.regrasps);
        // h ≤ the cost still to pay, at every state of the optimal plan: with k fingers on the
        // object, h = max(min(λ_{≥k}·ρ, r + λ·ρ), μ·ρ − what the grasp's own run may save).
        let bound = |name: &str| astar.search[name].as_f64().unwrap();
        let (lambda, mu) = (bound("cost_per_radian_bound"), bound("cost_per_radian_after_a_regrasp"));
        let runs = bound("cost_per_radian_of_two_finger_runs_after_a_regrasp");
        let from_k = |k: usize| astar.search["cost_per_radian_at_least_k_fingers"][k.max(2) - 2].as_f64().unwrap();
        assert!(lambda > 0.0 && mu >= lambda && runs >= mu, "case {i}: {}", astar.search);
        let (goal, sign, r) = (rot.abs().to_radians(), rot.signum(), p.radius);
        let problem = Problem::new(&contacts, p);
        let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
        let kin = Kinematics::new(&contacts, p.radius);
        let towards = if sign > 0.0 { -1 } else { 1 };
        let h = |grasp: &[u32], theta: f64| {
            let (k, rho) = (grasp.len(), (goal - sign * theta).max(0.0));
            let rolls = kin.forward_roll(grasp, towards, 0.0).is_some_and(|(_, _, _, mut next)| {
                next.sort_unstable();
                maps.equilibrium(&next)
            });
            let own = match k {
                0 | 1 => r,
                2 if rolls && mu > from_k(2) => (mu - from_k(2)) * rho.min(r / (runs - from_k(2))),
                _ => 0.0,
            };
            (from_k(k) * rho).min(r + lambda * rho).max(mu * rho - own)
        };
        let mut left = astar.totals.cost;
        let mut grasp: Vec<u32> = astar.start.iter().map(|c| c.index).collect();
        let mut theta = 0.0f64;
        for st in &astar.steps {
            grasp.sort_unstable();
            assert!(h(&grasp, theta) <= left + 1e-9, "case {i}: h exceeds the remaining cost");
            left -= st.cost;
            theta = st.theta_deg.to_radians();
            grasp = st.contacts.iter().map(|c| c.index).collect();
        }
    }
    assert!(regrasping >= 2, "too few cases need a re-grasp for the comparison to mean much");
    assert!(most >= 2, "no case needs two re-grasps");
}

/// The roll edge of `grasp` in direction `d` in the maps: (the grasp rolled to, sorted; cost;
/// |Δθ| > 0).
fn roll_edge(kin: &Kinematics, maps: &OnDemandMaps, grasp: &[u32], d: i32) -> Option<(Vec<u32>, f64, f64)> {
    let (dt, _, cost, mut to) = kin.forward_roll(grasp, d, 0.0)?;
    to.sort_unstable();
    (dt != 0.0 && maps.equilibrium(&to)).then_some((to, cost, dt.abs()))
}

/// λ (the heuristic's cost per radian) is at most cost / |Δθ| of every roll the planner may
/// take: every two- and three-finger roll edge of the maps, enumerated.
#[test]
fn the_cost_per_radian_bound_holds_for_every_roll() {
    for (i, (contacts, p, rot)) in cases().into_iter().enumerate() {
        let problem = Problem::new(&contacts, p);
        let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
        let kin = Kinematics::new(&contacts, p.radius);
        let search = plan(&kin, &maps, &request(rot, true)).unwrap().search;
        let lambda = search["cost_per_radian_bound"].as_f64().unwrap();
        let lambda3 = search["cost_per_radian_at_least_k_fingers"][1].as_f64().unwrap();
        assert!(lambda > 0.0 && lambda3 >= lambda, "case {i}: bounds {search}");
        let n = contacts.len() as u32;
        let (mut least, mut least3, mut edges) = (f64::INFINITY, f64::INFINITY, 0);
        for k in 1..n {
            for j in 0..k {
                for t in std::iter::once(vec![j, k]).chain((0..j).map(|h| vec![h, j, k])) {
                    if !maps.equilibrium(&t) {
                        continue;
                    }
                    for (_, cost, turn) in [1, -1].into_iter().filter_map(|d| roll_edge(&kin, &maps, &t, d)) {
                        least = least.min(cost / turn);
                        if t.len() == 3 {
                            least3 = least3.min(cost / turn);
                        }
                        edges += 1;
                    }
                }
            }
        }
        assert!(lambda3 <= least3 * (1.0 + 1e-12), "case {i}: λ₃ = {lambda3} > {least3}");
        assert!(edges > 0 && lambda <= least * (1.0 + 1e-12), "case {i}: λ = {lambda} > {least} over {edges} rolls");
    }
}

/// λ'₂ is the least (C + r) / T over every run of two-finger rolls towards the goal (C its
/// cost, T its turn), and C / T over every loop of them: enumerated run by run.
#[test]
fn the_regrasp_rate_is_the_least_over_every_run() {
    for (i, (contacts, p, rot)) in cases().into_iter().enumerate() {
        let problem = Problem::new(&contacts, p);
        let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
        let kin = Kinematics::new(&contacts, p.radius);
        let search = plan(&kin, &maps, &request(rot, true)).unwrap().search;
        let runs = search["cost_per_radian_of_two_finger_runs_after_a_regrasp"].as_f64().unwrap();
        let d = if rot > 0.0 { -1 } else { 1 };
        let n = contacts.len() as u32;
        let next = |g: &[u32]| roll_edge(&kin, &maps, g, d);
        let mut least = f64::INFINITY;
        for j in 1..n {
            for g in (0..j).map(|i| vec![i, j]).filter(|g| maps.equilibrium(g)) {
                // Every run from g, up to N rolls (a loop closes within N).
                let (mut at, mut c, mut t) = (g.clone(), 0.0, 0.0);
                for _ in 0..n {
                    let Some((to, dc, dt)) = next(&at) else { break };
                    (c, t, at) = (c + dc, t + dt, to);
                    least = least.min((c + p.radius) / t);
                    if at == g {
                        least = least.min(c / t);
                        break;
                    }
                }
            }
        }
        assert!(least.is_finite(), "case {i}: no two-finger run");
        assert!((runs - least).abs() <= 1e-9 * least, "case {i}: λ'₂ = {runs}, least over the runs {least}");
    }
}

/// More seeds never give a dearer plan: the seed sets are nested (the furthest-rolling grasps,
/// and the best grasps of distinct strips, are both prefixes of fixed orders), and the search is
/// exact from its starts.
#[test]
fn more_seeds_never_give_a_dearer_plan() {
    for (i, (contacts, p, rot)) in cases().into_iter().enumerate() {
        let costs: Vec<f64> = [2, 8, 0]
            .into_iter()
            .map(|seeds| solve(&contacts, p, &PlanRequest { seeds, ..request(rot, true) }).totals.cost)
            .collect();
        assert!(costs.windows(2).all(|w| w[1] <= w[0] + 1e-9), "case {i}: costs {costs:?} for 2, 8 and all seeds");
    }
}

#[test]
fn plans_validate_and_on_demand_equals_file() {
    let dir = tempfile::tempdir().unwrap();
    for (i, (contacts, p, rot)) in cases().into_iter().enumerate() {
        let path = dir.path().join(format!("{i}.gmap"));
        let object = Object::Plane(contacts.clone());
        let req = Request { object: &object, physics: Physics::Plane(p), fingers: 3, shape: None, origin: None };
        generate(&req, &Reference, &Output::new(&path, &[], false).unwrap(), &|_| {}, &AtomicBool::new(false)).unwrap();
        let file = MapFile::open(&path, true).unwrap();
        let maps = FileMaps::new(&file).unwrap();
        // The file's stored o and L give the same kinematics as the contacts' own frame.
        let kin = Kinematics::of_map(file.meta()).unwrap();
        let own = Kinematics::new(&contacts, p.radius);
        assert_eq!((kin.origin, kin.l, &kin.q), (own.origin, own.l, &own.q), "case {i}");
        let from_file = plan(&kin, &maps, &request(rot, true)).unwrap();
        let errs = validate(&from_file, &kin, &maps);
        assert!(errs.is_empty(), "case {i}: {errs:?}");
        // No roll has a finger that alone would turn the object the other way.
        let mut at: Vec<u32> = from_file.start.iter().map(|c| c.index).collect();
        for st in &from_file.steps {
            let now: Vec<u32> = st.contacts.iter().map(|c| c.index).collect();
            if st.action == Action::Roll {
                let d = if kin.step(at[0], 1) == now[0] { 1 } else { -1 };
                assert!(at.iter().all(|&c| kin.turns_forward(c, d)), "case {i}: a counter-turning roll");
            }
            at = now;
        }
        let on_demand = solve(&contacts, p, &request(rot, true));
        assert_eq!(
            (&from_file.start, &from_file.steps, &from_file.totals),
            (&on_demand.start, &on_demand.steps, &on_demand.totals),
            "case {i}"
        );
        // A tampered plan is caught.
        let mut bad = from_file.clone();
        if let Some(st) = bad.steps.iter_mut().find(|s| s.action == Action::Roll) {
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

/// The bundled part at N = 72, µ = 0.3: a 400° plan needs re-grasps and has slipping rolls.
fn part_problem() -> (ContactSet, Params) {
    (Shape::parse("data/part.csv").unwrap().sample(72, 7.0).unwrap(), params(0.3, 0.0))
}

fn plan_part(req: &PlanRequest) -> gaitmap::Result<Plan> {
    let (contacts, p) = part_problem();
    let problem = Problem::new(&contacts, p);
    let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
    plan(&Kinematics::new(&contacts, p.radius), &maps, req)
}

/// The search's message when it fails: budget exhausted (`true`) or no plan exists.
fn search_error(r: gaitmap::Result<Plan>) -> (bool, String) {
    match r {
        Err(Error::Search { exhausted, msg }) => {
            assert!(!msg.contains("invalid"), "{msg}");
            (exhausted, msg)
        }
        other => panic!("expected a search error, got {other:?}"),
    }
}

#[test]
fn budgets_stop_the_search_with_their_own_error() {
    let full = plan_part(&request(400.0, true)).unwrap();
    let used = full.search["memory_bytes"].as_u64().unwrap() as usize;
    let expansions = full.search["expansions"].as_u64().unwrap() as usize;
    assert!(used > 1 << 20, "the case should need more than a MiB: {used}");
    // The memory estimate is what the budget is checked against: twice of it suffices, half not.
    assert_eq!(plan_part(&PlanRequest { max_memory: 2 * used, ..request(400.0, true) }).unwrap().steps, full.steps);
    let (exhausted, msg) = search_error(plan_part(&PlanRequest { max_memory: used / 2, ..request(400.0, true) }));
    assert!(exhausted && msg.contains("--max-memory") && msg.contains("--weight"), "{msg}");
    let few = PlanRequest { max_expansions: expansions / 2, ..request(400.0, true) };
    let (exhausted, msg) = search_error(plan_part(&few));
    assert!(exhausted && msg.contains("--max-expansions") && msg.contains("--weight"), "{msg}");
    assert!(msg.contains(&format!("after {} expansions", expansions / 2)), "{msg}");
    assert!(msg.contains("a plan exists"), "the feasibility pass reached the goal: {msg}");
}

#[test]
fn an_impossible_rotation_says_no_plan_exists() {
    // Frictionless two-finger grasps of an ellipse: only the two axis grasps balance, and
    // neither can roll or let go, so the open list empties.
    let contacts = Shape::parse("ellipse:45,30").unwrap().sample(60, 7.0).unwrap();
    let p = params(0.0, 0.0);
    let problem = Problem::new(&contacts, p);
    let maps = OnDemandMaps::new(&problem, 2, None).unwrap();
    let req = PlanRequest { fingers: 2, ..request(90.0, true) };
    let (exhausted, msg) = search_error(plan(&Kinematics::new(&contacts, p.radius), &maps, &req));
    assert!(!exhausted && msg.contains("no plan exists") && msg.contains("impossible"), "{msg}");
    assert!(!msg.contains("--weight"), "raising a budget cannot help: {msg}");
}

#[test]
fn an_impossible_rotation_is_found_impossible_at_once() {
    // µ = 0.05: the ellipse turns at most 37° however the fingers roll, place and lift. The
    // search alone would explore ever further rotations backwards until its budget.
    let contacts = Shape::parse("ellipse:45,30").unwrap().sample(120, 7.0).unwrap();
    let p = params(0.05, 0.0);
    let problem = Problem::new(&contacts, p);
    let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
    let req = PlanRequest { max_expansions: 100_000, ..request(360.0, true) };
    let (exhausted, msg) = search_error(plan(&Kinematics::new(&contacts, p.radius), &maps, &req));
    assert!(!exhausted && msg.contains("no plan exists") && msg.contains("furthest the object turns is 37."), "{msg}");
    // The same rotation within reach is planned.
    let possible = PlanRequest { rotate_deg: 30.0, ..req };
    assert!(plan(&Kinematics::new(&contacts, p.radius), &maps, &possible).is_ok());
}

#[test]
fn planning_stops_promptly_when_interrupted() {
    let flag = AtomicBool::new(true);
    let t = Instant::now();
    let r = plan_part(&PlanRequest { interrupt: Some(&flag), ..request(400.0, true) });
    assert!(matches!(r, Err(Error::Interrupted)), "{r:?}");
    assert!(t.elapsed() < Duration::from_secs(1));
    // Mid-search: a 36000° optimal search runs far longer than the flag takes to be set.
    let flag = AtomicBool::new(false);
    let req = PlanRequest { interrupt: Some(&flag), max_expansions: usize::MAX, ..request(36_000.0, true) };
    let (r, stopped_after) = std::thread::scope(|s| {
        s.spawn(|| {
            std::thread::sleep(Duration::from_millis(300));
            flag.store(true, Ordering::Relaxed);
        });
        let r = plan_part(&req);
        (r, t.elapsed())
    });
    assert!(matches!(r, Err(Error::Interrupted)), "{r:?}");
    assert!(stopped_after < Duration::from_millis(1300), "took {stopped_after:?}");
}

#[test]
fn bad_requests_are_refused() {
    let refused = |req: PlanRequest, name: &str, needle: &str| match plan_part(&req) {
        Err(Error::Param { name: n, msg }) => {
            assert_eq!(n, name, "{msg}");
            assert!(msg.contains(needle), "{name}: '{msg}' lacks '{needle}'");
        }
        other => panic!("{name} {needle}: expected a parameter error, got {other:?}"),
    };
    let r = || request(90.0, true);
    refused(PlanRequest { fingers: 4, ..r() }, "--fingers", "K = 3");
    refused(PlanRequest { fingers: 1, ..r() }, "--fingers", "2..=4");
    for w in [0.0, -1.0, 0.5, f64::NAN, f64::INFINITY] {
        refused(PlanRequest { weight: w, ..r() }, "--weight", "≥ 1");
    }
    for rot in [0.0, f64::NAN, f64::INFINITY, -1e6] {
        refused(PlanRequest { rotate_deg: rot, ..r() }, "--rotate", "non-zero");
    }
    for rot in [1e-300, -1e-12, 5.7e-8] {
        refused(PlanRequest { rotate_deg: rot, ..r() }, "--rotate", "goal tolerance");
    }
    // Just beyond the tolerance (1.01e-9 rad) a plan is asked for, and found.
    let tiny = plan_part(&PlanRequest { rotate_deg: 5.8e-8, ..r() }).expect("a plan for 5.8e-8°");
    assert!(!tiny.steps.is_empty() && tiny.achieved_deg >= 5.8e-8 - 1e-9_f64.to_degrees(), "{tiny:?}");
    refused(PlanRequest { start: Some(vec![0, 72]), ..r() }, "--start", "0,72");
    refused(PlanRequest { max_expansions: 0, ..r() }, "--max-expansions", "at least 1");
    refused(PlanRequest { max_memory: 0, ..r() }, "--max-memory", "at least 1");
    refused(PlanRequest { start: Some(vec![3, 3]), ..r() }, "--start", "distinct");
    refused(PlanRequest { start: Some(vec![3]), ..r() }, "--start", "2..=3");
    refused(PlanRequest { start: Some(vec![1, 2, 3, 4]), ..r() }, "--start", "2..=3");
    refused(PlanRequest { start: Some(vec![0, 1]), ..r() }, "--start", "not an equilibrium grasp");
}

#[test]
fn validate_recomputes_every_claim_and_never_panics() {
    let dir = tempfile::tempdir().unwrap();
    let (contacts, p) = part_problem();
    let path = dir.path().join("part.gmap");
    let object = Object::Plane(contacts.clone());
    let req = Request { object: &object, physics: Physics::Plane(p), fingers: 3, shape: None, origin: None };
    generate(&req, &Reference, &Output::new(&path, &[], false).unwrap(), &|_| {}, &AtomicBool::new(false)).unwrap();
    let file = MapFile::open(&path, true).unwrap();
    let maps = FileMaps::new(&file).unwrap();
    let kin = Kinematics::new(&file.meta().planar("test").unwrap().contacts.to_set(), p.radius);
    let good = plan(&kin, &maps, &request(400.0, true)).unwrap();
    assert!(validate(&good, &kin, &maps).is_empty());
    let roll = good.steps.iter().position(|s| s.action == Action::Roll).unwrap();
    let slipping = good.steps.iter().position(|s| s.slip_deg.is_some_and(|d| d > 1e-3)).unwrap();
    let place = good.steps.iter().position(|s| s.action == Action::Place).unwrap();
    type Forge = fn(&mut Plan, usize, usize, usize);
    let forgeries: &[(&str, Forge, &str)] = &[
        ("false achieved_deg", |p, _, _, _| p.achieved_deg = 99999.0, "achieved_deg is 99999"),
        ("nine fingers", |p, _, _, _| p.fingers = 9, "fingers = 9; the maps allow 1..=3"),
        ("no slip", |p, _, s, _| p.steps[s].slip_deg = Some(0.0), "slip_deg is 0"),
        ("slip omitted", |p, _, s, _| p.steps[s].slip_deg = None, "must state its slip_deg"),
        (
            "huge index",
            |p, r, _, _| p.steps[r].contacts[0].index = 1_000_000_000,
            "1000000000 is out of range (N = 72)",
        ),
        ("huge start index", |p, _, _, _| p.start[1].index = u32::MAX, "out of range"),
        ("empty contacts", |p, r, _, _| p.steps[r].contacts.clear(), "no finger touches the object"),
        ("empty start", |p, _, _, _| p.start.clear(), "start: no finger touches"),
        ("wrong n", |p, _, _, _| p.n = 73, "plan is for n = 73"),
        ("zero fingers", |p, _, _, _| p.fingers = 0, "fingers = 0"),
        ("unknown finger", |p, r, _, _| p.steps[r].contacts[0].finger = 7, "finger 7 is not one of"),
        ("finger twice", |p, r, _, _| p.steps[r].contacts[1].finger = p.steps[r].contacts[0].finger, "once each"),
        (
            "contact twice",
            |p, r, _, _| p.steps[r].contacts[1].index = p.steps[r].contacts[0].index,
            "two fingers touch",
        ),
        ("placed by nobody", |p, _, _, pl| p.steps[pl].finger = None, "place names no finger"),
        ("roll by one", |p, r, _, _| p.steps[r].finger = Some(1), "a roll moves every finger"),
        ("one-finger roll", |p, _, _, _| p.start.truncate(1), "rolling needs at least two fingers"),
        ("roll by three", |p, r, _, _| p.steps[r].contacts[0].index += 3, "same ±1"),
        ("second finger off", |p, r, _, _| p.steps[r].contacts[1].index += 1, "every finger moving by"),
        ("false theta", |p, r, _, _| p.steps[r].theta_deg += 1.0, "theta_deg is"),
        ("false cost", |p, r, _, _| p.steps[r].cost *= 2.0, "roll cost is"),
        ("free plan", |p, _, _, _| p.totals.cost = 0.0, "totals.cost is 0"),
        (
            "consistent lies",
            |p, _, _, _| {
                p.steps.iter_mut().for_each(|s| s.cost = 0.0);
                p.totals.cost = 0.0;
            },
            "the replayed steps cost",
        ),
        ("miscounted", |p, _, _, _| p.totals.rolls += 1, "totals say"),
        ("short", |p, _, _, _| p.rotate_deg = 100_000.0, "short of 100000°"),
    ];
    for (what, forge, needle) in forgeries {
        let mut bad = good.clone();
        forge(&mut bad, roll, slipping, place);
        let errs = validate(&bad, &kin, &maps);
        assert!(errs.iter().any(|e| e.contains(needle)), "{what}: no problem mentions '{needle}': {errs:?}");
    }
}

/// A naive search under the planner's rules, written apart from it: one state per roll, no
/// walks, no dominance, states merged only when equal to 1e-9 (A* with the same proven λ).
/// The optimal (re-grasps, cost), minimising re-grasps first if `fewest`, else the cost.
fn naive_optimum(
    kin: &Kinematics,
    maps: &dyn MapSource,
    start: &[u32],
    rotate_deg: f64,
    lambda: f64,
    fewest: bool,
) -> (u32, f64) {
    use std::collections::{BinaryHeap, HashSet};
    type Grasp = Vec<u32>;
    let (goal, sign, fingers) = (rotate_deg.abs().to_radians(), rotate_deg.signum(), 3);
    let sorted = |mut v: Grasp| {
        v.sort_unstable();
        v
    };
    let rolls_on = |g: &[u32]| {
        g.len() >= 2
            && [1, -1].into_iter().any(|d| {
                kin.forward_roll(g, d, 0.0)
                    .is_some_and(|(dt, _, _, nx)| sign * dt > 0.0 && maps.equilibrium(&sorted(nx)))
            })
    };
    let without = |g: &[u32], i: u32| -> Grasp { g.iter().copied().filter(|&j| j != i).collect() };
    let useful =
        |g: &[u32]| rolls_on(g) || g.iter().any(|&r| maps.regrasp(&without(g, r), r) && rolls_on(&without(g, r)));
    // (major, f, g, contact or None per finger, parks, θ, re-grasps): a min-heap on (major, f).
    #[derive(Clone)]
    struct S(u32, f64, f64, Vec<Option<u32>>, Vec<[f64; 2]>, f64, u32);
    impl PartialEq for S {
        fn eq(&self, o: &Self) -> bool {
            self.cmp(o).is_eq()
        }
    }
    impl Eq for S {}
    impl PartialOrd for S {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for S {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            o.0.cmp(&self.0).then(o.1.total_cmp(&self.1))
        }
    }
    let h = |theta: f64| lambda * (goal - sign * theta).max(0.0);
    let mut slots = vec![None; fingers];
    for (f, &i) in start.iter().enumerate() {
        slots[f] = Some(i);
    }
    let parks: Vec<[f64; 2]> = (0..fingers).map(|f| kin.home(f, fingers)).map(|p| [p.x, p.y]).collect();
    let mut open = BinaryHeap::from([S(0, h(0.0), 0.0, slots, parks, 0.0, 0)]);
    let mut seen = HashSet::new();
    while let Some(S(_, _, g, slots, parks, theta, regrasps)) = open.pop() {
        let q = |x: f64| (x * 1e9).round() as i64;
        let key: (u32, Vec<Option<u32>>, i64, Vec<i64>) = (
            regrasps,
            slots.clone(),
            q(theta),
            (0..fingers).filter(|&f| slots[f].is_none()).flat_map(|f| [q(parks[f][0]), q(parks[f][1])]).collect(),
        );
        if !seen.insert(key) {
            continue;
        }
        if sign * theta >= goal - 1e-9 {
            return (regrasps, g);
        }
        let touching: Vec<(usize, u32)> = (0..fingers).filter_map(|f| slots[f].map(|i| (f, i))).collect();
        let idx: Grasp = touching.iter().map(|c| c.1).collect();
        let mut push = |slots: Vec<Option<u32>>, parks: Vec<[f64; 2]>, theta: f64, g: f64, lifts: u32| {
            let regrasps = regrasps + lifts;
            open.push(S(if fewest { regrasps } else { 0 }, g + h(theta), g, slots, parks, theta, regrasps));
        };
        let mut blocked = true;
        if idx.len() >= 2 {
            for d in [1, -1] {
                if let Some((dt, _, cost, next)) = kin.forward_roll(&idx, d, theta) {
                    if maps.equilibrium(&sorted(next.clone())) {
                        blocked &= sign * dt <= 0.0;
                        let mut s = slots.clone();
                        for ((f, _), &j) in touching.iter().zip(&next) {
                            s[*f] = Some(j);
                        }
                        push(s, parks.clone(), theta + dt, g + cost, 0);
                    }
                }
            }
            for &(f, i) in &touching {
                if maps.regrasp(&sorted(without(&idx, i)), i) {
                    let (mut s, mut p) = (slots.clone(), parks.clone());
                    s[f] = None;
                    let at = kin.lifted(i, theta);
                    p[f] = [at.x, at.y];
                    push(s, p, theta, g + kin.radius, 1);
                }
            }
        }
        if blocked && idx.len() < fingers.min(maps.fingers()) {
            for f in (0..fingers).filter(|&f| slots[f].is_none()) {
                for j in (0..kin.n() as u32).filter(|j| !idx.contains(j)) {
                    let mut t = idx.clone();
                    t.push(j);
                    let t = sorted(t);
                    if maps.equilibrium(&t) && useful(&t) {
                        let c = kin.centre(j, theta);
                        let cost = ((c.x - parks[f][0]).powi(2) + (c.y - parks[f][1]).powi(2)).sqrt();
                        let mut s = slots.clone();
                        s[f] = Some(j);
                        push(s, parks.clone(), theta, g + cost, 0);
                    }
                }
            }
        }
    }
    (u32::MAX, f64::INFINITY)
}

/// Walks and dominance prune nothing a plan needs: from the planner's start, a naive search
/// (one state per roll, nothing dropped) finds the same optimum, with and without adhesion,
/// for both objectives.
#[test]
fn pruning_loses_no_plan_against_a_naive_search() {
    let part = Shape::parse("data/part.csv").unwrap().sample(40, 7.0).unwrap();
    let ellipse = Shape::parse("ellipse:45,30").unwrap().sample(36, 7.0).unwrap();
    let mut regrasping = 0;
    for (contacts, p, rot) in [
        (part.clone(), params(0.3, 0.0), 300.0),
        (part.clone(), params(0.3, 0.0), -600.0),
        (part.clone(), params(0.3, 1.5), -900.0),
        (ellipse.clone(), params(0.2, 0.0), 300.0),
        (ellipse, params(0.2, 1.0), -900.0),
    ] {
        let problem = Problem::new(&contacts, p);
        let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
        let kin = Kinematics::new(&contacts, p.radius);
        let found = plan(&kin, &maps, &request(rot, true)).unwrap();
        let start: Vec<u32> = found.start.iter().map(|c| c.index).collect();
        let lambda = found.search["cost_per_radian_bound"].as_f64().unwrap();
        for objective in [Objective::Distance, Objective::Regrasps] {
            let (regrasps, cost) = naive_optimum(&kin, &maps, &start, rot, lambda, objective == Objective::Regrasps);
            let from_start =
                plan(&kin, &maps, &PlanRequest { start: Some(start.clone()), objective, ..request(rot, true) })
                    .unwrap();
            assert!(
                (from_start.totals.cost - cost).abs() < 1e-9 * (1.0 + cost),
                "{rot}°, {objective:?}: planner {} vs naive {cost}",
                from_start.totals.cost
            );
            if objective == Objective::Regrasps {
                assert_eq!(from_start.totals.regrasps as u32, regrasps, "{rot}°");
            } else {
                regrasping += (from_start.totals.regrasps > 0) as usize;
            }
        }
    }
    assert!(regrasping >= 2, "too few cases need a re-grasp");
}

/// `Objective::Regrasps` minimises re-grasps first: never more than the distance-optimal plan,
/// never a shorter distance, A* equal to Dijkstra, and every plan valid.
#[test]
fn the_regrasp_objective_is_lexicographic_and_exact() {
    let mut fewer = 0;
    for (i, (contacts, p, rot)) in cases().into_iter().enumerate() {
        let problem = Problem::new(&contacts, p);
        let maps = OnDemandMaps::new(&problem, 3, None).unwrap();
        let kin = Kinematics::new(&contacts, p.radius);
        let by =
            |objective, heuristic| plan(&kin, &maps, &PlanRequest { objective, ..request(rot, heuristic) }).unwrap();
        let distance = by(Objective::Distance, true);
        let (astar, dijkstra) = (by(Objective::Regrasps, true), by(Objective::Regrasps, false));
        assert_eq!(astar.totals.regrasps, dijkstra.totals.regrasps, "case {i}");
        assert!((astar.totals.cost - dijkstra.totals.cost).abs() < 1e-9 * (1.0 + astar.totals.cost), "case {i}");
        assert!(astar.totals.regrasps <= distance.totals.regrasps, "case {i}");
        assert!(astar.totals.cost >= distance.totals.cost - 1e-9, "case {i}");
        assert!(validate(&astar, &kin, &maps).is_empty(), "case {i}: {:?}", validate(&astar, &kin, &maps));
        assert_eq!(astar.search["objective"], "regrasps");
        fewer += (astar.totals.regrasps < distance.totals.regrasps) as usize;
    }
    assert!(fewer >= 1, "no case where fewer re-grasps cost more distance");
}
