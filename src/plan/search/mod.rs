//! A* over (fingers → contact or parked place, object rotation θ), lazily generated.
//!
//! θ is continuous. A state is dropped only when another state of the same configuration
//! dominates it exactly ([`Search::dominates`]), so with `weight` 1 the plan is optimal (under
//! the rules below). Runs of rolls with no other choice are taken in one step ([`Search::walk`]).
//! Placing a finger can go to any of N contacts, so place moves are generated lazily: expanding
//! a state pushes a single *place cursor* keyed by its cheapest placement. The contacts a
//! placement may use from a grasp (the new grasp in M_{k+1} and useful) depend only on the
//! grasp, so they are found once per grasp and kept; only the costs are per state. Only when
//! the cursor reaches the front of the queue are its placements pushed. As in the
//! paper, a finger is placed only when the grasp cannot roll further towards the goal, and only
//! where the new grasp (or the grasp left after removing one finger) can roll on towards it;
//! plans are optimal among plans that follow these rules (with `weight` 1).
//!
//! The search is bounded by expansions and by memory: before any of its tables grows, the bytes
//! it would then hold (node table, open list, label table, memos, the map source's cache) are
//! compared with `max_memory`. Running out of either budget is [`Error::Search`] with
//! `exhausted: true` (a plan may exist; a larger `weight` finds one with less search); an empty
//! open list is `exhausted: false` (no plan exists from these starts under these rules).

mod reach;

use super::bound::Bounds;
use super::kinematics::{rot, Kinematics};
use super::{format_deg, format_reached_deg, table_bytes, Action, FingerContact, MapSource, Plan, Step, Totals};
use crate::model::Vec2;
use crate::{Error, Result};
use reach::Reach;
use rustc_hash::FxHashMap as HashMap;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::mem::size_of;
use std::sync::atomic::{AtomicBool, Ordering as AtomicOrdering};
use std::time::Instant;

/// Most fingers the planner handles.
const MAX_FINGERS: usize = 4;

/// Largest |rotation| accepted, degrees (100 turns): far beyond any plan the budgets allow, so
/// a larger value is a typo (or radians mistaken for degrees: no bound can catch those).
pub const MAX_ROTATE_DEG: f64 = 36_000.0;

/// How close to the requested rotation a plan must come, radians (the goal test).
pub(in crate::plan) const GOAL_TOLERANCE: f64 = 1e-9;

/// Default memory budget of the search, bytes: 4 GiB, well under a 16–24 GB machine's RAM and
/// about 10 million states at ~400 bytes each.
pub const DEFAULT_MAX_MEMORY: usize = 4 << 30;

/// What an optimal plan minimises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Objective {
    /// The distance the finger centres travel (SPEC §4's cost).
    Distance,
    /// The number of re-grasps (removals) first, then the distance among plans with that many.
    Regrasps,
}

impl Objective {
    /// The name on the command line and in the plan's search statistics.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Distance => "distance",
            Objective::Regrasps => "regrasps",
        }
    }
}

/// What to plan.
pub struct PlanRequest<'a> {
    /// Rotation to achieve, degrees (sign = direction, counter-clockwise positive); finite,
    /// beyond [`GOAL_TOLERANCE`] (in radians) and |rotate_deg| ≤ [`MAX_ROTATE_DEG`].
    pub rotate_deg: f64,
    /// Number of fingers F: 2..=4 and at most the maps' K.
    pub fingers: usize,
    /// The initial grasp (contacts of fingers 1, 2, ...); `None` lets the planner choose.
    pub start: Option<Vec<u32>>,
    /// How many candidate starts a multi-source search seeds: this many grasps that roll
    /// furthest, and as many from distinct strips (0: every grasp).
    pub seeds: usize,
    /// Use the heuristic (false: plain Dijkstra, for tests).
    pub heuristic: bool,
    /// Give up after this many expansions (≥ 1).
    pub max_expansions: usize,
    /// Give up before the search's tables would hold more than this many bytes (≥ 1).
    pub max_memory: usize,
    /// Heuristic weight w ≥ 1: f = g + w·h. 1 gives optimal plans; larger values search less
    /// and return plans at most w times costlier than optimal.
    pub weight: f64,
    /// What an optimal plan minimises.
    pub objective: Objective,
    /// Polled once per expansion, per seed grasp and per grasp the feasibility pass visits: when set, planning stops with
    /// [`Error::Interrupted`] (the CLI passes its Ctrl-C flag).
    pub interrupt: Option<&'a AtomicBool>,
    /// Called every [`PROGRESS_EVERY`] expansions with where the search stands (the CLI draws a
    /// spinner from it).
    pub progress: Option<&'a dyn Fn(&SearchProgress)>,
}

/// Expansions between two [`PlanRequest::progress`] reports.
pub const PROGRESS_EVERY: usize = 1 << 14;

/// Where a search stands.
#[derive(Clone, Debug)]
pub struct SearchProgress {
    /// Expansions so far.
    pub expansions: usize,
    /// States stored.
    pub states: usize,
    /// Bytes its tables hold, as counted against the memory budget.
    pub memory_bytes: usize,
    /// The furthest rotation towards the goal of any expanded state, degrees.
    pub turned_deg: f64,
    /// f of the state being expanded: with weight 1 and the distance objective, a lower bound
    /// on the optimal plan's cost.
    pub f: f64,
}

impl PlanRequest<'_> {
    fn interrupted(&self) -> bool {
        self.interrupt.is_some_and(|f| f.load(AtomicOrdering::Relaxed))
    }

    /// Every parameter in range, against maps of `n` contacts and up to `k` fingers.
    fn check(&self, n: usize, k: usize) -> Result<()> {
        let f = self.fingers;
        if !(2..=MAX_FINGERS).contains(&f) {
            return Err(Error::param("--fingers", format!("{f} (the planner handles 2..={MAX_FINGERS})")));
        }
        if f > k {
            return Err(Error::param(
                "--fingers",
                format!("{f}, but the maps go up to K = {k} fingers (generate them with --fingers {f})"),
            ));
        }
        let r = self.rotate_deg;
        if !(r.is_finite() && r != 0.0 && r.abs() <= MAX_ROTATE_DEG) {
            // Six digits would show 36000.0000001 as the allowed 36000.
            let shown = if format_deg(r).parse::<f64>().is_ok_and(|v| v.abs() <= MAX_ROTATE_DEG && v != 0.0) {
                format!("{r:e}")
            } else {
                format_deg(r)
            };
            return Err(Error::param(
                "--rotate",
                format!("{shown} (give a non-zero number of degrees within ±{MAX_ROTATE_DEG})"),
            ));
        }
        if r.abs().to_radians() <= GOAL_TOLERANCE {
            // The start itself would meet the goal: an empty plan would answer nothing asked.
            return Err(Error::param(
                "--rotate",
                format!(
                    "{}° is within the planner's goal tolerance ({GOAL_TOLERANCE:e} rad = {}°): \
                     every grasp already achieves it; give a larger rotation",
                    format_deg(r),
                    format_deg(GOAL_TOLERANCE.to_degrees())
                ),
            ));
        }
        if !(self.weight.is_finite() && self.weight >= 1.0) {
            return Err(Error::param(
                "--weight",
                format!("{} (must be a finite number ≥ 1)", crate::model::domain::show(self.weight)),
            ));
        }
        if self.max_expansions == 0 {
            return Err(Error::param("--max-expansions", "0 (must be at least 1)"));
        }
        if self.max_memory == 0 {
            return Err(Error::param("--max-memory", "0 (must be at least 1 byte)"));
        }
        if let Some(st) = &self.start {
            let mut t = st.clone();
            t.sort_unstable();
            t.dedup();
            if st.len() < 2 || st.len() > f || t.len() != st.len() || st.iter().any(|&i| i as usize >= n) {
                return Err(Error::param(
                    "--start",
                    format!("{}: give 2..={f} distinct contact indices below {n}", list(st)),
                ));
            }
        }
        Ok(())
    }
}

/// Indices as the user types them: "3,17,40".
fn list(indices: &[u32]) -> String {
    indices.iter().map(u32::to_string).collect::<Vec<_>>().join(",")
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Slot {
    Contact(u32),
    /// Off the object, at the state's `parks` entry (home, or where it was lifted).
    Free,
}

/// What each finger does in a state: the search's configuration.
type Slots = [Slot; MAX_FINGERS];

/// How a state was reached from its parent.
#[derive(Clone, Copy, Debug)]
enum How {
    Start,
    /// `rolls` rolls in direction `d` ([`Search::walk`]).
    Walk {
        d: i32,
        rolls: u32,
    },
    Place {
        finger: u8,
        cost: f64,
    },
    Remove {
        finger: u8,
    },
}

#[derive(Clone, Debug)]
struct Node {
    slots: Slots,
    /// Where the free fingers wait, in the world frame.
    parks: [Vec2; MAX_FINGERS],
    /// The same in the object's frame at this state's θ (they stay put in the world, so this
    /// changes as the object turns), for dominance.
    local: [Vec2; MAX_FINGERS],
    theta: f64,
    g: f64,
    parent: u32,
    how: How,
    /// Removals on the way here.
    regrasps: u32,
    /// Dominated by a later state of the same configuration ([`Search::dominates`]).
    dead: bool,
}

/// How far behind in rotation a state may be and still dominate, radians: rolls out and back
/// again sum to the start's θ only up to rounding, and such a copy must not survive as "further"
/// by an ulp. The goal test allows [`GOAL_TOLERANCE`].
const THETA_TOLERANCE: f64 = 1e-12;

/// A kept state of a configuration, with what [`Search::dominates`] compares first inline (so
/// that most comparisons need not load the node).
#[derive(Clone, Copy, Debug)]
struct Label {
    /// Rotation towards the goal.
    t: f64,
    g: f64,
    regrasps: u32,
    node: u32,
}

/// [`Node::parent`] of a start.
const NO_PARENT: u32 = u32::MAX;

#[derive(PartialEq)]
struct Entry {
    /// Re-grasps so far under [`Objective::Regrasps`] (compared before `f`), else 0.
    major: u32,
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
    // Min-heap on (major, f), then deeper (larger g) first, then insertion order: deterministic.
    fn cmp(&self, o: &Self) -> Ordering {
        o.major
            .cmp(&self.major)
            .then(o.f.total_cmp(&self.f))
            .then(self.g.total_cmp(&o.g))
            .then(o.node.cmp(&self.node))
            .then(self.places.cmp(&o.places))
    }
}

struct Search<'a> {
    kin: &'a Kinematics,
    maps: &'a dyn MapSource,
    fingers: usize,
    objective: Objective,
    goal: f64,
    /// The roll direction d that turns the object towards the goal ([`towards`]).
    towards: i32,
    sign: f64,
    lambda: f64,
    /// Weighted λ_{≥k} (the least λ_j over j ≥ k fingers rolling), by k.
    lambda_from: Vec<f64>,
    /// Weighted μ = min(λ'₂, λ₃, …): what every run of rolls after a re-grasp costs at least
    /// per radian, the removal before it included (docs/PLANNER.md).
    mu: f64,
    /// Weighted λ'₂ ([`Bounds::runs_after_regrasp`]).
    after_regrasp: f64,
    /// Weighted r: what a plan that lifts a finger pays at least besides its rolls.
    lift: f64,
    /// How far ahead in rotation [`Self::push`] looks for a state that dominates a new one.
    window: f64,
    /// The contacts a finger may be placed on from each grasp (in M_{k+1} and useful), by the
    /// grasp's sorted contacts: they do not depend on the state, only the costs do.
    placements: HashMap<[u32; MAX_FINGERS], Vec<u32>>,
    /// Heap bytes of those lists.
    placement_bytes: usize,
    nodes: Vec<Node>,
    /// The undominated states of each configuration, sorted by rotation towards the goal.
    best: HashMap<Slots, Vec<Label>>,
    /// Heap bytes of those lists.
    label_bytes: usize,
    open: BinaryHeap<Entry>,
    useful_memo: std::cell::RefCell<HashMap<[u32; MAX_FINGERS], bool>>,
    max_memory: usize,
    /// Set when a table would have grown past `max_memory`; the search then stops.
    out_of_memory: bool,
    /// The furthest rotation towards the goal of any expanded state, radians.
    furthest: f64,
    /// Whether [`Self::reach`] found that a plan exists.
    plan_exists: bool,
}

/// The capacity a container of `len` items and `capacity` would have after one more insertion
/// (`grow`), or now.
fn grown(len: usize, capacity: usize, grow: bool) -> usize {
    if grow && len >= capacity {
        (2 * capacity).max(4)
    } else {
        capacity
    }
}

impl<'a> Search<'a> {
    fn new(kin: &'a Kinematics, maps: &'a dyn MapSource, req: &PlanRequest<'_>, bounds: &Bounds) -> Self {
        let (by_k, after_regrasp) = (&bounds.by_k, bounds.runs_after_regrasp);
        let w = if req.heuristic { req.weight } else { 0.0 };
        let lambda = by_k.iter().copied().fold(f64::INFINITY, f64::min);
        let least_from = |k: usize| by_k.iter().skip(k).copied().fold(f64::INFINITY, f64::min);
        let lambda_from: Vec<f64> = (0..=MAX_FINGERS).map(|k| least_from(k.max(2)).min(f64::MAX) * w).collect();
        // No roll towards the goal at all: no plan exists, and the reach pass says so first.
        let mu = after_regrasp.min(least_from(3));
        let mu = if mu.is_finite() { mu } else { lambda };
        Search {
            kin,
            maps,
            fingers: req.fingers,
            objective: req.objective,
            towards: towards(if req.rotate_deg < 0.0 { -1.0 } else { 1.0 }),
            goal: req.rotate_deg.abs().to_radians(),
            sign: if req.rotate_deg < 0.0 { -1.0 } else { 1.0 },
            lambda: lambda * w,
            lambda_from,
            mu: mu * w,
            after_regrasp: after_regrasp.min(f64::MAX) * w,
            lift: kin.radius * w,
            window: 4.0 * kin.median_turn(),
            placements: HashMap::default(),
            placement_bytes: 0,
            nodes: Vec::new(),
            best: HashMap::default(),
            label_bytes: 0,
            open: BinaryHeap::new(),
            useful_memo: Default::default(),
            max_memory: req.max_memory,
            out_of_memory: false,
            furthest: 0.0,
            plan_exists: false,
        }
    }

    /// The heuristic for a state with `k` fingers on the object at rotation `theta`. The rest of
    /// a plan rolls through the rotation left, ρ, at no less than λ per radian. A plan that
    /// lifts no finger rolls only with k or more (placements add fingers): at least λ_{≥k}·ρ.
    /// One that lifts a finger pays r for it besides: at least r + λ·ρ. So h = min of the two,
    /// which is consistent (each move pays at least the drop in h).
    ///
    /// Runs of rolls after a re-grasp cost at least μ per radian, so h is at least μ·ρ less
    /// what the grasp's own run of rolls may save: nothing if it cannot roll towards the goal
    /// (`rolls`), else at most (μ − λ₂)·ρ* with ρ* = r / (λ'₂ − λ₂), since that run costs both
    /// λ₂·T and λ'₂·T − r at least. A grasp of one finger owes its next run no removal: μ·ρ − r.
    fn h(&self, k: usize, theta: f64, rolls: impl FnOnce() -> bool) -> f64 {
        let rho = (self.goal - self.sign * theta).max(0.0);
        if rho == 0.0 {
            return 0.0;
        }
        let lifts = (self.lambda_from[k] * rho).min(self.lift + self.lambda * rho);
        let own_run = match k {
            0 | 1 => self.lift,
            // λ_{≥2} is λ₂ here, since μ ≤ λ₃.
            2 if self.mu > self.lambda_from[2] && rolls() => {
                let star = self.lift / (self.after_regrasp - self.lambda_from[2]);
                (self.mu - self.lambda_from[2]) * rho.min(star)
            }
            _ => 0.0,
        };
        lifts.max(self.mu * rho - own_run)
    }

    fn contacts(slots: &Slots, fingers: usize) -> Vec<(usize, u32)> {
        (0..fingers).filter_map(|f| if let Slot::Contact(i) = slots[f] { Some((f, i)) } else { None }).collect()
    }

    /// Bytes the search holds: every table by its capacity (what is allocated), as it would be
    /// after one more insertion into each if `grow`.
    fn memory(&self, grow: bool) -> usize {
        let (nodes, open, best) = (&self.nodes, &self.open, &self.best);
        let memo = self.useful_memo.borrow();
        grown(nodes.len(), nodes.capacity(), grow) * size_of::<Node>()
            + grown(open.len(), open.capacity(), grow) * size_of::<Entry>()
            + table_bytes(grown(best.len(), best.capacity(), grow), size_of::<(Slots, Vec<Label>)>())
            + self.label_bytes
            + table_bytes(memo.capacity(), size_of::<([u32; MAX_FINGERS], bool)>())
            + table_bytes(self.placements.capacity(), size_of::<([u32; MAX_FINGERS], Vec<u32>)>())
            + self.placement_bytes
            + self.maps.memory_bytes()
    }

    /// Whether one more state fits the memory budget; once it does not, the search stops.
    fn room(&mut self) -> bool {
        if !self.out_of_memory && self.memory(true) > self.max_memory {
            self.out_of_memory = true;
        }
        !self.out_of_memory
    }

    /// Whether state `a` is at least as good as a state `b` of the same configuration: it has
    /// turned at least as far towards the goal, and costs less by at least the distance between
    /// the two states' parking places in the object's frame. Every plan from `b` can then be made
    /// from `a` with the same moves: rolls and removals cost the same at any rotation, the goal
    /// comes no later, and by the triangle inequality the first placement of each free finger
    /// costs at most that distance more. (So `b` is never needed: the search stays exact.) Under
    /// [`Objective::Regrasps`], fewer re-grasps so far also dominates.
    fn dominates(&self, a: &Node, b: &Node) -> bool {
        let free = |n: &Node| Small::of((0..self.fingers as u32).filter(|&f| n.slots[f as usize] == Slot::Free));
        let fb = free(b);
        let moved: f64 = if fb.len == 1 {
            // Fingers are alike once off their homes: match the one free finger of each.
            (a.local[free(a).v[0] as usize] - b.local[fb.v[0] as usize]).norm()
        } else {
            fb.as_slice().iter().map(|&f| (a.local[f as usize] - b.local[f as usize]).norm()).sum()
        };
        let cheaper = a.g + moved <= b.g + 1e-12;
        self.sign * a.theta >= self.sign * b.theta - THETA_TOLERANCE
            && match self.objective {
                Objective::Distance => cheaper,
                Objective::Regrasps => a.regrasps < b.regrasps || (a.regrasps == b.regrasps && cheaper),
            }
    }

    /// The configuration under which states are compared: with at most one finger free, which
    /// finger holds which contact does not matter (fingers are alike, and the free one, if any,
    /// is matched by [`Self::dominates`]), so the contacts are sorted.
    /// (`on`: the contacts of `slots`, [`Self::grasp`].)
    fn key(&self, slots: &Slots, on: &Small) -> Slots {
        if self.fingers - on.len > 1 {
            return *slots;
        }
        let mut key = [Slot::Free; MAX_FINGERS];
        for (k, &i) in key.iter_mut().zip(ascending(on.as_slice()).as_slice()) {
            *k = Slot::Contact(i);
        }
        key
    }

    /// The contacts of `slots`, in finger order (without allocating: this is on the hot path).
    fn grasp(&self, slots: &Slots) -> Small {
        Small::of(slots[..self.fingers].iter().filter_map(|s| if let Slot::Contact(i) = *s { Some(i) } else { None }))
    }

    /// What [`Self::dominates`] needs of the costs (g, re-grasps so far) of `a` and `b`, before
    /// the parking places.
    fn may_dominate(&self, (ga, ra): (f64, u32), (gb, rb): (f64, u32)) -> bool {
        match self.objective {
            Objective::Distance => ga <= gb + 1e-12,
            Objective::Regrasps => ra < rb || (ra == rb && ga <= gb + 1e-12),
        }
    }

    /// The part of a state's key compared before f.
    fn major(&self, n: &Node) -> u32 {
        match self.objective {
            Objective::Distance => 0,
            Objective::Regrasps => n.regrasps,
        }
    }

    /// Add the state `b` unless a kept state of its configuration dominates it (looking
    /// [`Self::window`] ahead in rotation); kept states it dominates (as far behind) are dropped.
    fn push(&mut self, b: Node) {
        let t = self.sign * b.theta;
        let on = self.grasp(&b.slots);
        let key = self.key(&b.slots, &on);
        let labels = self.best.get(&key).map_or(&[][..], Vec::as_slice);
        // Candidates within the tolerance of `dominates` on either side of t.
        let from = labels.partition_point(|l| l.t < t - THETA_TOLERANCE);
        if labels[from..].iter().take_while(|l| l.t <= t + self.window).any(|l| {
            self.may_dominate((l.g, l.regrasps), (b.g, b.regrasps)) && self.dominates(&self.nodes[l.node as usize], &b)
        }) {
            return;
        }
        let to = labels.partition_point(|l| l.t <= t + THETA_TOLERANCE);
        let dropped: Vec<usize> = (0..to)
            .rev()
            .take_while(|&i| labels[i].t >= t - self.window)
            .filter(|&i| {
                let l = labels[i];
                self.may_dominate((b.g, b.regrasps), (l.g, l.regrasps))
                    && self.dominates(&b, &self.nodes[l.node as usize])
            })
            .collect();
        if !self.room() {
            return;
        }
        let node = self.nodes.len() as u32;
        let labels = self.best.entry(key).or_default();
        let capacity = labels.capacity();
        // `dropped` is in descending order, so each removal leaves the later indices valid.
        for &i in &dropped {
            self.nodes[labels.remove(i).node as usize].dead = true;
        }
        let at = labels.partition_point(|l| l.t < t);
        labels.insert(at, Label { t, g: b.g, regrasps: b.regrasps, node });
        self.label_bytes = self.label_bytes + labels.capacity() * size_of::<Label>() - capacity * size_of::<Label>();
        self.open.push(Entry {
            major: self.major(&b),
            f: b.g + self.h(on.len, b.theta, || self.rolls_on(on.as_slice())),
            g: b.g,
            node: node as usize,
            places: false,
        });
        self.nodes.push(b);
    }

    /// A state reached from node `parent`.
    fn child(&self, parent: usize, slots: Slots, parks: [Vec2; MAX_FINGERS], theta: f64, g: f64, how: How) -> Node {
        let local = std::array::from_fn(|f| if slots[f] == Slot::Free { rot(parks[f], -theta) } else { Vec2::zeros() });
        let regrasps = self.nodes[parent].regrasps + matches!(how, How::Remove { .. }) as u32;
        Node { slots, parks, local, theta, g, parent: parent as u32, how, regrasps, dead: false }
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

    /// One state for each start grasp, fingers 1, 2, ... on its contacts, the others at home.
    fn seed(&mut self, starts: &[Vec<u32>]) {
        let fingers = self.fingers;
        for st in starts {
            let mut slots = [Slot::Free; MAX_FINGERS];
            for (f, &i) in st.iter().enumerate() {
                slots[f] = Slot::Contact(i);
            }
            let parks = std::array::from_fn(|f| if f < fingers { self.kin.home(f, fingers) } else { Vec2::zeros() });
            self.push(Node {
                slots,
                parks,
                local: parks,
                theta: 0.0,
                g: 0.0,
                parent: NO_PARENT,
                how: How::Start,
                regrasps: 0,
                dead: false,
            });
        }
    }

    /// The A* loop: the goal node and the number of expansions, or why there is none.
    fn run(&mut self, req: &PlanRequest<'_>, start: &StartInfo) -> Result<(usize, usize)> {
        let mut expansions = 0;
        loop {
            if self.out_of_memory {
                let what = format!("--max-memory {}", format_bytes(self.max_memory));
                return Err(self.exhausted(&what, expansions, req));
            }
            let Some(e) = self.open.pop() else {
                return Err(self.impossible(req, start));
            };
            let node = &self.nodes[e.node];
            if node.dead {
                // Superseded; so are its placements (the state that dominates it has them too,
                // each costlier by at most the distance between their parking places, which
                // its lower cost covers).
                continue;
            }
            if !e.places && self.sign * node.theta >= self.goal - GOAL_TOLERANCE {
                return Ok((e.node, expansions));
            }
            if req.interrupted() {
                return Err(Error::Interrupted);
            }
            if expansions == req.max_expansions {
                return Err(self.exhausted(&format!("--max-expansions {}", req.max_expansions), expansions, req));
            }
            expansions += 1;
            self.furthest = self.furthest.max(self.sign * node.theta);
            if let Some(report) = req.progress.filter(|_| expansions % PROGRESS_EVERY == 0) {
                report(&SearchProgress {
                    expansions,
                    states: self.nodes.len(),
                    memory_bytes: self.memory(false),
                    turned_deg: self.furthest.to_degrees(),
                    f: e.f,
                });
            }
            if e.places {
                self.expand_places(e.node);
            } else {
                self.expand(e.node);
            }
        }
    }

    /// The search stopped at a budget: a plan may exist.
    fn exhausted(&self, budget: &str, expansions: usize, req: &PlanRequest<'_>) -> Error {
        let exists = if self.plan_exists {
            "a plan exists (a chain of moves reaches the goal)"
        } else {
            "a plan may still exist"
        };
        // The weight only shortens the distance part of the search: under the re-grasp
        // objective every plan with fewer re-grasps is still searched first.
        let advice = match self.objective {
            Objective::Regrasps => {
                "try --objective distance with --weight 1.5 (no fewest-re-grasps guarantee)".to_string()
            }
            Objective::Distance if req.weight >= 1.5 => {
                format!("try a --weight above {} (less search, plans at most that many times costlier)", req.weight)
            }
            Objective::Distance => {
                "try --weight 1.5 (or more: less search, plans at most that many times costlier)".into()
            }
        };
        Error::Search {
            exhausted: true,
            msg: format!(
                "no plan found within {budget}: stopped after {expansions} expansions holding {} states \
                 (~{}), having turned the object {}° of {}°; {exists}: {advice}, or raise \
                 --max-expansions / --max-memory",
                self.nodes.len(),
                format_bytes(self.memory(false)),
                format_reached_deg(self.sign * self.furthest.to_degrees()),
                format_deg(req.rotate_deg),
            ),
        }
    }

    /// No chain of moves from the starts reaches the goal ([`Self::reach`]), or the open list
    /// emptied: every state reachable from the starts was expanded.
    fn impossible(&self, req: &PlanRequest<'_>, start: &StartInfo) -> Error {
        let from = match &req.start {
            Some(st) => format!("the start {}", list(st)),
            None => format!("these {} start grasps", start.seeded),
        };
        let more = if req.start.is_none() && start.seeded < start.candidates {
            format!(" (--seeds 0 searches from all {} start grasps)", start.candidates)
        } else {
            String::new()
        };
        Error::Search {
            exhausted: false,
            msg: format!(
                "no plan exists: a rotation of {}° is impossible from {from} under the search rules \
                 (no chain of moves from them reaches it; the furthest the object turns is {}°){more}",
                format_deg(req.rotate_deg),
                format_reached_deg(self.sign * self.furthest.to_degrees()),
            ),
        }
    }

    fn expand(&mut self, n: usize) {
        let touching = Self::contacts(&self.nodes[n].slots, self.fingers);
        // Can the grasp still roll towards the goal? Fingers are placed only when it cannot
        // (the paper's strategy: re-grasp when rolling reaches a limit of the map).
        let mut blocked = true;
        if touching.len() >= 2 {
            blocked = !self.walk(n, &touching, self.towards);
            self.walk(n, &touching, -self.towards);
            self.expand_removes(n, &touching);
        }
        if blocked && self.may_place(touching.len()) {
            self.push_place_cursor(n);
        }
    }

    /// Whether a grasp of `k` fingers leaves a finger to place, and the maps a grasp to test.
    fn may_place(&self, k: usize) -> bool {
        k < self.maps.fingers() && k < self.fingers
    }

    /// The roll of `grasp` in direction `d` at rotation `theta` if the search may take it: no
    /// finger counter-turns and the new grasp is in M_k.
    fn roll(&self, grasp: &[u32], d: i32, theta: f64) -> Option<(f64, f64, f64, Vec<u32>)> {
        roll_in(self.kin, self.maps, grasp, d, theta)
    }

    /// Whether D_k lets a finger of `grasp` lift off.
    fn removable(&self, grasp: &[u32]) -> bool {
        let all = ascending(grasp);
        (0..all.len).any(|x| {
            let mut rest = all;
            rest.remove(x);
            self.maps.regrasp(rest.as_slice(), all.v[x])
        })
    }

    /// Roll node `n`'s grasp in direction `d` up to the next state where the search has a choice
    /// other than rolling on, and push that state; whether a first roll was possible.
    ///
    /// The states passed over can only roll on or back: no finger may lift off there (D_k),
    /// none is the goal, and none is blocked (a placement needs the grasp unable to roll towards
    /// the goal, and each can, onwards or back the way it came). Rolling back returns to a state
    /// already reached more cheaply, so skipping them loses no plan. A walk away from the goal
    /// that meets no such state is a dead end and pushes nothing. Walks stop after N rolls.
    fn walk(&mut self, n: usize, touching: &[(usize, u32)], d: i32) -> bool {
        let Node { mut slots, parks, theta: mut th, mut g, .. } = self.nodes[n];
        let towards = d == self.towards;
        let mut cur: Vec<u32> = touching.iter().map(|c| c.1).collect();
        let Some(mut next) = self.roll(&cur, d, th) else {
            return false;
        };
        for t in 1..=self.kin.n() as u32 {
            let (dt, _, cost, grasp) = next;
            (th, g, cur) = (th + dt, g + cost, grasp);
            let event = (towards && self.sign * th >= self.goal - GOAL_TOLERANCE) || self.removable(&cur);
            let onward = if event || t == self.kin.n() as u32 { None } else { self.roll(&cur, d, th) };
            match onward {
                Some(r) => next = r,
                None => {
                    if event || towards {
                        for ((f, _), &j) in touching.iter().zip(&cur) {
                            slots[*f] = Slot::Contact(j);
                        }
                        self.push(self.child(n, slots, parks, th, g, How::Walk { d, rolls: t }));
                    }
                    break;
                }
            }
        }
        true
    }

    /// Push every removal of node `n` that D_k allows.
    fn expand_removes(&mut self, n: usize, touching: &[(usize, u32)]) {
        let Node { slots, parks, theta, g, .. } = self.nodes[n];
        for &(f, i) in touching {
            let rest = sorted(touching.iter().map(|c| c.1).filter(|&j| j != i).collect());
            if self.maps.regrasp(&rest, i) {
                let (mut slots, mut parks) = (slots, parks);
                slots[f] = Slot::Free;
                parks[f] = self.kin.lifted(i, theta);
                let how = How::Remove { finger: f as u8 };
                self.push(self.child(n, slots, parks, theta, g + self.kin.radius, how));
            }
        }
    }

    /// The key under which the contacts a finger may be placed on from the grasp `idx`
    /// (sorted) are kept, finding them the first time.
    fn placements_of(&mut self, idx: &[u32]) -> [u32; MAX_FINGERS] {
        let key = grasp_key(idx);
        if !self.placements.contains_key(&key) {
            let list: Vec<u32> = (0..self.kin.n() as u32)
                .filter(|j| !idx.contains(j))
                .filter(|&j| {
                    let mut t = idx.to_vec();
                    t.push(j);
                    t.sort_unstable();
                    self.maps.equilibrium(&t) && self.useful(&t)
                })
                .collect();
            self.placement_bytes += 4 * list.capacity();
            self.placements.insert(key, list);
        }
        key
    }

    /// Defer node `n`'s placements behind a cursor keyed by the cheapest one (the costs of the
    /// placements allowed from this grasp, from where its free fingers wait); a state with no
    /// placement allowed gets none.
    fn push_place_cursor(&mut self, n: usize) {
        let Node { slots, parks, theta, g, .. } = self.nodes[n];
        let idx = sorted(Self::contacts(&slots, self.fingers).iter().map(|c| c.1).collect());
        let list = self.placements_of(&idx);
        let allowed = &self.placements[&list];
        let cheapest = (0..self.fingers)
            .filter(|&f| slots[f] == Slot::Free)
            .flat_map(|f| allowed.iter().map(move |&j| (f, j)))
            .map(|(f, j)| (self.kin.centre(j, theta) - parks[f]).norm())
            .fold(f64::INFINITY, f64::min);
        if cheapest.is_finite() && self.room() {
            let major = self.major(&self.nodes[n]);
            // Every placement leaves one finger more on the object (h at its least: as if the
            // new grasp rolls on).
            let h = self.h(idx.len() + 1, theta, || true);
            self.open.push(Entry { major, f: g + cheapest + h, g, node: n, places: true });
        }
    }

    /// Whether `grasp` can roll towards the goal (a roll the search takes turns the way of its
    /// direction, so only one direction can): what [`Self::roll`] would find, without
    /// allocating, since [`Self::push`] asks it of every two-finger state.
    fn rolls_on(&self, grasp: &[u32]) -> bool {
        if grasp.len() < 2 || !grasp.iter().all(|&i| self.kin.turns_forward(i, self.towards)) {
            return false;
        }
        let mut next = [0; MAX_FINGERS];
        for (n, &i) in next.iter_mut().zip(grasp) {
            *n = self.kin.step(i, self.towards);
        }
        self.maps.equilibrium(ascending(&next[..grasp.len()]).as_slice())
    }

    /// A new grasp is worth placing only if it, or the grasp left after one of its fingers is
    /// removed, can roll towards the goal (every re-grasp must let the rotation go on).
    fn useful(&self, grasp: &[u32]) -> bool {
        let key = grasp_key(grasp);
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
        let Node { slots, parks, theta, g, .. } = self.nodes[n];
        let idx = sorted(Self::contacts(&slots, self.fingers).iter().map(|c| c.1).collect());
        let list = self.placements_of(&idx);
        let count = self.placements[&list].len();
        for f in (0..self.fingers).filter(|&f| slots[f] == Slot::Free) {
            for a in 0..count {
                let j = self.placements[&list][a];
                let mut placed = slots;
                placed[f] = Slot::Contact(j);
                let cost = (self.kin.centre(j, theta) - parks[f]).norm();
                let how = How::Place { finger: f as u8, cost };
                self.push(self.child(n, placed, parks, theta, g + cost, how));
            }
        }
    }

    /// The steps from node `n`'s parent to `n`, recomputed as the search computed them.
    fn steps(&self, n: usize) -> Vec<Step> {
        let Node { slots, theta, parent, how, .. } = self.nodes[n];
        let one = |action, finger: u8, cost| Step {
            action,
            finger: Some(finger as usize + 1),
            contacts: self.listing(&slots),
            theta_deg: theta.to_degrees(),
            cost,
            slip_deg: None,
        };
        match how {
            How::Start => Vec::new(),
            How::Place { finger, cost } => vec![one(Action::Place, finger, cost)],
            How::Remove { finger } => vec![one(Action::Remove, finger, self.kin.radius)],
            How::Walk { d, rolls } => {
                let Node { slots: mut at, theta: mut th, .. } = self.nodes[parent as usize];
                let touching = Self::contacts(&at, self.fingers);
                let mut cur: Vec<u32> = touching.iter().map(|c| c.1).collect();
                (0..rolls)
                    .map(|_| {
                        let (dt, slip, cost, next) = self.roll(&cur, d, th).expect("a walk retraces");
                        th += dt;
                        for ((f, _), &j) in touching.iter().zip(&next) {
                            at[*f] = Slot::Contact(j);
                        }
                        cur = next;
                        Step {
                            action: Action::Roll,
                            finger: None,
                            contacts: self.listing(&at),
                            theta_deg: th.to_degrees(),
                            cost,
                            slip_deg: Some(slip.to_degrees()),
                        }
                    })
                    .collect()
            }
        }
    }

    /// The plan ending at `goal_node`, read back along the parent links.
    fn assemble(&self, goal_node: usize, req: &PlanRequest<'_>, expansions: usize, t0: Instant) -> Plan {
        let mut chain = vec![goal_node];
        while let Some(&p) = chain.last().map(|&n| &self.nodes[n].parent).filter(|&&p| p != NO_PARENT) {
            chain.push(p as usize);
        }
        let n = *chain.last().expect("the chain holds the goal");
        let steps: Vec<Step> = chain.iter().rev().flat_map(|&m| self.steps(m)).collect();
        let start = self.listing(&self.nodes[n].slots);
        let totals = Totals {
            regrasps: steps.iter().filter(|st| st.action == Action::Remove).count(),
            rolls: steps.iter().filter(|st| st.action == Action::Roll).count(),
            // From +0.0: `Iterator::sum` of no steps is −0.0.
            cost: steps.iter().fold(0.0, |c, st| c + st.cost),
        };
        Plan {
            n: self.kin.n(),
            fingers: self.fingers,
            rotate_deg: req.rotate_deg,
            achieved_deg: self.nodes[goal_node].theta.to_degrees(),
            start,
            steps,
            totals,
            search: serde_json::json!({"expansions": expansions, "states": self.nodes.len(),
                "seconds": t0.elapsed().as_secs_f64(), "cost_per_radian_bound": self.lambda,
                "cost_per_radian_at_least_k_fingers": self.lambda_from[2..=self.fingers].to_vec(),
                "cost_per_radian_after_a_regrasp": self.mu,
                "cost_per_radian_of_two_finger_runs_after_a_regrasp": self.after_regrasp,
                "objective": self.objective.name(),
                "memory_bytes": self.memory(false)}),
        }
    }
}

/// Up to [`MAX_FINGERS`] contacts ascending, without an allocation (the hot paths' map tests).
#[derive(Clone, Copy)]
pub(in crate::plan) struct Small {
    v: [u32; MAX_FINGERS],
    len: usize,
}

impl Small {
    /// The first [`MAX_FINGERS`] items of `items`, in order.
    fn of(items: impl Iterator<Item = u32>) -> Small {
        let mut s = Small { v: [0; MAX_FINGERS], len: 0 };
        for (slot, i) in s.v.iter_mut().zip(items) {
            *slot = i;
            s.len += 1;
        }
        s
    }

    pub(in crate::plan) fn as_slice(&self) -> &[u32] {
        &self.v[..self.len]
    }

    fn remove(&mut self, x: usize) {
        self.v.copy_within(x + 1..self.len, x);
        self.len -= 1;
    }
}

pub(in crate::plan) fn ascending(grasp: &[u32]) -> Small {
    let mut v = [u32::MAX; MAX_FINGERS];
    v[..grasp.len()].copy_from_slice(grasp);
    v[..grasp.len()].sort_unstable();
    Small { v, len: grasp.len() }
}

/// A grasp as a fixed-size key: its contacts ascending, padded with `u32::MAX`.
fn grasp_key(grasp: &[u32]) -> [u32; MAX_FINGERS] {
    ascending(grasp).v
}

/// The roll direction d (±1) that turns the object the way of `sign`: a finger's own turn is
/// −d·(Δs/r + δφ), and the search takes only rolls whose turns have that sign.
fn towards(sign: f64) -> i32 {
    if sign > 0.0 {
        -1
    } else {
        1
    }
}

/// The roll of `grasp` in direction `d` at rotation `theta` if the search may take it: no
/// finger counter-turns and the new grasp is in M_k.
fn roll_in(
    kin: &Kinematics,
    maps: &dyn MapSource,
    grasp: &[u32],
    d: i32,
    theta: f64,
) -> Option<(f64, f64, f64, Vec<u32>)> {
    kin.forward_roll(grasp, d, theta).filter(|r| maps.equilibrium(ascending(&r.3).as_slice()))
}

fn sorted(mut v: Vec<u32>) -> Vec<u32> {
    v.sort_unstable();
    v
}

/// Bytes for messages: "512 MiB", "4 GiB", "1.5 GiB".
fn format_bytes(b: usize) -> String {
    let units = [("GiB", 1u64 << 30), ("MiB", 1 << 20), ("KiB", 1 << 10)];
    match units.iter().find(|u| b as u64 >= u.1) {
        Some(&(name, size)) => {
            let v = b as f64 / size as f64;
            let s = format!("{v:.1}");
            format!("{} {name}", s.trim_end_matches(".0"))
        }
        None => format!("{b} B"),
    }
}

/// How the search was seeded, for the message when no plan exists.
struct StartInfo {
    /// Start grasps seeded.
    seeded: usize,
    /// Start grasps there were to choose from.
    candidates: usize,
}

/// Plan a rotation over `maps` with the geometry `kin`.
pub fn plan(kin: &Kinematics, maps: &dyn MapSource, req: &PlanRequest<'_>) -> Result<Plan> {
    let t0 = Instant::now();
    req.check(kin.n(), maps.fingers())?;
    let sign = if req.rotate_deg < 0.0 { -1.0 } else { 1.0 };
    let (starts, candidates) = match &req.start {
        Some(st) => {
            if !maps.equilibrium(&sorted(st.clone())) {
                return Err(Error::param(
                    "--start",
                    format!("{} is not an equilibrium grasp (not in M{})", list(st), st.len()),
                ));
            }
            (vec![st.clone()], 1)
        }
        None => seeds(kin, maps, req.fingers, sign, req.rotate_deg.abs().to_radians(), req)?,
    };
    if starts.is_empty() {
        return Err(Error::Search {
            exhausted: false,
            msg: "no plan exists: the maps hold no two- or three-finger grasp to start from".into(),
        });
    }
    let bounds = if req.heuristic {
        super::bound::bounds(kin, maps, req.fingers, towards(sign), kin.radius, &|| req.interrupted())
            .ok_or(Error::Interrupted)?
    } else {
        Bounds { by_k: vec![0.0; 3], runs_after_regrasp: 0.0 }
    };
    let mut s = Search::new(kin, maps, req, &bounds);
    let info = StartInfo { seeded: starts.len(), candidates };
    match s.reach(&starts, req.max_expansions, &|| req.interrupted())? {
        Reach::Goal => s.plan_exists = true,
        Reach::Short(furthest) => {
            s.furthest = furthest;
            return Err(s.impossible(req, &info));
        }
        Reach::Unknown => {}
    }
    s.seed(&starts);
    let (goal, expansions) = s.run(req, &info)?;
    Ok(s.assemble(goal, req, expansions, t0))
}

/// (rotation to a strip's end capped at the goal, rotation and cost to its end).
type Reached = (f64, f64, f64);

/// How far grasps roll towards the goal without a re-grasp, memoised: a grasp's next grasp
/// along its strip is unique, so each grasp is rolled once however many starts lead through it
/// (with adhesion M2 holds most pairs, and strips close into loops).
struct Strips<'a> {
    kin: &'a Kinematics,
    maps: &'a dyn MapSource,
    d: i32,
    sign: f64,
    goal: f64,
    /// Per grasp: (rotation to the strip's end, capped at the goal; rotation and cost to the
    /// end, or of one lap for a loop), and the strip's end (a loop: where it was entered).
    memo: HashMap<[u32; MAX_FINGERS], (Reached, [u32; MAX_FINGERS])>,
    /// Most entries the memo may hold.
    room: usize,
}

impl Strips<'_> {
    /// How far `start` rolls towards the goal (at most the goal, and at most N rolls), the
    /// cost per radian of its strip from there (to rank starts that reach the goal), and
    /// where its strip ends (which strip it is).
    fn reach(&mut self, start: &[u32]) -> (f64, f64, [u32; MAX_FINGERS]) {
        if self.memo.len() + self.kin.n() > self.room {
            self.memo = HashMap::default();
        }
        let n = self.kin.n();
        // Walk to a grasp already known, the strip's end, or back to the start (a loop).
        let (mut path, mut cur) = (Vec::new(), sorted(start.to_vec()));
        let (mut beyond, end) = loop {
            let k = grasp_key(&cur);
            if let Some(&v) = self.memo.get(&k) {
                break v;
            }
            if path.first().is_some_and(|&(first, _, _)| first == k) {
                // A loop of L grasps: N rolls from any of them turn N / L laps.
                let (turn, cost) = path.iter().fold((0.0, 0.0), |(t, c), p| (t + p.1, c + p.2));
                let value = ((turn * n as f64 / path.len() as f64).min(self.goal), turn, cost);
                for &(k, _, _) in &path {
                    self.memo.insert(k, (value, path[0].0));
                }
                return (value.0, cost / turn, path[0].0);
            }
            match roll_in(self.kin, self.maps, &cur, self.d, 0.0) {
                Some((dt, _, cost, next)) if path.len() < n => {
                    path.push((k, self.sign * dt, cost));
                    cur = sorted(next);
                }
                _ => {
                    self.memo.insert(k, ((0.0, 0.0, 0.0), k));
                    break ((0.0, 0.0, 0.0), k);
                }
            }
        };
        for &(k, turn, cost) in path.iter().rev() {
            beyond = ((turn + beyond.0).min(self.goal), turn + beyond.1, cost + beyond.2);
            self.memo.insert(k, (beyond, end));
        }
        let ratio = if beyond.1 > 0.0 { beyond.2 / beyond.1 } else { f64::INFINITY };
        (beyond.0, ratio, end)
    }
}

/// The `req.seeds` M2 (and M3) grasps that roll furthest in the goal direction without a
/// re-grasp and the best `req.seeds` of distinct strips, and how many candidates there were.
fn seeds(
    kin: &Kinematics,
    maps: &dyn MapSource,
    fingers: usize,
    sign: f64,
    goal: f64,
    req: &PlanRequest<'_>,
) -> Result<(Vec<Vec<u32>>, usize)> {
    let n = kin.n() as u32;
    // (how far it rolls, its strip's cost per radian, the strip's end), the grasp.
    type Scored = ((f64, f64, [u32; MAX_FINGERS]), Vec<u32>);
    let mut scored: Vec<Scored> = Vec::new();
    let d = towards(sign);
    // Half the memory budget for the memo; past that it starts afresh (only time is lost).
    let room =
        req.max_memory / 2 / table_bytes(1, size_of::<([u32; MAX_FINGERS], (Reached, [u32; MAX_FINGERS]))>()).max(1);
    let mut strips = Strips { kin, maps, d, sign, goal, memo: HashMap::default(), room };
    let mut reach = |start: &[u32]| strips.reach(start);
    // Fine samplings (on-demand planning) are seeded from a sub-grid of about 1000 contacts.
    let stride = (n as usize).div_ceil(1000).max(1);
    for j in (1..n).step_by(stride) {
        for i in (0..j).step_by(stride) {
            if req.interrupted() {
                return Err(Error::Interrupted);
            }
            if maps.equilibrium(&[i, j]) {
                scored.push((reach(&[i, j]), vec![i, j]));
            }
        }
    }
    if scored.is_empty() && fingers >= 3 && maps.fingers() >= 3 {
        for k in (2..n).step_by(stride) {
            for j in (1..k).step_by(stride) {
                if req.interrupted() {
                    return Err(Error::Interrupted);
                }
                for i in (0..j).step_by(stride) {
                    if maps.equilibrium(&[i, j, k]) {
                        scored.push((reach(&[i, j, k]), vec![i, j, k]));
                    }
                }
            }
        }
    }
    // Furthest first; among equals (often: every start that reaches the goal), the strip that
    // costs least per radian.
    scored.sort_by(|a, b| b.0 .0.total_cmp(&a.0 .0).then(a.0 .1.total_cmp(&b.0 .1)).then(a.1.cmp(&b.1)));
    let candidates = scored.len();
    let keep = if req.seeds == 0 { candidates } else { req.seeds };
    // One start from each strip in that order, then a second from each, and so on: the first
    // starts of one long strip all lead to its end, so they would crowd out every other strip.
    let mut rank: HashMap<[u32; MAX_FINGERS], usize> = HashMap::default();
    let mut order: Vec<(usize, usize)> = Vec::with_capacity(candidates);
    for (x, s) in scored.iter().enumerate() {
        let r = rank.entry(s.0 .2).or_default();
        order.push((*r, x));
        *r += 1;
    }
    order.sort_unstable();
    let mut chosen = vec![false; candidates];
    for x in (0..keep.min(candidates)).chain(order.into_iter().take(keep).map(|(_, x)| x)) {
        chosen[x] = true;
    }
    let starts = scored.into_iter().zip(chosen).filter_map(|(s, c)| c.then_some(s.1)).collect();
    Ok((starts, candidates))
}
