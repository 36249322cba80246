//! The reference backend: every tuple decided by the model's definitions in f64 (planar:
//! [`crate::model::decide`]; solids: [`crate::model::solid`]). Tiles are
//! split across threads, but each tuple is the plain definition.

use super::{walk_equilibrium, walk_regrasp, Backend, Filler};
use crate::index::{Binomials, MapId, MapKind};
use crate::model::ModelRef;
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

    fn prepare<'a>(&self, model: ModelRef<'a>) -> Result<Box<dyn Filler + 'a>> {
        Ok(Box::new(ReferenceFiller { model, binomials: Binomials::new(model.n()) }))
    }
}

struct ReferenceFiller<'a> {
    model: ModelRef<'a>,
    binomials: Binomials,
}

impl Filler for ReferenceFiller<'_> {
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()> {
        let (model, binomials) = (self.model, &self.binomials);
        let n = model.n();
        let bit_count = id.bit_count(n).expect("map size checked before generation");
        if let ModelRef::Space(p) = model {
            if p.needs_pairs(id) {
                p.prepare_pairs(|i, j| p.equilibrium(&[i, j]));
            }
        }
        out.par_chunks_mut(CHUNK_WORDS).enumerate().for_each(|(c, words)| {
            let start = (first_word + (c * CHUNK_WORDS) as u64) * 32;
            let end = (start + words.len() as u64 * 32).min(bit_count);
            let mut set = |bit: u64| words[((bit - start) / 32) as usize] |= 1 << (bit % 32);
            match id.kind {
                MapKind::Equilibrium => walk_equilibrium(binomials, id.k, start..end, |bit, t| {
                    if model.equilibrium(t) {
                        set(bit)
                    }
                }),
                MapKind::Regrasp => walk_regrasp(binomials, id.k, start..end, |bit, rest, rho| {
                    if model.regrasp(rest, rho) {
                        set(bit)
                    }
                }),
            }
        });
        Ok(())
    }
}
