//! The CPU backend on solids: the reference's own decision on all cores, with the work it need
//! not do taken out, so the bits are the reference's by construction.
//!
//! - Feasibility from the shared compatibility bit matrix.
//! - D_k bits come ρ-fastest, so R's own equilibrium is decided once per R (N bits).
//! - A hull test of three or more fingers holds at once where two of them do
//!   ([`SolidProblem::held_by_a_pair`]).
//! - Before a fit, certificates of "no" ([`SolidProblem::separates`], whose margins make them
//!   imply the reference's "no"), cheapest first: the direction that separated the chunk's
//!   previous tuple (colex neighbours share all contacts but one, so one direction often serves
//!   a run of tuples); for a cone test on two contacts, the moment about their line
//!   ([`SolidProblem::line_direction`]); the f32 search of [`crate::backend::separate`], started
//!   from the previous direction; and, for a hull test, the direction that the small fit of
//!   [`SolidProblem::hull_certificate`] stops at.
//! - That small fit's simplex around the origin is the hull test's certificate of "yes"; cone
//!   members are still decided by the fit (docs/BACKENDS.md, "Solids").

use super::super::separate::{separate, P6};
use super::super::shared::SEARCH_MARGIN;
use super::super::{walk_equilibrium, walk_regrasp, Filler};
use crate::index::{Binomials, MapId, MapKind};
use crate::model::decide::feasible_by;
use crate::model::solid::{SolidProblem, Test, Wrench6};
use crate::Result;
use rayon::prelude::*;

/// Output words per parallel chunk (each chunk keeps its own candidate direction).
const CHUNK_WORDS: usize = 64;

/// Everything a solid's bits are decided from: the problem, its compatibility matrix, and the
/// edge wrenches in f32 for the search.
pub(crate) struct SolidDecider<'a> {
    pub(crate) problem: &'a SolidProblem,
    pub(crate) binomials: Binomials,
    compat: Vec<u32>,
    stride: usize,
    /// Each contact's edge wrenches in f32, `per_contact` of them, contact after contact.
    points: Vec<P6>,
    per_contact: usize,
}

impl<'a> SolidDecider<'a> {
    pub(crate) fn new(problem: &'a SolidProblem) -> Result<Self> {
        let n = problem.records.len();
        let (compat, stride) = super::super::compat_bits(n, |i, j| problem.compatible(i, j))?;
        let per_contact = problem.records.first().map_or(0, |r| r.edges.len());
        let points =
            problem.records.iter().flat_map(|r| r.edges.iter().map(|g| std::array::from_fn(|c| g[c] as f32))).collect();
        Ok(SolidDecider { problem, binomials: Binomials::new(n), compat, stride, points, per_contact })
    }

    /// The compatibility matrix: rows of `stride` words, bit j of row i set when i and j are.
    pub(crate) fn compat_matrix(&self) -> (&[u32], usize) {
        (&self.compat, self.stride)
    }

    pub(crate) fn compatible(&self, i: u32, j: u32) -> bool {
        self.compat[i as usize * self.stride + j as usize / 32] >> (j % 32) & 1 == 1
    }

    /// Words per tile: 2¹² (131,072 bits) for 8 edge wrenches per contact, fewer for more, so
    /// that a tile takes well under a second and Ctrl-C between tiles stays prompt (the planar
    /// tile of 2¹⁸ words would take a minute here).
    pub(crate) fn tile_words(&self) -> u64 {
        ((1u64 << 15) / self.per_contact.max(8) as u64).max(64)
    }

    /// [`SolidProblem::feasible`] by the matrix.
    fn feasible(&self, tuple: &[u32]) -> bool {
        feasible_by(tuple, |i| self.problem.records[i as usize].reachable, |i, j| self.compatible(i, j))
    }

    /// I ∈ M_k, the reference's answer.
    pub(crate) fn equilibrium(&self, tuple: &[u32], chunk: &mut Chunk) -> bool {
        if !self.feasible(tuple) {
            return false;
        }
        let test = self.problem.equilibrium_test(tuple);
        if self.problem.held_by_a_pair(tuple, &test) {
            chunk.counts.paired += 1;
            return true;
        }
        chunk.decide(self, tuple, test)
    }

    /// (R, ρ) ∈ D_k, the reference's answer. R's own equilibrium is kept in the chunk, so bits
    /// that come ρ-fastest decide it once per R.
    pub(crate) fn regrasp(&self, rest: &[u32], rho: u32, chunk: &mut Chunk) -> bool {
        if rest.contains(&rho) || !rest.iter().all(|&i| self.compatible(i, rho)) {
            return false;
        }
        let held = match &chunk.held {
            Some((r, held)) if r == rest => *held,
            _ => {
                let held = self.equilibrium(rest, chunk);
                chunk.held = Some((rest.to_vec(), held));
                held
            }
        };
        held && self.problem.regrasp_test(rest, rho).is_none_or(|test| chunk.decide(self, rest, test))
    }

    /// M₂ for [`SolidProblem::held_by_a_pair`], by this decider, before a fill of map `id`
    /// that asks it (outside the fill's parallel loop).
    pub(crate) fn prepare(&self, id: MapId) {
        if self.problem.needs_pairs(id) {
            self.problem.prepare_pairs(|i, j| self.equilibrium(&[i, j], &mut Chunk::default()));
        }
    }

    /// The search's points for `test` on `tuple`: the edge wrenches, and −b̂ for a cone.
    fn gather(&self, tuple: &[u32], test: &Test, into: &mut Vec<P6>) {
        into.clear();
        for &i in tuple {
            let at = i as usize * self.per_contact;
            into.extend_from_slice(&self.points[at..at + self.per_contact]);
        }
        if let Test::Cone(b) = test {
            into.push(std::array::from_fn(|c| -b[c] as f32));
        }
    }
}

/// A chunk's state: the last direction that separated or that a fit found, the last R of D_k
/// and whether it holds, the search's scratch, and what decided its tests.
#[derive(Default)]
pub(crate) struct Chunk {
    direction: Option<Wrench6>,
    held: Option<(Vec<u32>, bool)>,
    points: Vec<P6>,
    pub(crate) counts: Counts,
}

/// Tests by what decided them.
#[derive(Default, Clone, Copy)]
pub(crate) struct Counts {
    /// The adhesion witness (no fit, no search).
    pub(crate) witnessed: u64,
    /// A certificate of "no": the previous direction, the line, the search, or the small fit's.
    pub(crate) separated: u64,
    /// The interior certificate of a hull test's "yes".
    pub(crate) inside: u64,
    /// Held because two of the fingers hold ([`SolidProblem::held_by_a_pair`]).
    pub(crate) paired: u64,
    /// The reference's fit.
    pub(crate) fitted: u64,
}

impl Counts {
    pub(crate) fn add(&mut self, other: &Counts) {
        self.witnessed += other.witnessed;
        self.separated += other.separated;
        self.inside += other.inside;
        self.paired += other.paired;
        self.fitted += other.fitted;
    }
}

impl Chunk {
    /// `test` on `tuple`, the reference's answer: certificates of "no" first, else the fit.
    fn decide(&mut self, d: &SolidDecider, tuple: &[u32], test: Test) -> bool {
        let problem = d.problem;
        if test == Test::Witnessed {
            self.counts.witnessed += 1;
            return true;
        }
        if self.direction.is_some_and(|y| problem.separates(tuple, &test, &y)) {
            self.counts.separated += 1;
            return false;
        }
        if let (Test::Cone(b), [i, j]) = (&test, tuple) {
            if let Some(y) = problem.line_direction(*i, *j) {
                let y = if b.dot(&y) < 0.0 { -y } else { y };
                if problem.separates(tuple, &test, &y) {
                    self.counts.separated += 1;
                    return false;
                }
            }
        }
        d.gather(tuple, &test, &mut self.points);
        let warm: Option<P6> = self.direction.map(|y| std::array::from_fn(|c| y[c] as f32));
        if let Some(y) = separate(&self.points, warm.as_ref(), SEARCH_MARGIN) {
            if let Some(y) = Wrench6::from_fn(|r, _| y[r] as f64).try_normalize(0.0) {
                if problem.separates(tuple, &test, &y) {
                    self.direction = Some(y);
                    self.counts.separated += 1;
                    return false;
                }
            }
        }
        if test == Test::Hull {
            let (decided, direction) = problem.hull_certificate(tuple);
            if direction.is_some() {
                self.direction = direction;
            }
            match decided {
                Some(true) => {
                    self.counts.inside += 1;
                    return true;
                }
                Some(false) => {
                    self.counts.separated += 1;
                    return false;
                }
                None => {}
            }
        }
        self.counts.fitted += 1;
        let (held, direction) = problem.fit(tuple, test);
        if let Some(y) = direction.filter(|y| y.iter().all(|v| v.is_finite())) {
            self.direction = Some(y);
        }
        held
    }
}

pub(super) struct SolidFiller<'a> {
    decider: SolidDecider<'a>,
    counts: std::sync::Mutex<Counts>,
}

impl<'a> SolidFiller<'a> {
    pub(super) fn new(problem: &'a SolidProblem) -> Result<Self> {
        Ok(SolidFiller { decider: SolidDecider::new(problem)?, counts: Default::default() })
    }
}

impl Filler for SolidFiller<'_> {
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()> {
        let d = &self.decider;
        let bit_count = id.bit_count(d.binomials.n()).expect("map size checked before generation");
        d.prepare(id);
        out.par_chunks_mut(CHUNK_WORDS).enumerate().for_each(|(c, words)| {
            let start = (first_word + (c * CHUNK_WORDS) as u64) * 32;
            let end = (start + words.len() as u64 * 32).min(bit_count);
            let mut set = |bit: u64| words[((bit - start) / 32) as usize] |= 1 << (bit % 32);
            let mut chunk = Chunk::default();
            match id.kind {
                MapKind::Equilibrium => walk_equilibrium(&d.binomials, id.k, start..end, |bit, t| {
                    if d.equilibrium(t, &mut chunk) {
                        set(bit)
                    }
                }),
                MapKind::Regrasp => walk_regrasp(&d.binomials, id.k, start..end, |bit, rest, rho| {
                    if d.regrasp(rest, rho, &mut chunk) {
                        set(bit)
                    }
                }),
            }
            self.counts.lock().expect("counts").add(&chunk.counts);
        });
        Ok(())
    }

    fn tile_words(&self) -> Option<u64> {
        Some(self.decider.tile_words())
    }

    fn report(&self) -> Option<serde_json::Value> {
        Some(report(&self.counts.lock().expect("counts")))
    }
}

/// `bench`'s view of the counts.
pub(crate) fn report(c: &Counts) -> serde_json::Value {
    let all = (c.witnessed + c.separated + c.inside + c.paired + c.fitted).max(1) as f64;
    serde_json::json!({
        "witnessed": c.witnessed,
        "separated": c.separated,
        "inside": c.inside,
        "paired": c.paired,
        "fitted": c.fitted,
        "without_fit_fraction": (c.witnessed + c.separated + c.inside + c.paired) as f64 / all,
    })
}
