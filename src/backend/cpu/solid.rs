//! The CPU backend on solids: the reference's own decision on all cores, with the work it need
//! not do taken out, so the bits are the reference's by construction.
//!
//! - Feasibility from the shared compatibility bit matrix.
//! - M_k bits a row at a time: the tuples that share all contacts but the first (consecutive
//!   bits in colex order). Whether the row's fixed contacts can be held at once, and whether
//!   two of them hold alone ([`SolidProblem::held_by_a_pair`]: then so does every feasible
//!   tuple of the row), is asked once per row; rows where every feasible tuple holds (that, or
//!   the adhesion witness) are whole words of the compatibility matrix.
//! - D_k bits come ρ-fastest, so R's own equilibrium is decided once per R (N bits).
//! - Hull tests (b = 0): the directions the [`Pool`] and the row ([`Row`]) keep,
//!   checked on the first contact alone (the pool's by bits); three balanced forces
//!   ([`SolidProblem::balanced`]) the cheap way; for three point contacts a direction lifted
//!   from their plane ([`SolidProblem::lifted_separation`]); the pairs' directions; balanced
//!   forces the thorough way; then the small fit of [`SolidProblem::hull_certificate`], whose
//!   simplex around the origin is a certificate of "yes" and whose stopping point proposes a
//!   direction of "no".
//! - Cone tests (a load), before a fit, certificates of "no" ([`SolidProblem::separates`], whose
//!   margins make them imply the reference's "no"), cheapest first: the direction that
//!   separated the worker's previous tuple; for two contacts, the moment about their line
//!   ([`SolidProblem::line_direction`]); the f32 search of [`crate::backend::separate`], started
//!   from the previous direction. Cone members are still decided by the fit
//!   (docs/BACKENDS.md, "Solids").

use super::super::separate::{separate, P6};
use super::super::shared::SEARCH_MARGIN;
use super::super::{walk_regrasp, walk_rows, Filler};
use super::pool::{Mask, Pool};
use crate::index::{Binomials, MapId, MapKind, MAX_K};
use crate::model::convex::Face;
use crate::model::decide::feasible_by;
use crate::model::solid::{Forces, Load, SolidProblem, Test, Wrench6};
use crate::Result;
use rayon::prelude::*;
use std::ops::Range;

/// Output words per parallel chunk (a [`Chunk`] carries its directions from one to the next
/// within a rayon job).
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
    /// A separating direction for each pair outside M₂, once a hull test of three or more
    /// contacts asks ([`Self::prepare`]).
    pairs: std::sync::OnceLock<PairTable>,
}

/// Most pairs [`PairTable`] keeps (24 bytes each, 25 while it is built: 101 MB, N ≈ 2900); beyond, M₂ is decided
/// pair by pair as before and hull tests go without the pairs' directions.
const PAIR_DIRECTIONS: usize = 1 << 22;

/// For each pair outside M₂ a direction that separates its hull from the origin (f32; NaN where
/// the decision left none, and for the pairs of M₂), by the pair's colex rank.
/// A hull test's tuple is outside its hull wherever such a direction of two of its contacts
/// also separates the others' edge wrenches: the nearest point of a pair's hull is often the
/// nearest of the tuple's, so this settles most of the tuples that the row's own directions
/// do not, without a fit.
struct PairTable {
    directions: Vec<P6>,
}

impl PairTable {
    fn rank(i: u32, j: u32) -> usize {
        let (i, j) = (i.min(j) as usize, i.max(j) as usize);
        i + j * (j - 1) / 2
    }

    /// The pair's direction as a unit f64 functional, if it has one.
    fn direction(&self, i: u32, j: u32) -> Option<Wrench6> {
        let y = &self.directions[Self::rank(i, j)];
        if y[0].is_nan() {
            return None;
        }
        Wrench6::from_fn(|r, _| y[r] as f64).try_normalize(0.0)
    }
}

impl<'a> SolidDecider<'a> {
    pub(crate) fn new(problem: &'a SolidProblem) -> Result<Self> {
        let n = problem.records.len();
        let (compat, stride) = super::super::compat_bits(n, |i, j| problem.compatible(i, j))?;
        let per_contact = problem.edges_per_contact();
        let points =
            problem.records.iter().flat_map(|r| r.edges.iter().map(|g| std::array::from_fn(|c| g[c] as f32))).collect();
        let binomials = Binomials::new(n);
        Ok(SolidDecider { problem, binomials, compat, stride, points, per_contact, pairs: Default::default() })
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
        self.decide_feasible(tuple, chunk)
    }

    /// I ∈ M_k for a feasible tuple.
    fn decide_feasible(&self, tuple: &[u32], chunk: &mut Chunk) -> bool {
        let test = self.problem.equilibrium_test(tuple);
        if self.problem.held_by_a_pair(tuple, &test) {
            chunk.counts.paired += 1;
            return true;
        }
        chunk.decide(self, tuple, test)
    }

    /// [`Self::equilibrium`] for the row of tuples (a, rest…), a in `firsts`, into `out`; what
    /// the row's fixed contacts settle is asked once: whether they can be held at once, and,
    /// under the hull test, whether two of them hold alone. Where every feasible tuple of the
    /// row is a member (the adhesion witness, or such a pair), the row is the AND of the
    /// compatibility rows of `rest`, 32 bits at a time.
    fn equilibrium_row(&self, rest: &[u32], firsts: Range<u32>, chunk: &mut Chunk, out: &mut RowBits) {
        let mut tuple = [0u32; MAX_K];
        let k = rest.len() + 1;
        tuple[1..k].copy_from_slice(rest);
        if rest.is_empty() {
            firsts.filter(|&a| self.equilibrium(&[a], chunk)).for_each(|a| out.set(a));
            return;
        }
        if !self.feasible(rest) {
            return;
        }
        let load = self.problem.load();
        if load == Load::Witnessed {
            chunk.counts.witnessed += self.feasible_run(rest, firsts, out);
            return;
        }
        if load == Load::None && k >= 3 && self.problem.some_pair_held(rest) {
            chunk.counts.paired += self.feasible_run(rest, firsts, out);
            return;
        }
        for a in firsts.filter(|&a| rest.iter().all(|&r| self.compatible(r, a))) {
            tuple[0] = a;
            if self.decide_feasible(&tuple[..k], chunk) {
                out.set(a);
            }
        }
    }

    /// Set the bits of the a in `firsts` that are compatible with every contact of `rest`, by
    /// whole words of the compatibility matrix; returns how many.
    fn feasible_run(&self, rest: &[u32], firsts: Range<u32>, out: &mut RowBits) -> u64 {
        let mut members = 0;
        let mut a = firsts.start;
        while a < firsts.end {
            let word = a as usize / 32;
            let upto = ((word as u32 + 1) * 32).min(firsts.end);
            let row = rest.iter().fold(!0u32, |m, &r| m & self.compat[r as usize * self.stride + word]);
            let count = upto - a;
            let bits = (row >> (a % 32)) & (u32::MAX >> (32 - count));
            members += bits.count_ones() as u64;
            out.or_run(a, bits, count);
            a = upto;
        }
        members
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
    /// that asks it (outside the fill's parallel loop); with it, up to [`PAIR_DIRECTIONS`]
    /// pairs, the [`PairTable`] that hull tests try before their fit.
    pub(crate) fn prepare(&self, id: MapId) {
        if !self.problem.needs_pairs(id) {
            return;
        }
        let n = self.binomials.n();
        if n * n.saturating_sub(1) / 2 > PAIR_DIRECTIONS {
            self.problem.prepare_pairs(|i, j| self.equilibrium(&[i, j], &mut Chunk::default()));
            return;
        }
        // M₂ goes to the problem's bit matrix; only the directions stay here.
        self.pairs.get_or_init(|| {
            let (held, table) = self.pair_table();
            self.problem.prepare_pairs(|i, j| held[PairTable::rank(i, j)]);
            table
        });
    }

    /// Every pair decided (M₂ by colex rank) with the table of directions, the rows j of the
    /// pairs (i, j), i < j, in parallel, each into its own slice. The direction that decided a
    /// pair's "no" ([`Chunk`]'s `separated_by`) is the pair's.
    fn pair_table(&self) -> (Vec<bool>, PairTable) {
        let n = self.binomials.n();
        let count = n * n.saturating_sub(1) / 2;
        let (mut held, mut directions) = (vec![false; count], vec![[f32::NAN; 6]; count]);
        // Row j is ranks j(j − 1)/2 .. j(j + 1)/2.
        let (mut h, mut d) = (&mut held[..], &mut directions[..]);
        let mut rows = Vec::with_capacity(n);
        for j in 1..n {
            let (row_held, rest_held) = std::mem::take(&mut h).split_at_mut(j);
            let (row_directions, rest_directions) = std::mem::take(&mut d).split_at_mut(j);
            rows.push((j as u32, row_held, row_directions));
            (h, d) = (rest_held, rest_directions);
        }
        rows.into_par_iter().for_each(|(j, held, directions)| {
            let mut chunk = Chunk::default();
            for i in 0..j {
                held[i as usize] = self.equilibrium(&[i, j], &mut chunk);
                // Set only by this pair's own certificate of "no" (taken, so never a stale one).
                if let Some(y) = chunk.separated_by.take() {
                    debug_assert!(!held[i as usize] && self.problem.separates_hull(&[i, j], &y));
                    directions[i as usize] = std::array::from_fn(|c| y[c] as f32);
                }
            }
        });
        (held, PairTable { directions })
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

/// What a worker carries from test to test, through the chunks of one rayon job in a fill: the
/// last direction that separated a cone test or that its fit found, the current row's kept
/// directions and face and the pool (hull tests), the last R of D_k and whether it holds, the
/// search's scratch, and what decided its tests. None of it changes an answer, only which
/// certificate gives it.
#[derive(Default)]
pub(crate) struct Chunk {
    direction: Option<Wrench6>,
    row: Row,
    held: Option<(Vec<u32>, bool)>,
    points: Vec<P6>,
    pool: Pool,
    /// The direction that separated the last hull test certified "no", for the pair table.
    separated_by: Option<Wrench6>,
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
    /// Three balanced forces ([`SolidProblem::balanced`]), a hull test's "yes" without a fit.
    pub(crate) balanced: u64,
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
        self.balanced += other.balanced;
        self.paired += other.paired;
        self.fitted += other.fitted;
    }
}

impl Chunk {
    /// `test` on `tuple`, the reference's answer: certificates first, else the fit.
    fn decide(&mut self, d: &SolidDecider, tuple: &[u32], test: Test) -> bool {
        let decided = match test {
            Test::Witnessed => {
                self.counts.witnessed += 1;
                return true;
            }
            Test::Hull => self.certify_hull(d, tuple),
            Test::Cone(b) => self.separate_cone(d, tuple, &b).then_some(false),
        };
        if let Some(held) = decided {
            return held;
        }
        self.counts.fitted += 1;
        let (held, direction) = d.problem.fit(tuple, test);
        if let Some(y) = direction.filter(|y| y.iter().all(|v| v.is_finite())) {
            match test {
                Test::Hull if d.problem.separates_hull(tuple, &y) => {
                    self.row.keep(y);
                    self.separated_by = Some(y);
                }
                Test::Cone(_) => self.direction = Some(y),
                _ => {}
            }
        }
        held
    }

    /// The hull test by certificate where one settles it, cheapest first (docs/BACKENDS.md,
    /// "Solids"): a direction of the pool or of the row; three balanced forces near
    /// the normals' meeting point; for three point contacts, a direction lifted from their
    /// plane ([`SolidProblem::lifted_separation`]); a direction that separates a pair of the
    /// first contact with another ([`PairTable`]); balanced forces found by clipping for three
    /// contacts ([`SolidProblem::balanced_by`]: the two ways are one certificate, asked in two
    /// parts; for four, clipping on each of their triples cost more than it saved); else the
    /// small fit's simplex or direction ([`SolidProblem::hull_certificate`]). The f32 search is
    /// not asked: it separates few of the tuples that get this far.
    fn certify_hull(&mut self, d: &SolidDecider, tuple: &[u32]) -> Option<bool> {
        let problem = d.problem;
        let (first, rest) = tuple.split_at(1);
        self.row.enter(problem, rest, &mut self.pool);
        let kept = self.pool.separates(problem, first[0], &self.row.mask);
        if let Some(y) = kept.or_else(|| self.row.separates(problem, first, &mut self.pool)) {
            return self.separated(y, false);
        }
        if problem.balanced_by(tuple, Forces::NearAxes) {
            self.counts.balanced += 1;
            return Some(true);
        }
        if let Some(y) = problem.lifted_separation(tuple) {
            return self.separated(y, true);
        }
        if let Some(table) = d.pairs.get().filter(|_| rest.len() >= 2) {
            let mut pairs = rest.iter().filter_map(|&r| table.direction(first[0], r));
            if let Some(y) = pairs.find(|y| problem.separates_hull(tuple, y)) {
                return self.separated(y, true);
            }
        }
        if tuple.len() == 3 && problem.balanced_by(tuple, Forces::InsidePyramids) {
            self.counts.balanced += 1;
            return Some(true);
        }
        let face = self.row.face.get_or_insert_with(|| problem.rest_face(rest));
        match problem.hull_certificate_from(tuple, face) {
            (Some(true), _) => {
                self.counts.inside += 1;
                Some(true)
            }
            (Some(false), Some(y)) => self.separated(y, true),
            _ => None,
        }
    }

    /// A hull test's "no" by direction `y`, which the row keeps if it is `new` to it.
    fn separated(&mut self, y: Wrench6, new: bool) -> Option<bool> {
        if new {
            self.row.keep(y);
        }
        self.separated_by = Some(y);
        self.counts.separated += 1;
        Some(false)
    }

    /// Whether a certificate separates b̂ from the cone of `tuple`: the chunk's last direction,
    /// the line through two contacts, or the f32 search.
    fn separate_cone(&mut self, d: &SolidDecider, tuple: &[u32], b: &Wrench6) -> bool {
        let (problem, test) = (d.problem, Test::Cone(*b));
        if self.direction.is_some_and(|y| problem.separates(tuple, &test, &y)) {
            self.counts.separated += 1;
            return true;
        }
        if let [i, j] = tuple {
            if let Some(y) = problem.line_direction(*i, *j) {
                let y = if b.dot(&y) < 0.0 { -y } else { y };
                if problem.separates(tuple, &test, &y) {
                    self.counts.separated += 1;
                    return true;
                }
            }
        }
        d.gather(tuple, &test, &mut self.points);
        let warm: Option<P6> = self.direction.map(|y| std::array::from_fn(|c| y[c] as f32));
        let found = separate(&self.points, warm.as_ref(), SEARCH_MARGIN)
            .and_then(|y| Wrench6::from_fn(|r, _| y[r] as f64).try_normalize(0.0))
            .filter(|y| problem.separates(tuple, &test, y));
        if found.is_some() {
            self.direction = found;
            self.counts.separated += 1;
        }
        found.is_some()
    }
}

/// Most directions a row keeps ([`Row`]).
const ROW_DIRECTIONS: usize = 8;
/// Tuples a row's direction separates before it moves to the pool (1 to 16 measured alike
/// within the noise of a shared machine).
const PROMOTE: u32 = 8;

/// Directions that separate the hull test's fixed contacts of the current row (all of a
/// tuple's contacts but the first, which varies fastest in colex order), most recently useful
/// first. A tuple of the row is then separated by one of them exactly when that one separates
/// the first contact's edge wrenches too ([`SolidProblem::separates_hull`]): a check of m
/// dot products instead of a search, and one direction often serves many contacts. One that
/// has served [`PROMOTE`] tuples moves to the pool, where checking it costs a bit, not m dot
/// products: promoting every new direction cost more in bits computed than it saved.
#[derive(Default)]
struct Row {
    rest: Vec<u32>,
    /// Directions found in this row or kept from rows before (those that separate `rest` too),
    /// with how many tuples each has separated, the one it was found on included.
    directions: Vec<(Wrench6, u32)>,
    /// The pool's directions that separate `rest`.
    mask: Mask,
    /// [`SolidProblem::rest_face`] of `rest`, once asked.
    face: Option<Face>,
}

impl Row {
    /// Move to the row of `rest`, keeping the directions that separate it too.
    fn enter(&mut self, problem: &SolidProblem, rest: &[u32], pool: &mut Pool) {
        if self.rest != rest {
            self.rest.clear();
            self.rest.extend_from_slice(rest);
            self.directions.retain(|(y, _)| problem.separates_hull(rest, y));
            self.mask = pool.mask(problem, rest);
            self.face = None;
        }
    }

    /// Whether a kept direction separates `first`'s edge wrenches (and so the whole tuple);
    /// the one that does moves to the front, and to the pool once it has served [`PROMOTE`] tuples.
    fn separates(&mut self, problem: &SolidProblem, first: &[u32], pool: &mut Pool) -> Option<Wrench6> {
        let at = self.directions.iter().position(|(y, _)| problem.separates_hull(first, y))?;
        let (y, served) = &mut self.directions[at];
        *served += 1;
        let y = *y;
        if *served >= PROMOTE {
            self.directions.remove(at);
            pool.keep(problem, y);
            self.mask = pool.mask(problem, &self.rest);
        } else {
            self.directions[..=at].rotate_right(1);
        }
        Some(y)
    }

    /// Keep `y`, which separates a whole tuple of this row.
    fn keep(&mut self, y: Wrench6) {
        self.directions.truncate(ROW_DIRECTIONS - 1);
        self.directions.insert(0, (y, 1));
    }
}

/// Where a row's bits go: the chunk's words, with a = `first` at bit `offset` of them.
struct RowBits<'w> {
    words: &'w mut [u32],
    offset: u64,
    first: u32,
}

impl RowBits<'_> {
    fn set(&mut self, a: u32) {
        let at = self.offset + (a - self.first) as u64;
        self.words[(at / 32) as usize] |= 1 << (at % 32);
    }

    /// OR in `count` ≤ 32 bits for a, a + 1, …, taken from the low bits of `bits`.
    fn or_run(&mut self, a: u32, bits: u32, count: u32) {
        let at = self.offset + (a - self.first) as u64;
        let (word, shift) = ((at / 32) as usize, (at % 32) as u32);
        self.words[word] |= bits << shift;
        if shift > 0 && shift + count > 32 {
            self.words[word + 1] |= bits >> (32 - shift);
        }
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
        out.par_chunks_mut(CHUNK_WORDS).enumerate().for_each_init(Chunk::default, |chunk, (c, words)| {
            let start = (first_word + (c * CHUNK_WORDS) as u64) * 32;
            let end = (start + words.len() as u64 * 32).min(bit_count);
            match id.kind {
                MapKind::Equilibrium => walk_rows(&d.binomials, id.k, start..end, |bit, rest, firsts| {
                    let mut out = RowBits { words, offset: bit - start, first: firsts.start };
                    d.equilibrium_row(rest, firsts, chunk, &mut out)
                }),
                MapKind::Regrasp => walk_regrasp(&d.binomials, id.k, start..end, |bit, rest, rho| {
                    if d.regrasp(rest, rho, chunk) {
                        words[((bit - start) / 32) as usize] |= 1 << (bit % 32)
                    }
                }),
            }
            self.counts.lock().expect("counts").add(&std::mem::take(&mut chunk.counts));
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
    let all = (c.witnessed + c.separated + c.inside + c.balanced + c.paired + c.fitted).max(1) as f64;
    serde_json::json!({
        "witnessed": c.witnessed,
        "separated": c.separated,
        "inside": c.inside,
        "balanced": c.balanced,
        "paired": c.paired,
        "fitted": c.fitted,
        "without_fit_fraction": (c.witnessed + c.separated + c.inside + c.balanced + c.paired) as f64 / all,
    })
}
