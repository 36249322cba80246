//! `gaitmap validate-plan`: an independent replay of a plan against the maps and the kinematics.
//!
//! Nothing a plan claims is trusted. Its structure is checked first (every finger label and
//! contact index in range, before anything is looked up with it); then the actions are replayed
//! from the start grasp, each tested against the maps; last, every number the plan states
//! (θ, cost and slip of each step, the totals, the rotation reached) is compared with the
//! replay's, within [`TOLERANCE`].

use super::kinematics::Kinematics;
use super::{Action, FingerContact, MapSource, Plan};
use crate::model::Vec2;

/// A claimed number a and the replayed b agree when |a − b| ≤ TOLERANCE · (1 + max(|a|, |b|)):
/// the planner's own numbers are computed the same way, so only rounding separates them.
const TOLERANCE: f64 = 1e-6;

/// Replay `plan`; returns the list of problems found (empty: the plan is valid).
pub fn validate(plan: &Plan, kin: &Kinematics, maps: &dyn MapSource) -> Vec<String> {
    let errs = check_structure(plan, kin, maps);
    if !errs.is_empty() {
        return errs;
    }
    match replay(plan, kin, maps) {
        Ok(replayed) => {
            let mut errs = replayed.errs.clone();
            compare_claims(plan, &replayed, &mut errs);
            errs
        }
        Err(errs) => errs,
    }
}

/// "1@5 2@40": finger label @ contact index.
fn grasp(contacts: &[(usize, u32)]) -> String {
    contacts.iter().map(|(f, i)| format!("{f}@{i}")).collect::<Vec<_>>().join(" ")
}

/// "5,40": a tuple of contact indices.
fn tuple_text(t: &[u32]) -> String {
    t.iter().map(u32::to_string).collect::<Vec<_>>().join(",")
}

fn pairs(contacts: &[FingerContact]) -> Vec<(usize, u32)> {
    contacts.iter().map(|c| (c.finger, c.index)).collect()
}

/// Everything that must hold before the plan's labels and indices can be used: sizes against
/// the maps, every label in 1..=F, every index below N, no finger or contact twice, fingers in
/// ascending order, a finger in contact after every step, acting fingers where they belong.
fn check_structure(plan: &Plan, kin: &Kinematics, maps: &dyn MapSource) -> Vec<String> {
    let mut errs = Vec::new();
    let (n, k) = (maps.n(), maps.fingers());
    if kin.n() != n {
        errs.push(format!("the kinematics have {} contacts, the maps {n}", kin.n()));
    }
    if plan.n != n {
        errs.push(format!("plan is for n = {} contacts, the maps have {n}", plan.n));
    }
    let fingers = plan.fingers;
    if fingers == 0 || fingers > k {
        errs.push(format!("plan has fingers = {fingers}; the maps allow 1..={k}"));
    }
    if !errs.is_empty() {
        return errs;
    }
    let list = |what: &str, contacts: &[FingerContact], errs: &mut Vec<String>| {
        if contacts.is_empty() {
            errs.push(format!("{what}: no finger touches the object"));
        }
        for c in contacts {
            if !(1..=fingers).contains(&c.finger) {
                errs.push(format!("{what}: finger {} is not one of the plan's fingers 1..={fingers}", c.finger));
            }
            if c.index as usize >= n {
                errs.push(format!("{what}: contact index {} is out of range (N = {n})", c.index));
            }
        }
        for (a, b) in contacts.iter().zip(contacts.iter().skip(1)) {
            if a.finger >= b.finger {
                errs.push(format!(
                    "{what}: fingers must be listed once each, in ascending order ({})",
                    grasp(&pairs(contacts))
                ));
                break;
            }
        }
        let mut idx: Vec<u32> = contacts.iter().map(|c| c.index).collect();
        idx.sort_unstable();
        if let Some(w) = idx.windows(2).find(|w| w[0] == w[1]) {
            errs.push(format!("{what}: two fingers touch contact {}", w[0]));
        }
    };
    list("start", &plan.start, &mut errs);
    for (i, st) in plan.steps.iter().enumerate() {
        let what = format!("step {}", i + 1);
        list(&what, &st.contacts, &mut errs);
        match (st.action, st.finger) {
            (Action::Roll, Some(f)) => errs.push(format!("{what}: a roll moves every finger; it names finger {f}")),
            (Action::Place | Action::Remove, None) => errs.push(format!("{what}: {} names no finger", st.action)),
            (Action::Place | Action::Remove, Some(f)) if !(1..=fingers).contains(&f) => {
                errs.push(format!("{what}: finger {f} is not one of the plan's fingers 1..={fingers}"))
            }
            _ => {}
        }
        let numbers = [Some(st.theta_deg), Some(st.cost), st.slip_deg];
        if numbers.iter().flatten().any(|x| !x.is_finite()) {
            errs.push(format!("{what}: a number is not finite"));
        }
    }
    if ![plan.rotate_deg, plan.achieved_deg, plan.totals.cost].iter().all(|x| x.is_finite()) {
        errs.push("rotate_deg, achieved_deg and totals.cost must be finite".into());
    }
    errs
}

/// What the replay computed for one step.
#[derive(Clone)]
struct Replayed {
    /// Object rotation after the step, radians.
    theta: f64,
    cost: f64,
    /// Slip of a roll, radians.
    slip: Option<f64>,
}

/// The replay of a structurally sound plan.
#[derive(Clone)]
struct Replay {
    steps: Vec<Replayed>,
    rolls: usize,
    removes: usize,
    /// Moves the maps do not allow (the replay goes on past them).
    errs: Vec<String>,
}

/// Grasp state during the replay: contact of each finger label (index 0 unused) and where each
/// free finger is parked.
struct Hand {
    at: Vec<Option<u32>>,
    parked: Vec<Vec2>,
}

impl Hand {
    fn touching(&self) -> Vec<(usize, u32)> {
        self.at.iter().enumerate().filter_map(|(f, c)| c.map(|c| (f, c))).collect()
    }

    fn tuple(&self) -> Vec<u32> {
        let mut t: Vec<u32> = self.at.iter().flatten().copied().collect();
        t.sort_unstable();
        t
    }
}

/// Replay every action from the start grasp. `Err`: a step cannot be replayed at all (its
/// contacts do not follow from the action), so nothing after it can be checked.
fn replay(plan: &Plan, kin: &Kinematics, maps: &dyn MapSource) -> Result<Replay, Vec<String>> {
    let fingers = plan.fingers;
    let mut hand = Hand {
        at: vec![None; fingers + 1],
        parked: (0..=fingers).map(|f| if f == 0 { Vec2::zeros() } else { kin.home(f - 1, fingers) }).collect(),
    };
    for c in &plan.start {
        hand.at[c.finger] = Some(c.index);
    }
    let mut r = Replay { steps: Vec::new(), rolls: 0, removes: 0, errs: Vec::new() };
    if !maps.equilibrium(&hand.tuple()) {
        r.errs.push(format!("start grasp {} is not in M{}", tuple_text(&hand.tuple()), plan.start.len()));
    }
    let mut theta = 0.0f64;
    for (i, st) in plan.steps.iter().enumerate() {
        let what = format!("step {}", i + 1);
        let fail = |msg: String, mut r: Replay| {
            r.errs.push(format!("{what}: {msg}"));
            Err(r.errs)
        };
        let listed = pairs(&st.contacts);
        let (cost, slip) = match st.action {
            Action::Roll => {
                let touching = hand.touching();
                if touching.len() < 2 {
                    return fail(format!("rolling needs at least two fingers in contact, not {}", touching.len()), r);
                }
                let idx: Vec<u32> = touching.iter().map(|t| t.1).collect();
                let first = listed.iter().find(|c| c.0 == touching[0].0).map(|c| c.1);
                let Some(d) = [1, -1].into_iter().find(|&d| first == Some(kin.step(idx[0], d))) else {
                    return fail("a roll must move every contact by the same ±1".into(), r);
                };
                let (dt, slip, cost, next) = kin.roll(&idx, d, theta);
                let want: Vec<(usize, u32)> = touching.iter().map(|t| t.0).zip(next).collect();
                if want != listed {
                    return fail(
                        format!(
                            "roll contacts {}, every finger moving by {d:+} gives {}",
                            grasp(&listed),
                            grasp(&want)
                        ),
                        r,
                    );
                }
                for &(f, j) in &want {
                    hand.at[f] = Some(j);
                }
                if !maps.equilibrium(&hand.tuple()) {
                    r.errs.push(format!("{what}: rolled grasp {} is not in M{}", tuple_text(&hand.tuple()), idx.len()));
                }
                theta += dt;
                r.rolls += 1;
                (cost, Some(slip))
            }
            Action::Place => {
                let f = st.finger.expect("structure checked");
                if hand.at[f].is_some() {
                    return fail(format!("finger {f} is placed but already touches the object"), r);
                }
                let Some(&(_, j)) = listed.iter().find(|c| c.0 == f) else {
                    return fail(format!("placed finger {f} is not listed in contact"), r);
                };
                let cost = (kin.centre(j, theta) - hand.parked[f]).norm();
                hand.at[f] = Some(j);
                let k = hand.touching().len();
                if !maps.equilibrium(&hand.tuple()) {
                    r.errs.push(format!(
                        "{what}: grasp {} after placing finger {f} is not in M{k}",
                        tuple_text(&hand.tuple())
                    ));
                }
                (cost, None)
            }
            Action::Remove => {
                let f = st.finger.expect("structure checked");
                let Some(rho) = hand.at[f] else {
                    return fail(format!("finger {f} is removed but does not touch the object"), r);
                };
                hand.at[f] = None;
                let rest = hand.tuple();
                if !maps.regrasp(&rest, rho) {
                    r.errs.push(format!(
                        "{what}: removing finger {f} from contact {rho} is not in D{} (rest {})",
                        rest.len() + 1,
                        tuple_text(&rest)
                    ));
                }
                hand.parked[f] = kin.lifted(rho, theta);
                r.removes += 1;
                (kin.radius, None)
            }
        };
        let actual = hand.touching();
        if listed != actual {
            return fail(format!("contacts listed {}, the replay has {}", grasp(&listed), grasp(&actual)), r);
        }
        r.steps.push(Replayed { theta, cost, slip });
    }
    Ok(r)
}

/// Whether claimed `a` and replayed `b` agree (NaN never does).
fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= TOLERANCE * (1.0 + a.abs().max(b.abs()))
}

/// Every number the plan states against the replay.
fn compare_claims(plan: &Plan, r: &Replay, errs: &mut Vec<String>) {
    let claim = |what: String, claimed: f64, replayed: f64, errs: &mut Vec<String>| {
        if !close(claimed, replayed) {
            errs.push(format!("{what} is {claimed}, the replay gives {replayed}"));
        }
    };
    for (i, (st, rs)) in plan.steps.iter().zip(&r.steps).enumerate() {
        claim(format!("step {}: theta_deg", i + 1), st.theta_deg, rs.theta.to_degrees(), errs);
        claim(format!("step {}: {} cost", i + 1, st.action), st.cost, rs.cost, errs);
        match (st.slip_deg, rs.slip) {
            (Some(s), Some(slip)) => claim(format!("step {}: slip_deg", i + 1), s, slip.to_degrees(), errs),
            (None, Some(slip)) => {
                errs.push(format!("step {}: a roll must state its slip_deg ({})", i + 1, slip.to_degrees()))
            }
            (Some(_), None) => errs.push(format!("step {}: a {} has no slip_deg", i + 1, st.action)),
            (None, None) => {}
        }
    }
    let cost = r.steps.iter().fold(0.0, |c, s| c + s.cost);
    let theta = r.steps.last().map_or(0.0, |s| s.theta).to_degrees();
    if plan.totals.rolls != r.rolls || plan.totals.regrasps != r.removes {
        errs.push(format!(
            "totals say {} rolls and {} regrasps; the steps have {} and {}",
            plan.totals.rolls, plan.totals.regrasps, r.rolls, r.removes
        ));
    }
    if !close(plan.totals.cost, cost) {
        errs.push(format!("totals.cost is {}, the replayed steps cost {cost}", plan.totals.cost));
    }
    if !close(plan.achieved_deg, theta) {
        errs.push(format!("achieved_deg is {}, the replay turns the object by {theta}°", plan.achieved_deg));
    }
    let sign = if plan.rotate_deg < 0.0 { -1.0 } else { 1.0 };
    if sign * theta < plan.rotate_deg.abs() - TOLERANCE {
        errs.push(format!(
            "the plan turns the object by {}°, short of {}°",
            super::format_deg(theta),
            super::format_deg(plan.rotate_deg)
        ));
    }
}
