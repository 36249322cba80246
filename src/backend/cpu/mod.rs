//! The SIMD multi-core CPU backend: f32 certificates on all cores, bit-identical to the
//! reference because every tuple the f32 path cannot certify is decided by the reference code.
//!
//! Tuple loop: a *row* fixes every contact but one; its lanes are consecutive bits. For M_k the
//! free contact is the smallest index i_1 (colex order puts it fastest); for D_k it is the
//! removed finger ρ. Per row: the row's generators, their cross products and determinants, and
//! the AND of the compatibility rows of its contacts (feasibility of 32 lanes is one word
//! operation). Per block of 32 lanes: the remaining determinants, the certificates, and the
//! reference for the few lanes left uncertain. Each thread fills whole output words.

// Index loops over lanes and generator indices are the idiom the vectoriser and the paper's
// notation both want here.
#![allow(clippy::needless_range_loop)]

mod lanes;
mod pool;
pub(crate) mod solid;

use super::{Backend, Filler};
use crate::index::{next_colex, ones, Binomials, MapId, MapKind, MAX_K};
use crate::model::{decide, ModelRef, Problem};
use crate::Result;
use lanes::{
    certify, hull_member, separated, signs, targets, Certs, LaneGens, Lanes, Pulls, RowCone, RowGens, Signs, V3Ref, L,
    V3,
};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// f32 SIMD (AVX-512 / AVX2 / NEON by run-time dispatch) on all cores.
#[derive(Clone, Copy, Debug)]
pub struct Cpu {
    band: f32,
}

impl Cpu {
    /// The backend with the proven certificate band ([`lanes::BAND`]).
    pub const fn new() -> Cpu {
        Cpu { band: lanes::BAND }
    }

    /// The backend with certificates that trust values down to `band` instead. Below the
    /// proven bound the maps are wrong; tests use this to show that the band matters.
    pub const fn with_band(band: f32) -> Cpu {
        Cpu { band }
    }
}

impl Default for Cpu {
    fn default() -> Cpu {
        Cpu::new()
    }
}

/// Output words per parallel chunk.
const CHUNK_WORDS: usize = 4096;

impl Backend for Cpu {
    fn name(&self) -> &'static str {
        "cpu"
    }

    /// 8 Mbit: a fraction of a second even for adhesive M maps, so that Ctrl-C between tiles
    /// is prompt, and still 64 chunks for the threads.
    fn tile_words(&self) -> u64 {
        1 << 18
    }

    fn prepare<'a>(&self, model: ModelRef<'a>) -> Result<Box<dyn Filler + 'a>> {
        match model {
            ModelRef::Plane(problem) => Ok(Box::new(CpuFiller::new(problem, self.band)?)),
            ModelRef::Space(problem) => Ok(Box::new(solid::SolidFiller::new(problem)?)),
        }
    }
}

/// Per-thread signs and targets of one block, allocated once per chunk.
struct Scratch {
    signs: Signs,
    bhat: V3,
    /// The hull member certificate to try first ([`hull_member`]).
    hint: Option<usize>,
}

impl Scratch {
    fn new() -> Scratch {
        Scratch { signs: Signs::new(), bhat: [[0.0; L]; 3], hint: None }
    }
}

/// Per-contact data in lane-friendly layout (structure of arrays, padded to whole blocks).
struct Soa {
    edge: [[Vec<f32>; 3]; 2],
    cross: [Vec<f32>; 3],
    dot: Vec<f32>,
    /// Push wrench G_i n_i (x, y, z) and its norm.
    pull: [Vec<f64>; 4],
}

struct CpuFiller<'a> {
    problem: &'a Problem,
    binomials: Binomials,
    soa: Soa,
    /// Compatibility bit matrix: bit j of row i set when contacts i and j can be touched
    /// together (SPEC §1 feasibility, decided by the reference's f64 test).
    compat: Vec<u32>,
    stride: usize,
    certs: Vec<Certs>,
    band: f32,
    /// Lanes the certificates left to the reference, for `report`.
    unsure: AtomicU64,
}

impl<'a> CpuFiller<'a> {
    fn new(problem: &'a Problem, band: f32) -> Result<Self> {
        let n = problem.n();
        let padded = n.div_ceil(L) * L;
        let pick =
            |f: &dyn Fn(usize) -> f32| -> Vec<f32> { (0..padded).map(|i| if i < n { f(i) } else { 0.0 }).collect() };
        let rec = &problem.records;
        let edge = [0, 1].map(|e| [0, 1, 2].map(|c| pick(&|i| rec[i].edges[e][c] as f32)));
        let cross = [0, 1, 2].map(|c| pick(&|i| rec[i].edges[0].cross(&rec[i].edges[1])[c] as f32));
        let dot = pick(&|i| rec[i].edges[0].dot(&rec[i].edges[1]) as f32);
        let pick64 =
            |f: &dyn Fn(usize) -> f64| -> Vec<f64> { (0..padded).map(|i| if i < n { f(i) } else { 0.0 }).collect() };
        let pull = [0, 1, 2, 3].map(|c| pick64(&|i| if c < 3 { rec[i].push[c] } else { rec[i].push_norm }));
        let (compat, stride) = super::compat_matrix(problem)?;
        let certs = (0..=2 * MAX_K).map(Certs::new).collect();
        Ok(CpuFiller {
            problem,
            binomials: Binomials::new(n),
            soa: Soa { edge, cross, dot, pull },
            compat,
            stride,
            certs,
            band,
            unsure: AtomicU64::new(0),
        })
    }

    fn compat_row(&self, i: u32) -> &[u32] {
        &self.compat[i as usize * self.stride..][..self.stride]
    }

    fn row_gens(&self, contacts: &[u32]) -> RowGens {
        let mut g = [[0.0f64; 3]; 2 * MAX_K];
        for (pair, &i) in g.chunks_exact_mut(2).zip(contacts) {
            for (g, w) in pair.iter_mut().zip(self.problem.records[i as usize].edges) {
                *g = [w.x, w.y, w.z];
            }
        }
        RowGens::new(&g[..2 * contacts.len()], self.band)
    }

    fn load<'s>(&self, v: &'s [Vec<f32>; 3], base: usize) -> V3Ref<'s> {
        [lanes_at(&v[0], base), lanes_at(&v[1], base), lanes_at(&v[2], base)]
    }

    /// Feasibility of the 32 lanes of block `blk` with every contact of `row`.
    fn feasible_block(&self, row: &[u32], blk: usize) -> u32 {
        row.iter().fold(!0u32, |acc, &i| acc & self.compat_row(i)[blk])
    }

    /// Fill the chunk of M_k (k ≥ 2) starting at bit `start`.
    fn fill_equilibrium(&self, k: usize, start: u64, out: &mut [u32]) {
        let p = self.problem;
        let end = start + out.len() as u64 * 32;
        let bit_count = MapId::m(k).bit_count(p.n()).expect("checked");
        let end = end.min(bit_count);
        if start >= end {
            return;
        }
        let certs = &self.certs[2 * k];
        let unloaded = p.params.unloaded();
        let witnessed = p.params.witnessed();
        let mut scratch = Scratch::new();
        let mut t = [0u32; MAX_K];
        self.binomials.unrank(start, k, &mut t[..k]);
        let mut lo = t[0] as usize;
        loop {
            let mut row_at = [0u32; MAX_K];
            row_at[..k - 1].copy_from_slice(&t[1..k]);
            let row = &row_at[..k - 1];
            let base = self.binomials.rank(&t[..k]) - t[0] as u64;
            let hi = (row[0] as u64).min(end - base) as usize;
            if decide::feasible(p, row) {
                // Under the adhesion witness the words are the feasibility: no generators.
                let gens = (!witnessed).then(|| self.row_gens(row));
                for blk in lo / L..hi.div_ceil(L) {
                    let lanes = lane_mask(blk, lo, hi);
                    let feasible = self.feasible_block(row, blk) & lanes;
                    if feasible == 0 {
                        continue;
                    }
                    let bits = match &gens {
                        None => feasible,
                        Some(gens) => self.block_equilibrium(certs, gens, row, blk, feasible, unloaded, &mut scratch),
                    };
                    or_bits(out, (base + (blk * L) as u64) as i64 - start as i64, bits);
                }
            }
            if base + row[0] as u64 >= end {
                break;
            }
            t[0] = row[0] - 1;
            if !next_colex(&mut t[..k], p.n() as u32) {
                break;
            }
            lo = 0;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn block_equilibrium(
        &self,
        certs: &Certs,
        gens: &RowGens,
        row: &[u32],
        blk: usize,
        feasible: u32,
        unloaded: bool,
        scratch: &mut Scratch,
    ) -> u32 {
        let p = self.problem;
        let s = &self.soa;
        let b0 = blk * L;
        let lane = LaneGens {
            e: [self.load(&s.edge[0], b0), self.load(&s.edge[1], b0)],
            cross: self.load(&s.cross, b0),
            dot: lanes_at(&s.dot, b0),
        };
        let Scratch { signs: sg, bhat, hint } = scratch;
        let zero = if unloaded { 0 } else { self.equilibrium_targets(row, b0, bhat) };
        let bhat = (!unloaded).then_some(&*bhat);
        let todo = feasible & !zero;
        let (inside, outside) = if unloaded {
            // The hull test: the row's planes first, then the tetrahedron that proved the most
            // lanes of the last block that needed the full test, then that test.
            let early = separated(gens, &lane, self.band) & todo;
            let rest = todo & !early;
            let guess = match (rest, *hint) {
                (0, _) => 0,
                (_, Some(cert)) => hull_member(certs, gens, &lane, cert, self.band, sg) & rest,
                (_, None) => 0,
            };
            if rest & !guess == 0 {
                (guess, early)
            } else {
                signs(&certs.tables, gens, Some(&lane), None, self.band, sg);
                *hint = certs.best_hull_member(sg, rest & !guess).or(*hint);
                // Keep what the cheap proofs settled: the full test evaluates the same
                // determinants in another order and could leave such a lane unsure.
                let (inside, outside) = certify(certs, sg, false, todo);
                let (inside, outside) = (inside | guess, outside | early);
                (inside & !outside, outside & !inside)
            }
        } else {
            signs(&certs.tables, gens, Some(&lane), bhat, self.band, sg);
            certify(certs, sg, true, todo)
        };
        let mut bits = inside & todo;
        let unsure = feasible & !((inside | outside) & todo);
        self.count_unsure(unsure);
        let mut tuple = [0u32; MAX_K];
        tuple[1..=row.len()].copy_from_slice(row);
        for l in ones(unsure) {
            tuple[0] = (b0 + l as usize) as u32;
            if decide::holds(p, &tuple[..=row.len()]) {
                bits |= 1 << l;
            }
        }
        bits
    }

    fn count_unsure(&self, lanes: u32) {
        if lanes != 0 {
            self.unsure.fetch_add(lanes.count_ones() as u64, Ordering::Relaxed);
        }
    }

    /// b̂_M per lane and the lanes where b_M counts as zero, with the reference's exact f64
    /// operation order (`decide::equilibrium_target`: 0 + the lane contact, then the row).
    fn equilibrium_targets(&self, row: &[u32], b0: usize, bhat: &mut V3) -> u32 {
        let mut then = [[0.0; 4]; MAX_K];
        for (t, &r) in then.iter_mut().zip(row) {
            let rec = &self.problem.records[r as usize];
            *t = [rec.push[0], rec.push[1], rec.push[2], rec.push_norm];
        }
        let pulls = Pulls { lane: self.pulls_at(b0), from_zero: true, then: &then[..row.len()] };
        targets(&decide::Load::of(self.problem), &pulls, bhat)
    }

    /// The push wrenches and norms of the `L` contacts from `b0` on.
    fn pulls_at(&self, b0: usize) -> [&[f64; L]; 4] {
        self.soa
            .pull
            .each_ref()
            .map(|v| v[b0..b0 + L].try_into().expect("per-contact arrays are padded to whole blocks"))
    }

    /// Fill the chunk of D_k starting at bit `start`.
    fn fill_regrasp(&self, k: usize, start: u64, out: &mut [u32]) {
        let p = self.problem;
        let n = p.n() as u64;
        let end = (start + out.len() as u64 * 32).min(MapId::d(k).bit_count(p.n()).expect("checked"));
        if start >= end {
            return;
        }
        let certs = &self.certs[2 * (k - 1)];
        let unloaded = p.params.unloaded();
        let mut scratch = Scratch::new();
        let mut cone = RowCone::new();
        let mut rest = [0u32; MAX_K];
        let rest = &mut rest[..k - 1];
        let (rank, lo) = self.binomials.split_regrasp_bit(start);
        self.binomials.unrank(rank, k - 1, rest);
        let mut lo = lo as usize;
        loop {
            let base = self.binomials.regrasp_bit(rest, 0);
            let hi = n.min(end - base) as usize;
            if decide::feasible(p, rest) && decide::holds(p, rest) {
                // Unloaded, b_D = 0 and R ∈ M_{k−1} suffices: the words are the feasibility.
                let gens = (!unloaded).then(|| self.row_gens(rest));
                if let Some(gens) = &gens {
                    cone.compile(certs, gens, self.band, &mut scratch.signs);
                }
                for blk in lo / L..hi.div_ceil(L) {
                    let feasible = self.feasible_block(rest, blk) & lane_mask(blk, lo, hi);
                    if feasible != 0 {
                        let bits = match &gens {
                            None => feasible,
                            Some(gens) => self.block_regrasp(certs, gens, &cone, rest, blk, feasible, &mut scratch),
                        };
                        or_bits(out, (base + (blk * L) as u64) as i64 - start as i64, bits);
                    }
                }
            }
            if base + n >= end || !next_colex(rest, n as u32) {
                break;
            }
            lo = 0;
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn block_regrasp(
        &self,
        certs: &Certs,
        gens: &RowGens,
        cone: &RowCone,
        rest: &[u32],
        blk: usize,
        feasible: u32,
        scratch: &mut Scratch,
    ) -> u32 {
        let p = self.problem;
        let b0 = blk * L;
        let Scratch { signs: sg, bhat, .. } = scratch;
        let zero = self.regrasp_targets(rest, b0, bhat);
        let todo = feasible & !zero;
        signs(&certs.tables, gens, None, Some(bhat), self.band, sg);
        let (inside, outside) = cone.certify(sg);
        let mut bits = (inside & todo) | (feasible & zero);
        let unsure = todo & !(inside | outside);
        self.count_unsure(unsure);
        for l in ones(unsure) {
            if decide::resists_pull_off(p, rest, (b0 + l as usize) as u32) {
                bits |= 1 << l;
            }
        }
        bits
    }

    /// b̂_D per lane and the zero lanes, in `decide::regrasp_target`'s operation order (ρ, then
    /// what the rest pulls).
    fn regrasp_targets(&self, rest: &[u32], b0: usize, bhat: &mut V3) -> u32 {
        let (own, own_scale) = decide::remaining_pulls(self.problem, rest);
        let then = [[own[0], own[1], own[2], own_scale]];
        targets(
            &decide::Load::of(self.problem),
            &Pulls { lane: self.pulls_at(b0), from_zero: false, then: &then },
            bhat,
        )
    }
}

/// The `L` values of `v` from `base` on, borrowed.
fn lanes_at(v: &[f32], base: usize) -> &Lanes {
    v[base..base + L].try_into().expect("per-contact arrays are padded to whole blocks")
}

/// Lanes of block `blk` inside [lo, hi).
fn lane_mask(blk: usize, lo: usize, hi: usize) -> u32 {
    let (a, b) = (lo.max(blk * L) - blk * L, hi.min(blk * L + L) - blk * L);
    if b <= a {
        0
    } else {
        (((1u64 << b) - 1) & !((1u64 << a) - 1)) as u32
    }
}

/// OR the 32 bits of `mask` into `out` starting at bit `pos` (which may be negative or run past
/// the end; bits outside `out` are dropped).
fn or_bits(out: &mut [u32], pos: i64, mask: u32) {
    if mask == 0 {
        return;
    }
    let (word, shift) = (pos.div_euclid(32), pos.rem_euclid(32));
    let v = (mask as u64) << shift;
    for (w, part) in [(word, v as u32), (word + 1, (v >> 32) as u32)] {
        if part != 0 && w >= 0 && (w as usize) < out.len() {
            out[w as usize] |= part;
        }
    }
}

impl Filler for CpuFiller<'_> {
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()> {
        if id == MapId::m(1) {
            return super::fill_singles(self.problem, first_word, out);
        }
        out.par_chunks_mut(CHUNK_WORDS).enumerate().for_each(|(c, words)| {
            let start = (first_word + (c * CHUNK_WORDS) as u64) * 32;
            match id.kind {
                MapKind::Equilibrium => self.fill_equilibrium(id.k, start, words),
                MapKind::Regrasp => self.fill_regrasp(id.k, start, words),
            }
        });
        Ok(())
    }

    fn report(&self) -> Option<serde_json::Value> {
        Some(serde_json::json!({ "unsure": self.unsure.load(Ordering::Relaxed) }))
    }
}
