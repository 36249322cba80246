//! Separating directions a worker has found (a [`super::solid::Chunk`], through one rayon job),
//! with each contact's set of them as bits.
//!
//! [`SolidProblem::separates_hull`] is a conjunction over contacts, so "direction y separates
//! the tuple" is the AND of one bit per contact. A row (all contacts but the first) ANDs its
//! contacts' words once, and each tuple of the row is one AND more: a check of [`CAPACITY`]
//! directions in [`WORDS`] word operations, where checking one direction on one contact is m
//! dot products. A contact's bit for a direction is computed the first time a row or tuple
//! asks it, and kept until the direction gives way: a new direction costs nothing until used,
//! and no bit is computed twice.

use crate::model::solid::{SolidProblem, Wrench6};

/// Words of direction bits per contact.
const WORDS: usize = 4;
/// Most directions kept; the least recently useful gives way to a new one.
const CAPACITY: usize = WORDS * 64;

/// Bits of the kept directions, one per direction.
pub(super) type Mask = [u64; WORDS];

#[derive(Default)]
pub(super) struct Pool {
    directions: Vec<Wrench6>,
    /// When each direction last separated a tuple, in [`Self::clock`] ticks.
    used: Vec<u64>,
    clock: u64,
    /// Per contact, the bits known, and of those the directions that separate its edge wrenches.
    known: Vec<Mask>,
    bits: Vec<Mask>,
}

impl Pool {
    /// The directions that separate every contact of `contacts`.
    pub(super) fn mask(&mut self, problem: &SolidProblem, contacts: &[u32]) -> Mask {
        contacts.iter().fold(self.all(), |m, &i| self.separating(problem, i, m))
    }

    /// A direction in `row` (a [`Self::mask`] of the other contacts) that separates `first`
    /// too, and so the whole tuple; it counts as used.
    pub(super) fn separates(&mut self, problem: &SolidProblem, first: u32, row: &Mask) -> Option<Wrench6> {
        let both = self.separating(problem, first, *row);
        let word = both.iter().position(|&w| w != 0)?;
        let d = word * 64 + both[word].trailing_zeros() as usize;
        self.clock += 1;
        self.used[d] = self.clock;
        Some(self.directions[d])
    }

    /// Keep `y`, in place of the least recently useful direction once full.
    pub(super) fn keep(&mut self, problem: &SolidProblem, y: Wrench6) {
        if self.known.is_empty() {
            let n = problem.records.len();
            (self.known, self.bits) = (vec![[0; WORDS]; n], vec![[0; WORDS]; n]);
        }
        self.clock += 1;
        let slot = if self.directions.len() < CAPACITY {
            self.directions.push(y);
            self.used.push(self.clock);
            self.directions.len() - 1
        } else {
            let slot = (0..CAPACITY).min_by_key(|&d| self.used[d]).expect("a full pool");
            (self.directions[slot], self.used[slot]) = (y, self.clock);
            slot
        };
        let (word, bit) = (slot / 64, 1u64 << (slot % 64));
        for known in &mut self.known {
            known[word] &= !bit;
        }
    }

    /// Every direction kept.
    fn all(&self) -> Mask {
        std::array::from_fn(|w| {
            let count = self.directions.len().saturating_sub(w * 64).min(64);
            if count == 64 {
                !0
            } else {
                (1u64 << count) - 1
            }
        })
    }

    /// The directions of `among` that separate contact `i`, its unknown bits among them
    /// computed first.
    fn separating(&mut self, problem: &SolidProblem, i: u32, among: Mask) -> Mask {
        if self.known.is_empty() {
            return [0; WORDS]; // nothing kept yet
        }
        let (known, bits) = (&mut self.known[i as usize], &mut self.bits[i as usize]);
        for w in 0..WORDS {
            let mut unknown = among[w] & !known[w];
            while unknown != 0 {
                let bit = unknown & unknown.wrapping_neg();
                let d = w * 64 + bit.trailing_zeros() as usize;
                if problem.separates_hull(&[i], &self.directions[d]) {
                    bits[w] |= bit;
                } else {
                    bits[w] &= !bit;
                }
                unknown &= !bit;
            }
            known[w] |= among[w];
        }
        std::array::from_fn(|w| among[w] & bits[w])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::solid::{SolidContact, SolidParams, Vec3};
    use crate::model::AdhesionModel;

    /// The pool's masks equal `separates_hull` of its directions on every set asked, through
    /// many more directions than it keeps (so replaced directions' bits must be forgotten), and
    /// a tuple it says is separated is separated by the direction it gives.
    #[test]
    fn masks_are_the_directions_separation_through_replacements() {
        let mut rng = fastrand::Rng::with_seed(7);
        let contacts: Vec<SolidContact> = (0..30)
            .map(|_| {
                let normal = Vec3::from_fn(|_, _| rng.f64() * 2.0 - 1.0).normalize();
                SolidContact { p: normal * 10.0, normal, reachable: true }
            })
            .collect();
        let params = SolidParams {
            mu: 0.3,
            pull_off: 0.0,
            adhesion_model: AdhesionModel::Exact,
            wext: [0.0; 6],
            radius: 1.0,
            edges: 8,
            torsion: 0.0,
        };
        let problem = SolidProblem::new(&contacts, params, Vec3::zeros());
        let mut pool = Pool::default();
        assert_eq!(pool.mask(&problem, &[0, 1]), [0; WORDS]);
        let (mut separated, mut asked) = (0, 0);
        for round in 0..3 * CAPACITY {
            // A pure force along a contact's outward normal, tilted: it separates the contacts
            // whose normals lie near it, so masks are neither empty nor full.
            let axis = contacts[rng.usize(0..contacts.len())].normal;
            let tilt = Vec3::from_fn(|_, _| rng.f64() - 0.5) * 0.3;
            let force = axis + tilt;
            pool.keep(&problem, Wrench6::from_column_slice(&[force.x, force.y, force.z, 0.0, 0.0, 0.0]).normalize());
            for _ in 0..4 {
                let mut set: Vec<u32> = rng.choose_multiple(0..30u32, 2);
                set.sort_unstable();
                let mask = pool.mask(&problem, &set);
                for (d, y) in pool.directions.iter().enumerate() {
                    let bit = mask[d / 64] >> (d % 64) & 1 == 1;
                    assert_eq!(bit, problem.separates_hull(&set, y), "round {round}, {set:?}, direction {d}");
                }
                let first = rng.u32(0..30);
                asked += 1;
                if let Some(y) = pool.separates(&problem, first, &mask) {
                    separated += 1;
                    assert!(problem.separates_hull(&[first], &y) && problem.separates_hull(&set, &y));
                } else {
                    assert!(pool.directions.iter().all(|y| !problem.separates_hull(&[&set[..], &[first]].concat(), y)));
                }
            }
        }
        assert_eq!(pool.directions.len(), CAPACITY);
        assert!(separated > asked / 20 && separated < asked, "{separated} of {asked} separated");
    }
}
