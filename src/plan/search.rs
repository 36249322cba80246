//! A* over (fingers → contact or parked place, object rotation θ), lazily generated.
//!
//! θ is continuous; states are merged on θ rounded to half the median roll turn.
//! Placing a finger can go to any of N contacts, so place moves are generated lazily: expanding
//! a state pushes a single *place cursor* whose key is a lower bound of the cheapest placement
//! (the distance from the parked finger to the nearest finger-centre position, by an R-tree);
//! only when that cursor reaches the front of the queue are the N placements tested. As in the
//! paper, a finger is placed only when the grasp cannot roll further towards the goal, and only
//! where the new grasp (or the grasp left after removing one finger) can roll on towards it;
//! plans are optimal among plans that follow these rules (with `weight` 1).

use super::kinematics::{rot, Kinematics};
use super::{FingerContact, MapSource, Plan, Step, Totals};
use crate::model::Vec2;
use crate::{Error, Result};
use rstar::RTree;
use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};
use std::time::Instant;

/// Most fingers the planner handles.
const MAX_FINGERS: usize = 4;

/// What to plan.
pub struct PlanRequest {
    /// Rotation to achieve, degrees (sign = direction, counter-clockwise positive).
    pub rotate_deg: f64,
    /// Number of fingers F.
    pub fingers: usize,
    /// The initial grasp (contacts of fingers 1, 2, ...); `None` lets the planner choose.
    pub start: Option<Vec<u32>>,
    /// How many candidate starts a multi-source search seeds (the grasps that roll furthest).
    pub seeds: usize,
    /// Use the heuristic (false: plain Dijkstra, for tests).
    pub heuristic: bool,
    /// Give up after this many expansions.
    pub max_expansions: usize,
    /// Heuristic weight w ≥ 1: f = g + w·h. 1 gives optimal plans; larger values search less
    /// and return plans at most w times costlier than optimal.
    pub weight: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Slot {
    Contact(u32),
    Home,
    Lifted(u32, i64),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
struct Key {
    slots: [Slot; MAX_FINGERS],
    theta: i64,
}

#[derive(Clone, Debug)]
struct Node {
    key: Key,
    /// Exact parking places of the free fingers (the key only rounds θ).
    parks: [Vec2; MAX_FINGERS],
    theta: f64,
    g: f64,
    parent: Option<usize>,
    step: Option<Step>,
}

#[derive(PartialEq)]
struct Entry {
    f: f64,
    g: f64,
    node: usize,
    places: bool,
}

impl Eq for Entry {}
impl PartialOrd for Entry {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Entry {
    // Min-heap on f, then deeper (larger g) first, then insertion order: deterministic.
    fn cmp(&self, o: &Self) -> Ordering {
        o.f.total_cmp(&self.f)
            .then(self.g.total_cmp(&o.g))
            .then(o.node.cmp(&self.node))
            .then(self.places.cmp(&o.places))
    }
}

struct Search<'a> {
    kin: &'a Kinematics,
    maps: &'a dyn MapSource,
    fingers: usize,
    goal: f64,
    sign: f64,
    lambda: f64,
    quantum: f64,
    tree: RTree<rstar::primitives::GeomWithData<[f64; 2], u32>>,
    nodes: Vec<Node>,
    best: HashMap<Key, f64>,
    open: BinaryHeap<Entry>,
    useful_memo: std::cell::RefCell<HashMap<[u32; MAX_FINGERS], bool>>,
}

impl Search<'_> {
    fn h(&self, theta: f64) -> f64 {
        self.lambda * (self.goal - self.sign * theta).max(0.0)
    }

    fn contacts(key: &Key, fingers: usize) -> Vec<(usize, u32)> {
        (0..fingers).filter_map(|f| if let Slot::Contact(i) = key.slots[f] { Some((f, i)) } else { None }).collect()
    }

    fn push(
        &mut self,
        parent: Option<usize>,
        slots: [Slot; MAX_FINGERS],
        parks: [Vec2; MAX_FINGERS],
        theta: f64,
        g: f64,
        step: Option<Step>,
    ) {
        let key = Key { slots, theta: (theta / self.quantum).round() as i64 };
        if self.best.get(&key).is_some_and(|&b| b <= g + 1e-12) {
            return;
        }
        self.best.insert(key, g);
        let node = self.nodes.len();
        self.nodes.push(Node { key, parks, theta, g, parent, step });
        self.open.push(Entry { f: g + self.h(theta), g, node, places: false });
    }

    fn listing(&self, slots: &[Slot; MAX_FINGERS]) -> Vec<FingerContact> {
        (0..self.fingers)
            .filter_map(|f| {
                if let Slot::Contact(i) = slots[f] {
                    Some(FingerContact { finger: f + 1, index: i })
                } else {
                    None
                }
            })
            .collect()
    }

    fn expand(&mut self, n: usize) {
        let Node { key, parks, theta, g, .. } = self.nodes[n].clone();
        let touching = Self::contacts(&key, self.fingers);
        let idx: Vec<u32> = touching.iter().map(|c| c.1).collect();
        let sorted = |mut v: Vec<u32>| {
            v.sort_unstable();
            v
        };
        // Can the grasp still roll towards the goal? Fingers are placed only when it cannot
        // (the paper's strategy: re-grasp when rolling reaches a limit of the map).
        let mut blocked = true;
        if touching.len() >= 2 {
            for d in [1, -1] {
                let (dt, slip, cost, next) = self.kin.roll(&idx, d, theta);
                if self.maps.equilibrium(&sorted(next.clone())) {
                    if self.sign * dt > 0.0 {
                        blocked = false;
                    }
                    let mut slots = key.slots;
                    for ((f, _), j) in touching.iter().zip(&next) {
                        slots[*f] = Slot::Contact(*j);
                    }
                    let step = Step {
                        action: "roll".into(),
                        finger: None,
                        contacts: self.listing(&slots),
                        theta_deg: (theta + dt).to_degrees(),
                        cost,
                        slip_deg: Some(slip.to_degrees()),
                    };
                    self.push(Some(n), slots, parks, theta + dt, g + cost, Some(step));
                }
            }
            for &(f, i) in &touching {
                let rest = sorted(idx.iter().copied().filter(|&j| j != i).collect());
                if self.maps.regrasp(&rest, i) {
                    let mut slots = key.slots;
                    slots[f] = Slot::Lifted(i, key.theta);
                    let mut parks = parks;
                    parks[f] = self.kin.lifted(i, theta);
                    let step = Step {
                        action: "remove".into(),
                        finger: Some(f + 1),
                        contacts: self.listing(&slots),
                        theta_deg: theta.to_degrees(),
                        cost: self.kin.radius,
                        slip_deg: None,
                    };
                    self.push(Some(n), slots, parks, theta, g + self.kin.radius, Some(step));
                }
            }
        }
        if blocked && touching.len() < self.maps.fingers() && touching.len() < self.fingers {
            let lb = (0..self.fingers)
                .filter(|&f| !matches!(key.slots[f], Slot::Contact(_)))
                .map(|f| {
                    let p = rot(parks[f], -theta);
                    self.tree
                        .nearest_neighbor(&[p.x, p.y])
                        .map_or(0.0, |q| ((q.geom()[0] - p.x).powi(2) + (q.geom()[1] - p.y).powi(2)).sqrt())
                })
                .fold(f64::INFINITY, f64::min);
            if lb.is_finite() {
                self.open.push(Entry { f: g + lb + self.h(theta), g, node: n, places: true });
            }
        }
    }

    /// Whether `grasp` can roll towards the goal.
    fn rolls_on(&self, grasp: &[u32]) -> bool {
        grasp.len() >= 2
            && [1, -1].into_iter().any(|d| {
                let (dt, _, _, mut next) = self.kin.roll(grasp, d, 0.0);
                next.sort_unstable();
                self.sign * dt > 0.0 && self.maps.equilibrium(&next)
            })
    }

    /// A new grasp is worth placing only if it, or the grasp left after one of its fingers is
    /// removed, can roll towards the goal (every re-grasp must let the rotation go on).
    fn useful(&self, grasp: &[u32]) -> bool {
        let mut key = [u32::MAX; MAX_FINGERS];
        key[..grasp.len()].copy_from_slice(grasp);
        if let Some(&u) = self.useful_memo.borrow().get(&key) {
            return u;
        }
        let u = self.useful_uncached(grasp);
        self.useful_memo.borrow_mut().insert(key, u);
        u
    }

    fn useful_uncached(&self, grasp: &[u32]) -> bool {
        self.rolls_on(grasp)
            || grasp.iter().any(|&rho| {
                let rest: Vec<u32> = grasp.iter().copied().filter(|&i| i != rho).collect();
                self.maps.regrasp(&rest, rho) && self.rolls_on(&rest)
            })
    }

    fn expand_places(&mut self, n: usize) {
        let Node { key, parks, theta, g, .. } = self.nodes[n].clone();
        let idx: Vec<u32> = Self::contacts(&key, self.fingers).iter().map(|c| c.1).collect();
        for f in 0..self.fingers {
            if matches!(key.slots[f], Slot::Contact(_)) {
                continue;
            }
            let from = parks[f];
            for j in 0..self.kin.n() as u32 {
                if idx.contains(&j) {
                    continue;
                }
                let mut t = idx.clone();
                t.push(j);
                t.sort_unstable();
                if !self.maps.equilibrium(&t) || !self.useful(&t) {
                    continue;
                }
                let mut slots = key.slots;
                slots[f] = Slot::Contact(j);
                let cost = (self.kin.centre(j, theta) - from).norm();
                let step = Step {
                    action: "place".into(),
                    finger: Some(f + 1),
                    contacts: self.listing(&slots),
                    theta_deg: theta.to_degrees(),
                    cost,
                    slip_deg: None,
                };
                self.push(Some(n), slots, parks, theta, g + cost, Some(step));
            }
        }
    }
}

/// Plan a rotation over `maps` with the geometry `kin`.
pub fn plan(kin: &Kinematics, maps: &dyn MapSource, req: &PlanRequest) -> Result<Plan> {
    let t0 = Instant::now();
    let fingers = req.fingers;
    if !(2..=MAX_FINGERS).contains(&fingers) {
        return Err(Error::param("--fingers", format!("{fingers} (the planner handles 2..={MAX_FINGERS})")));
    }
    if !req.rotate_deg.is_finite() {
        return Err(Error::param("--rotate", "must be a finite number of degrees"));
    }
    let goal = req.rotate_deg.abs().to_radians();
    let sign = if req.rotate_deg < 0.0 { -1.0 } else { 1.0 };
    let min_turn = kin.merge_turn();
    let tree = RTree::bulk_load(
        kin.q.iter().enumerate().map(|(i, q)| rstar::primitives::GeomWithData::new([q.x, q.y], i as u32)).collect(),
    );
    let mut s = Search {
        kin,
        maps,
        fingers,
        goal,
        sign,
        lambda: if req.heuristic { kin.cost_per_radian() * req.weight.max(1.0) } else { 0.0 },
        quantum: min_turn.max(1e-9),
        tree,
        nodes: Vec::new(),
        best: HashMap::new(),
        open: BinaryHeap::new(),
        useful_memo: Default::default(),
    };
    let starts = match &req.start {
        Some(st) => {
            let mut t = st.clone();
            t.sort_unstable();
            t.dedup();
            if st.len() < 2 || st.len() > fingers || t.len() != st.len() || st.iter().any(|&i| i as usize >= kin.n()) {
                return Err(Error::param(
                    "--start",
                    format!("{st:?}: give 2..={fingers} distinct contact indices below {}", kin.n()),
                ));
            }
            if !maps.equilibrium(&t) {
                return Err(Error::param(
                    "--start",
                    format!("{st:?} is not an equilibrium grasp (not in M{})", st.len()),
                ));
            }
            vec![st.clone()]
        }
        None => seeds(kin, maps, fingers, sign, goal, req.seeds),
    };
    if starts.is_empty() {
        return Err(Error::param("--rotate", "the maps hold no two- or three-finger grasp to start from"));
    }
    for st in &starts {
        let mut slots = [Slot::Home; MAX_FINGERS];
        for (f, &i) in st.iter().enumerate() {
            slots[f] = Slot::Contact(i);
        }
        let parks = std::array::from_fn(|f| if f < fingers { kin.home(f, fingers) } else { Vec2::zeros() });
        s.push(None, slots, parks, 0.0, 0.0, None);
    }
    let mut expansions = 0;
    while let Some(e) = s.open.pop() {
        let node = &s.nodes[e.node];
        if !e.places && s.best.get(&node.key).is_some_and(|&b| b < node.g - 1e-12) {
            continue; // superseded
        }
        if !e.places && s.sign * node.theta >= goal - 1e-9 {
            return Ok(assemble(&s, e.node, req, expansions, t0));
        }
        expansions += 1;
        if expansions > req.max_expansions {
            return Err(Error::param("--rotate", format!("no plan found within {} expansions", req.max_expansions)));
        }
        if e.places {
            s.expand_places(e.node);
        } else {
            s.expand(e.node);
        }
    }
    Err(Error::param(
        "--rotate",
        format!("no plan reaches {}°: the maps allow no such rotation from these starts", req.rotate_deg),
    ))
}

/// The `count` M2 (and M3) grasps that roll furthest in the goal direction without a re-grasp.
fn seeds(kin: &Kinematics, maps: &dyn MapSource, fingers: usize, sign: f64, goal: f64, count: usize) -> Vec<Vec<u32>> {
    let n = kin.n() as u32;
    let mut scored: Vec<(f64, Vec<u32>)> = Vec::new();
    let reach = |start: &[u32]| -> f64 {
        let mut best = 0.0f64;
        for d in [1, -1] {
            let (mut cur, mut theta) = (start.to_vec(), 0.0);
            for _ in 0..n {
                let (dt, _, _, next) = kin.roll(&cur, d, 0.0);
                let mut t = next.clone();
                t.sort_unstable();
                if !maps.equilibrium(&t) {
                    break;
                }
                theta += dt;
                cur = next;
                best = best.max(sign * theta);
                if sign * theta >= goal {
                    break;
                }
            }
        }
        best
    };
    // Fine samplings (on-demand planning) are seeded from a sub-grid of about 1000 contacts.
    let stride = (n as usize).div_ceil(1000).max(1);
    for j in (1..n).step_by(stride) {
        for i in (0..j).step_by(stride) {
            if maps.equilibrium(&[i, j]) {
                scored.push((reach(&[i, j]), vec![i, j]));
            }
        }
    }
    if scored.is_empty() && fingers >= 3 && maps.fingers() >= 3 {
        for k in (2..n).step_by(stride) {
            for j in (1..k).step_by(stride) {
                for i in (0..j).step_by(stride) {
                    if maps.equilibrium(&[i, j, k]) {
                        scored.push((reach(&[i, j, k]), vec![i, j, k]));
                    }
                }
            }
        }
    }
    scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
    let keep = if count == 0 { scored.len() } else { count };
    scored.into_iter().take(keep).map(|s| s.1).collect()
}

fn assemble(s: &Search<'_>, goal_node: usize, req: &PlanRequest, expansions: usize, t0: Instant) -> Plan {
    let mut steps = Vec::new();
    let mut n = goal_node;
    while let Some(p) = s.nodes[n].parent {
        steps.push(s.nodes[n].step.clone().expect("non-root nodes have a step"));
        n = p;
    }
    steps.reverse();
    let start = s.listing(&s.nodes[n].key.slots);
    let totals = Totals {
        regrasps: steps.iter().filter(|st| st.action == "remove").count(),
        rolls: steps.iter().filter(|st| st.action == "roll").count(),
        cost: steps.iter().map(|st| st.cost).sum(),
    };
    Plan {
        n: s.kin.n(),
        fingers: s.fingers,
        rotate_deg: req.rotate_deg,
        achieved_deg: s.nodes[goal_node].theta.to_degrees(),
        start,
        steps,
        totals,
        search: serde_json::json!({"expansions": expansions, "states": s.nodes.len(), "seconds": t0.elapsed().as_secs_f64(),
            "cost_per_radian_bound": s.lambda}),
    }
}
