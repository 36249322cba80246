//! The CPU backend on solids: the reference's own decision on all cores, with the work it need
//! not do taken out, so the bits are the reference's by construction.
//!
//! - Feasibility from the shared compatibility bit matrix.
//! - D_k bits come ρ-fastest, so R's own equilibrium is decided once per R (N bits).
//! - Before a fit, the unit direction that separated the previous tuple of the chunk (or that
//!   the previous fit found) is tried as a certificate of "no" ([`SolidProblem::separates`],
//!   whose margins make it imply the reference's "no"). Colex neighbours share all contacts
//!   but one, so one direction often serves a run of tuples.
//!
//! Members are still decided by the fit (a certificate of "yes" that provably matches the
//! fit's certification rule is future work: docs/BACKENDS.md, "Solids").

use super::super::{walk_equilibrium, walk_regrasp, Filler};
use crate::index::{Binomials, MapId, MapKind};
use crate::model::decide::feasible_by;
use crate::model::solid::{SolidProblem, Test, Wrench6};
use crate::Result;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Output words per parallel chunk (each chunk keeps its own candidate direction).
const CHUNK_WORDS: usize = 64;

pub(super) struct SolidFiller<'a> {
    problem: &'a SolidProblem,
    binomials: Binomials,
    compat: Vec<u32>,
    stride: usize,
    /// Tests decided without a fit (separated, or held by the adhesion witness), and by one.
    unfitted: AtomicU64,
    fitted: AtomicU64,
}

impl<'a> SolidFiller<'a> {
    pub(super) fn new(problem: &'a SolidProblem) -> Result<Self> {
        let n = problem.records.len();
        let (compat, stride) = super::super::compat_bits(n, |i, j| problem.compatible(i, j))?;
        Ok(SolidFiller {
            problem,
            binomials: Binomials::new(n),
            compat,
            stride,
            unfitted: AtomicU64::new(0),
            fitted: AtomicU64::new(0),
        })
    }

    fn compatible(&self, i: u32, j: u32) -> bool {
        self.compat[i as usize * self.stride + j as usize / 32] >> (j % 32) & 1 == 1
    }

    /// [`SolidProblem::feasible`] by the matrix.
    fn feasible(&self, tuple: &[u32]) -> bool {
        feasible_by(tuple, |i| self.problem.records[i as usize].reachable, |i, j| self.compatible(i, j))
    }
}

/// A chunk's state: the last direction that separated or that a fit found; tests decided
/// without a fit (separated, or held by the adhesion witness) and by one.
#[derive(Default)]
struct Chunk {
    direction: Option<Wrench6>,
    unfitted: u64,
    fitted: u64,
}

impl Chunk {
    /// `test` on `tuple`: "no" by the candidate direction if it separates, else the fit.
    fn decide(&mut self, problem: &SolidProblem, tuple: &[u32], test: Test) -> bool {
        if test == Test::Witnessed {
            self.unfitted += 1;
            return true;
        }
        if self.direction.is_some_and(|y| problem.separates(tuple, &test, &y)) {
            self.unfitted += 1;
            return false;
        }
        self.fitted += 1;
        let (held, direction) = problem.fit(tuple, test);
        if let Some(y) = direction.filter(|y| y.iter().all(|v| v.is_finite())) {
            self.direction = Some(y);
        }
        held
    }
}

impl Filler for SolidFiller<'_> {
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()> {
        let (problem, binomials) = (self.problem, &self.binomials);
        let bit_count = id.bit_count(binomials.n()).expect("map size checked before generation");
        out.par_chunks_mut(CHUNK_WORDS).enumerate().for_each(|(c, words)| {
            let start = (first_word + (c * CHUNK_WORDS) as u64) * 32;
            let end = (start + words.len() as u64 * 32).min(bit_count);
            let mut set = |bit: u64| words[((bit - start) / 32) as usize] |= 1 << (bit % 32);
            let mut chunk = Chunk::default();
            match id.kind {
                MapKind::Equilibrium => walk_equilibrium(binomials, id.k, start..end, |bit, t| {
                    if self.feasible(t) && chunk.decide(problem, t, problem.equilibrium_test(t)) {
                        set(bit)
                    }
                }),
                MapKind::Regrasp => {
                    // R's own equilibrium, for the R of the bits being walked.
                    let mut held: Option<(Vec<u32>, bool)> = None;
                    walk_regrasp(binomials, id.k, start..end, |bit, rest, rho| {
                        if rest.contains(&rho) || !rest.iter().all(|&i| self.compatible(i, rho)) {
                            return;
                        }
                        if held.as_ref().is_none_or(|(r, _)| r != rest) {
                            let eq = self.feasible(rest) && chunk.decide(problem, rest, problem.equilibrium_test(rest));
                            held = Some((rest.to_vec(), eq));
                        }
                        let holds = held.as_ref().is_some_and(|(_, eq)| *eq)
                            && problem.regrasp_test(rest, rho).is_none_or(|test| chunk.decide(problem, rest, test));
                        if holds {
                            set(bit)
                        }
                    })
                }
            }
            self.unfitted.fetch_add(chunk.unfitted, Ordering::Relaxed);
            self.fitted.fetch_add(chunk.fitted, Ordering::Relaxed);
        });
        Ok(())
    }

    /// 2¹² words (131,072 bits): about a second at the fits' pace, so that Ctrl-C between
    /// tiles stays prompt (the planar tile of 2¹⁸ words would take a minute here).
    fn tile_words(&self) -> Option<u64> {
        Some(1 << 12)
    }

    fn report(&self) -> Option<serde_json::Value> {
        let (u, f) = (self.unfitted.load(Ordering::Relaxed), self.fitted.load(Ordering::Relaxed));
        Some(
            serde_json::json!({ "fitted": f, "without_fit": u, "without_fit_fraction": u as f64 / (u + f).max(1) as f64 }),
        )
    }
}
