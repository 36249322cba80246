//! `gaitmap validate-plan`: an independent replay of a plan against the maps and the kinematics.

use super::kinematics::Kinematics;
use super::{MapSource, Plan};

/// Replay `plan`; returns the list of problems found (empty: the plan is valid).
pub fn validate(plan: &Plan, kin: &Kinematics, maps: &dyn MapSource) -> Vec<String> {
    let mut errs = Vec::new();
    let n = kin.n();
    if plan.n != n {
        errs.push(format!("plan is for {} contacts, the maps have {n}", plan.n));
        return errs;
    }
    let fingers = plan.fingers;
    let mut at: Vec<Option<u32>> = vec![None; fingers + 1]; // index by label
    let mut parked: Vec<crate::model::Vec2> =
        (0..=fingers).map(|f| if f == 0 { Default::default() } else { kin.home(f - 1, fingers) }).collect();
    for c in &plan.start {
        if c.finger == 0 || c.finger > fingers || c.index as usize >= n || at[c.finger].is_some() {
            errs.push(format!("start: bad finger contact {c:?}"));
            return errs;
        }
        at[c.finger] = Some(c.index);
    }
    let tuple = |at: &[Option<u32>]| {
        let mut t: Vec<u32> = at.iter().flatten().copied().collect();
        t.sort_unstable();
        t
    };
    if !maps.equilibrium(&tuple(&at)) {
        errs.push(format!("start grasp {:?} is not in M{}", tuple(&at), plan.start.len()));
    }
    let (mut theta, mut cost, mut rolls, mut removes) = (0.0f64, 0.0, 0, 0);
    let close = |a: f64, b: f64, what: &str, i: usize, errs: &mut Vec<String>| {
        if (a - b).abs() > 1e-6 * (1.0 + a.abs().max(b.abs())) {
            errs.push(format!("step {}: {what} is {a}, replay gives {b}", i + 1));
        }
    };
    for (i, st) in plan.steps.iter().enumerate() {
        match st.action.as_str() {
            "roll" => {
                let touching: Vec<(usize, u32)> = (1..=fingers).filter_map(|f| at[f].map(|c| (f, c))).collect();
                let idx: Vec<u32> = touching.iter().map(|t| t.1).collect();
                let d = match st.contacts.iter().find(|c| c.finger == touching.first().map_or(0, |t| t.0)) {
                    Some(c) if c.index == kin.step(idx[0], 1) => 1,
                    Some(c) if c.index == kin.step(idx[0], -1) => -1,
                    _ => {
                        errs.push(format!("step {}: a roll must move every contact by the same ±1", i + 1));
                        return errs;
                    }
                };
                let (dt, _, c, next) = kin.roll(&idx, d, theta);
                let want: Vec<(usize, u32)> = touching.iter().map(|t| t.0).zip(next.iter().copied()).collect();
                let got: Vec<(usize, u32)> = st.contacts.iter().map(|c| (c.finger, c.index)).collect();
                if want != got {
                    errs.push(format!(
                        "step {}: roll contacts {got:?}, every finger moving by {d} gives {want:?}",
                        i + 1
                    ));
                    return errs;
                }
                if touching.len() < 2 {
                    errs.push(format!("step {}: rolling needs at least two fingers", i + 1));
                }
                for (f, j) in want {
                    at[f] = Some(j);
                }
                if !maps.equilibrium(&tuple(&at)) {
                    errs.push(format!("step {}: rolled grasp {:?} is not in M{}", i + 1, tuple(&at), touching.len()));
                }
                theta += dt;
                close(st.cost, c, "roll cost", i, &mut errs);
                rolls += 1;
            }
            "place" => {
                let Some(f) = st.finger.filter(|&f| (1..=fingers).contains(&f) && at[f].is_none()) else {
                    errs.push(format!("step {}: place needs a free finger", i + 1));
                    return errs;
                };
                let Some(c) = st.contacts.iter().find(|c| c.finger == f) else {
                    errs.push(format!("step {}: placed finger {f} is not listed in contact", i + 1));
                    return errs;
                };
                let d = (kin.centre(c.index, theta) - parked[f]).norm();
                at[f] = Some(c.index);
                let k = at.iter().flatten().count();
                if !maps.equilibrium(&tuple(&at)) {
                    errs.push(format!(
                        "step {}: grasp {:?} after placing finger {f} is not in M{k}",
                        i + 1,
                        tuple(&at)
                    ));
                }
                close(st.cost, d, "place cost", i, &mut errs);
            }
            "remove" => {
                let Some(f) = st.finger.filter(|&f| (1..=fingers).contains(&f) && at[f].is_some()) else {
                    errs.push(format!("step {}: remove needs a finger in contact", i + 1));
                    return errs;
                };
                let rho = at[f].expect("checked");
                at[f] = None;
                let rest = tuple(&at);
                if !maps.regrasp(&rest, rho) {
                    errs.push(format!(
                        "step {}: removing finger {f} from contact {rho} is not in D{} (rest {rest:?})",
                        i + 1,
                        rest.len() + 1
                    ));
                }
                parked[f] = kin.lifted(rho, theta);
                close(st.cost, kin.radius, "remove cost", i, &mut errs);
                removes += 1;
            }
            other => errs.push(format!("step {}: unknown action '{other}'", i + 1)),
        }
        let listed: Vec<(usize, u32)> = st.contacts.iter().map(|c| (c.finger, c.index)).collect();
        let actual: Vec<(usize, u32)> = (1..=fingers).filter_map(|f| at[f].map(|c| (f, c))).collect();
        if listed != actual {
            errs.push(format!("step {}: contacts listed {listed:?}, replay has {actual:?}", i + 1));
        }
        close(st.theta_deg, theta.to_degrees(), "theta_deg", i, &mut errs);
        cost += st.cost;
    }
    if plan.totals.rolls != rolls || plan.totals.regrasps != removes {
        errs.push(format!(
            "totals say {} rolls and {} regrasps; the steps have {rolls} and {removes}",
            plan.totals.rolls, plan.totals.regrasps
        ));
    }
    if (plan.totals.cost - cost).abs() > 1e-6 * (1.0 + cost) {
        errs.push(format!("totals.cost {} differs from the sum of step costs {cost}", plan.totals.cost));
    }
    let sign = if plan.rotate_deg < 0.0 { -1.0 } else { 1.0 };
    if sign * theta.to_degrees() < plan.rotate_deg.abs() - 1e-6 {
        errs.push(format!("the plan turns the object by {:.3}°, short of {}°", theta.to_degrees(), plan.rotate_deg));
    }
    errs
}
