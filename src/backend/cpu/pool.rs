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
