//! Whether any plan exists: the furthest rotation each grasp can be reached at, found before
//! the search so that an impossible rotation is reported at once and exactly.
//!
//! Costs and parking places do not decide whether a move is allowed: the rules (M_k, D_k, a
//! placement only where the grasp is blocked and the new grasp useful) depend on the grasp
//! alone, and a roll turns the object by the same angle at any rotation. So a plan exists iff
//! some chain of moves from a start turns the object by the goal, and the furthest rotation
//! of each grasp (its fingers as a set) is a longest-path label. Labels are corrected until
//! none improves by more than 1e-9 rad, or one reaches the goal. A cycle of moves that turns
//! the object further each time round reaches the goal in finitely many rounds; a cycle that
//! turns it by zero (a roll and its reverse) improves nothing.

use super::{grasp_key, Search, MAX_FINGERS};
use crate::plan::table_bytes;
use crate::{Error, Result};
use rustc_hash::FxHashMap as HashMap;
use std::collections::BinaryHeap;
use std::mem::size_of;

/// What the pass found.
pub(super) enum Reach {
    /// A chain of moves reaches the goal: a plan exists.
    Goal,
    /// None does; the furthest rotation towards the goal any grasp reaches, radians.
    Short(f64),
    /// The pass stopped at its budget (as many grasp visits as the search's expansions, and
    /// what it holds, with the search's tables and the map source's cache, within the memory
    /// budget), or the goal lies within a micro-radian of the furthest rotation.
    Unknown,
}

/// A max-heap entry: a grasp and the rotation towards the goal it was reached at.
struct At(f64, [u32; MAX_FINGERS]);

impl PartialEq for At {
    fn eq(&self, o: &Self) -> bool {
        self.cmp(o).is_eq()
    }
}
impl Eq for At {}
impl PartialOrd for At {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for At {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0).then(o.1.cmp(&self.1))
    }
}

impl Search<'_> {
    /// Whether a plan exists from `starts` under the search's rules (see the module docs).
    pub(super) fn reach(
        &mut self,
        starts: &[Vec<u32>],
        budget: usize,
        interrupted: &dyn Fn() -> bool,
    ) -> Result<Reach> {
        let mut best: HashMap<[u32; MAX_FINGERS], f64> = HashMap::default();
        let mut open = BinaryHeap::new();
        let mut furthest = 0.0f64;
        let relax = |best: &mut HashMap<_, f64>, open: &mut BinaryHeap<At>, grasp: Vec<u32>, t: f64| {
            let k = grasp_key(&grasp);
            if best.get(&k).is_none_or(|&b| t > b + 1e-9) {
                best.insert(k, t);
                open.push(At(t, k));
            }
        };
        for st in starts {
            relax(&mut best, &mut open, st.clone(), 0.0);
        }
        let mut visits = 0;
        while let Some(At(t, k)) = open.pop() {
            if t < best[&k] {
                continue; // improved since
            }
            furthest = furthest.max(t);
            if t >= self.goal - super::GOAL_TOLERANCE {
                return Ok(Reach::Goal);
            }
            let held = self.memory(false)
                + table_bytes(best.capacity(), size_of::<([u32; MAX_FINGERS], f64)>())
                + open.capacity() * size_of::<At>();
            if visits == budget || held > self.max_memory {
                return Ok(Reach::Unknown);
            }
            if interrupted() {
                return Err(Error::Interrupted);
            }
            visits += 1;
            let grasp: Vec<u32> = k.iter().copied().filter(|&i| i != u32::MAX).collect();
            let mut blocked = true;
            if grasp.len() >= 2 {
                for d in [self.towards, -self.towards] {
                    if let Some((dt, _, _, next)) = self.roll(&grasp, d, 0.0) {
                        blocked &= d != self.towards;
                        relax(&mut best, &mut open, next, t + self.sign * dt);
                    }
                }
                for &i in &grasp {
                    let rest: Vec<u32> = grasp.iter().copied().filter(|&j| j != i).collect();
                    if self.maps.regrasp(&rest, i) {
                        relax(&mut best, &mut open, rest, t);
                    }
                }
            }
            if blocked && self.may_place(grasp.len()) {
                let list = self.placements_of(&grasp);
                for &j in &self.placements[&list] {
                    let mut placed = grasp.clone();
                    placed.push(j);
                    relax(&mut best, &mut open, placed, t);
                }
            }
        }
        // Labels lose up to 1e-9 a move to the improvement threshold and differ from the search's
        // sums in the last bits: a goal within a micro-radian of the furthest is left to the search.
        Ok(if furthest < self.goal - 1e-6 { Reach::Short(furthest) } else { Reach::Unknown })
    }
}
