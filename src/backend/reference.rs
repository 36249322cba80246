//! The reference backend: every tuple decided by [`crate::model::decide`] in f64. Tiles are
//! split across threads, but each tuple is the plain definition.

use super::{walk_equilibrium, walk_regrasp, Backend, Filler};
use crate::index::{Binomials, MapId, MapKind};
use crate::model::{decide, Problem};
use crate::Result;
use rayon::prelude::*;

/// Scalar f64, obviously correct: the truth the other backends reproduce bit for bit.
pub struct Reference;

/// Words per parallel chunk.
const CHUNK_WORDS: usize = 64;

impl Backend for Reference {
    fn name(&self) -> &'static str {
        "reference"
    }

    fn tile_words(&self) -> u64 {
        1 << 12
    }

    fn prepare<'a>(&self, problem: &'a Problem) -> Result<Box<dyn Filler + 'a>> {
        Ok(Box::new(ReferenceFiller { problem, binomials: Binomials::new(problem.n()) }))
    }
}

struct ReferenceFiller<'a> {
    problem: &'a Problem,
    binomials: Binomials,
}

impl Filler for ReferenceFiller<'_> {
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()> {
        let (problem, binomials) = (self.problem, &self.binomials);
        let n = problem.n();
        let bit_count = id.bit_count(n).expect("map size checked before generation");
        out.par_chunks_mut(CHUNK_WORDS).enumerate().for_each(|(c, words)| {
            let start = (first_word + (c * CHUNK_WORDS) as u64) * 32;
            let end = (start + words.len() as u64 * 32).min(bit_count);
            let mut set = |bit: u64| words[((bit - start) / 32) as usize] |= 1 << (bit % 32);
            match id.kind {
                MapKind::Equilibrium => walk_equilibrium(binomials, id.k, start..end, |bit, t| {
                    if decide::equilibrium(problem, t) {
                        set(bit)
                    }
                }),
                MapKind::Regrasp => walk_regrasp(binomials, id.k, start..end, |bit, rest, rho| {
                    if decide::regrasp(problem, rest, rho) {
                        set(bit)
                    }
                }),
            }
        });
        Ok(())
    }
}
