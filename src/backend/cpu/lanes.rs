//! The f32 lane kernel: the balance targets and determinants of a block of `L` tuples that
//! share all but one contact, each value turned into sign bits as soon as it is formed, then
//! the certificates of [`super::tables`] as word operations on those bits. Straight-line loops
//! over fixed-size lane arrays, compiled once per instruction set by `multiversion` and picked
//! at run time.
//!
//! Every operation is a single IEEE f32 operation (Rust never fuses multiply-adds on its own),
//! so results do not depend on the instruction set, and the error bound behind [`BAND`] holds
//! on every target.

// Index loops over lanes and generator indices are the idiom the vectoriser and the paper's
// notation both want here.
#![allow(clippy::needless_range_loop)]

use crate::backend::tables::{Cert, Tables};
use crate::index::ones;
use crate::model::decide::{is_zero_norm, Load, ZERO_TARGET_REL};
use multiversion::multiversion;

/// (lanes of `v` above `hi`, lanes below `lo`) by the instruction set the enclosing
/// multiversioned kernel is compiled for: a compare and a mask move per 16 lanes where there
/// is one, [`pack_lanes`] elsewhere. A macro, because `match_target!` only works in the body of
/// a `#[multiversion]` function.
macro_rules! pack {
    ($v:expr, $hi:expr, $lo:expr) => {
        multiversion::target::match_target! {
            // SAFETY: `match_target!` takes this arm only where the code around it is
            // compiled for the feature (a multiversioned clone, or a build whose target has it).
            "x86_64+avx512f" => unsafe { x86::pack_avx512($v, $hi, $lo) },
            "x86_64+avx2" => unsafe { x86::pack_avx2($v, $hi, $lo) },
            _ => pack_lanes($v, $hi, $lo),
        }
    };
}

/// Lanes per block: one u32 word of output.
pub(super) const L: usize = 32;
/// One f32 value per lane.
pub(super) type Lanes = [f32; L];
/// A 3-vector per lane.
pub(super) type V3 = [Lanes; 3];
/// A 3-vector per lane, borrowed from the per-contact arrays.
pub(super) type V3Ref<'a> = [&'a Lanes; 3];
pub(super) use crate::backend::shared::{BAND, MAX_GENS, MAX_PAIRS, MAX_VALUES, OPPOSITE};

/// Generators fixed for a row, and the values among them that every lane shares. Fixed-size
/// arrays: a row is set up once per few hundred lanes, and should not allocate.
pub(super) struct RowGens {
    /// Number of row generators mr.
    pub(super) mr: usize,
    /// Unit generators g_0..g_{mr−1}.
    pub(super) g: [[f32; 3]; MAX_GENS],
    /// g_a × g_b for a < b (indexed [a][b]).
    pub(super) cross: [[[f32; 3]; MAX_GENS]; MAX_GENS],
    /// Planes through two row generators, not nearly opposite, with every other row generator
    /// more than the band on their positive side (normal ±g_a × g_b): a lane whose generators
    /// are on that side too is certainly no member of the hull test ([`separated`]). The first
    /// `planes` of `plane`.
    plane: [[f32; 3]; 2 * MAX_PAIRS],
    planes: usize,
}

impl RowGens {
    pub(super) fn new(g64: &[[f64; 3]], band: f32) -> RowGens {
        let mr = g64.len();
        let mut cross = [[[0.0f32; 3]; MAX_GENS]; MAX_GENS];
        for a in 0..mr {
            for b in a + 1..mr {
                let (u, v) = (g64[a], g64[b]);
                cross[a][b] = [
                    (u[1] * v[2] - u[2] * v[1]) as f32,
                    (u[2] * v[0] - u[0] * v[2]) as f32,
                    (u[0] * v[1] - u[1] * v[0]) as f32,
                ];
            }
        }
        let mut g = [[0.0f32; 3]; MAX_GENS];
        for (g, v) in g.iter_mut().zip(g64) {
            *g = v.map(|x| x as f32);
        }
        let mut row = RowGens { mr, g, cross, plane: [[0.0; 3]; 2 * MAX_PAIRS], planes: 0 };
        let dot = |u: &[f32; 3], v: &[f32; 3]| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
        for a in 0..mr {
            for b in a + 1..mr {
                if dot(&g[a], &g[b]) <= OPPOSITE {
                    continue;
                }
                let side = |x: usize| dot(&cross[a][b], &g[x]);
                let others = || (0..mr).filter(|&x| x != a && x != b);
                for sign in [1.0f32, -1.0] {
                    if others().all(|x| sign * side(x) > band) {
                        row.plane[row.planes] = cross[a][b].map(|c| sign * c);
                        row.planes += 1;
                    }
                }
            }
        }
        row
    }
}

/// The lanes that a row's plane proves outside the hull test: both lane generators more than
/// the band on its positive side (the non-member certificate of [`super::tables`] for a pair
/// in the row, with the row's part decided once per row). Most blocks without members are
/// settled here, at two values per plane instead of every certificate value. (The cone test
/// gains nothing from it on the inputs measured: few of its blocks are settled this way.)
#[multiversion(targets("x86_64+avx512f+avx512bw+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn separated(row: &RowGens, lane: &LaneGens<'_>, band: f32) -> u32 {
    let above = |v: &Lanes| -> u32 { pack!(v, band, f32::NEG_INFINITY).0 };
    let mut v: Lanes = [0.0; L];
    let mut outside = 0;
    for plane in &row.plane[..row.planes] {
        dot_const(plane, lane.e[0], &mut v);
        let hit = above(&v);
        dot_const(plane, lane.e[1], &mut v);
        outside |= hit & above(&v);
    }
    outside
}

/// The two generators of the lane contacts, their cross product and their dot product.
pub(super) struct LaneGens<'a> {
    pub(super) e: [V3Ref<'a>; 2],
    pub(super) cross: V3Ref<'a>,
    pub(super) dot: &'a Lanes,
}

#[inline(always)]
fn dot_const(c: &[f32; 3], v: V3Ref<'_>, out: &mut Lanes) {
    for l in 0..L {
        out[l] = c[0] * v[0][l] + c[1] * v[1][l] + c[2] * v[2][l];
    }
}

#[inline(always)]
fn dot_lanes(u: V3Ref<'_>, v: V3Ref<'_>, out: &mut Lanes) {
    for l in 0..L {
        out[l] = u[0][l] * v[0][l] + u[1][l] * v[1][l] + u[2][l] * v[2][l];
    }
}

/// The signs (see [`Signs`]) of the triple determinants, then of D(g_a, g_b, b̂) when `bhat`
/// is given, else of the pair dot products against [`OPPOSITE`] (for the hull test), for
/// generators = row ++ lane. Each value is compared as soon as it is formed, so it never goes
/// to memory; values shared by the whole row are compared once.
#[multiversion(targets("x86_64+avx512f+avx512bw+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn signs(
    t: &Tables,
    row: &RowGens,
    lane: Option<&LaneGens<'_>>,
    bhat: Option<&V3>,
    band: f32,
    out: &mut Signs,
) {
    let bhat = bhat.map(|b| [&b[0], &b[1], &b[2]]);
    let mr = row.mr;
    let mut v: Lanes = [0.0; L];
    let pack = |v: &Lanes, hi: f32, lo: f32| -> (u32, u32) { pack!(v, hi, lo) };
    // D_k rows (no lane) have only row-constant triples, which their compiled certificates
    // ([`RowCone`]) decided once per row: a block needs the B signs alone.
    if lane.is_some() || bhat.is_none() {
        for (i, &t3) in t.triples.iter().enumerate() {
            let signs = match triple(row, lane, t3.map(|x| x as usize), &mut v) {
                Some(d) => (every(d > band), every(d < -band)),
                None => pack(&v, band, -band),
            };
            out.set(i, signs);
        }
    }
    if let Some(bh) = bhat {
        let nt = t.triples.len();
        // e_j × b̂ per lane generator, for D(g_a, e_j, b̂) = g_a · (e_j × b̂).
        let mut eb: [V3; 2] = [[[0.0; L]; 3]; 2];
        if let Some(lane) = lane {
            for (j, e) in lane.e.iter().enumerate() {
                for l in 0..L {
                    eb[j][0][l] = e[1][l] * bh[2][l] - e[2][l] * bh[1][l];
                    eb[j][1][l] = e[2][l] * bh[0][l] - e[0][l] * bh[2][l];
                    eb[j][2][l] = e[0][l] * bh[1][l] - e[1][l] * bh[0][l];
                }
            }
        }
        for (i, &[a, b]) in t.pairs.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            match lane {
                _ if b < mr => dot_const(&row.cross[a][b], bh, &mut v),
                Some(_) if a < mr => {
                    let e = &eb[b - mr];
                    dot_const(&row.g[a], [&e[0], &e[1], &e[2]], &mut v);
                }
                Some(lane) => dot_lanes(lane.cross, bh, &mut v),
                // A lane generator without a lane does not occur (D_k rows hold every
                // generator); a zero proves nothing.
                None => v = [0.0; L],
            }
            out.set(nt + i, pack(&v, band, -band));
        }
    } else {
        for (i, &[a, b]) in t.pairs.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            out.apart[i] = if b < mr {
                every(row.g[a][0] * row.g[b][0] + row.g[a][1] * row.g[b][1] + row.g[a][2] * row.g[b][2] > OPPOSITE)
            } else if let Some(lane) = lane {
                if a < mr {
                    dot_const(&row.g[a], lane.e[b - mr], &mut v);
                    pack(&v, OPPOSITE, f32::NEG_INFINITY).0
                } else {
                    pack(lane.dot, OPPOSITE, f32::NEG_INFINITY).0
                }
            } else {
                0
            };
        }
    }
}

/// Triple determinant D(a, b, c) of generators row ++ lane (a < b < c): the row's constant
/// when all three are the row's, else its lanes into `v`. `signs` and `hull_member` both form
/// it here, so the tetrahedron guess uses the very values the full test would.
#[inline(always)]
fn triple(row: &RowGens, lane: Option<&LaneGens<'_>>, [a, b, c]: [usize; 3], v: &mut Lanes) -> Option<f32> {
    let mr = row.mr;
    if c < mr {
        let cr = row.cross[a][b];
        return Some(cr[0] * row.g[c][0] + cr[1] * row.g[c][1] + cr[2] * row.g[c][2]);
    }
    match lane {
        Some(lane) if b < mr => dot_const(&row.cross[a][b], lane.e[c - mr], v),
        Some(lane) => dot_const(&row.g[a], lane.cross, v),
        // Lane generators without a lane do not occur; a zero proves nothing.
        None => *v = [0.0; L],
    }
    None
}

/// All lanes or none.
#[inline(always)]
fn every(b: bool) -> u32 {
    if b {
        !0
    } else {
        0
    }
}

/// The balance targets b of the lanes (`load` applied to the sums of `pulls`), normalised to
/// f32 into `bhat`, and the lanes where b counts as zero.
///
/// The zero test is `is_zero_norm` exactly, but without a square root where |b|²
/// alone decides it: |b|² clearly above or below (10⁻⁹·scale)² (a relative margin of 10⁻¹²,
/// far above the roundings of a square, a product and a square root) settles the comparison
/// of the correctly rounded |b| with 10⁻⁹·scale; the few lanes near the threshold, and any
/// with a threshold outside the normal range, take the reference's own test. b̂ is then formed
/// in f32 (|b|² and b rounded to f32, an f32 square root and division): within 3.5·2⁻²⁴ of
/// the exact unit vector, which the band allows for (docs/BACKENDS.md). A lane whose |b|²
/// leaves f32's normal range is normalised in f64 instead.
#[multiversion(targets("x86_64+avx512f+avx512bw+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn targets(load: &Load, pulls: &Pulls, bhat: &mut V3) -> u32 {
    let above_half = |v: &Lanes| -> u32 { pack!(v, 0.5, f32::NEG_INFINITY).0 };
    let lane = &pulls.lane;
    let mut flags = [[0.0f32; L]; 2];
    if let (false, [own]) = (pulls.from_zero, pulls.then) {
        // D_k's order, ρ + the rest's pulls, read straight from the lanes.
        let at = |l: usize| load.target([0, 1, 2].map(|c| lane[c][l] + own[c]), lane[3][l] + own[3]);
        normalise(at, bhat, &mut flags);
        return finish(at, bhat, &flags, above_half);
    }
    let mut sum = [[0.0f64; L]; 4];
    for c in 0..4 {
        for l in 0..L {
            sum[c][l] = if pulls.from_zero { 0.0 + lane[c][l] } else { lane[c][l] };
        }
    }
    for add in pulls.then {
        for c in 0..4 {
            for l in 0..L {
                sum[c][l] += add[c];
            }
        }
    }
    let at = |l: usize| load.target([sum[0][l], sum[1][l], sum[2][l]], sum[3][l]);
    normalise(at, bhat, &mut flags);
    finish(at, bhat, &flags, above_half)
}

/// b̂ in f32 per lane, and per lane 1.0 or 0.0 for "b = 0 as far as |b|² settles it" and "take
/// the slow path" (see [`targets`]).
#[inline(always)]
fn normalise(target: impl Fn(usize) -> ([f64; 3], f64), bhat: &mut V3, flags: &mut [Lanes; 2]) {
    for l in 0..L {
        let (b, scale) = target(l);
        debug_assert!(scale.is_nan() || scale >= 0.0, "a scale is a sum of norms");
        let sq = b[0] * b[0] + b[1] * b[1] + b[2] * b[2];
        let t = ZERO_TARGET_REL * scale;
        let tt = t * t;
        // Range checks rather than `is_normal`: both are squares (≥ 0 or NaN), and float
        // comparisons vectorise better than the classification's bit tests.
        let settled =
            (f64::MIN_POSITIVE..=f64::MAX).contains(&tt) && (sq > tt * (1.0 + 1e-12) || sq < tt * (1.0 - 1e-12));
        let sq32 = sq as f32;
        let norm = sq32.sqrt();
        let odd = !(settled && (f32::MIN_POSITIVE..=f32::MAX).contains(&sq32));
        flags[0][l] = if sq < tt { 1.0 } else { 0.0 };
        flags[1][l] = if odd { 1.0 } else { 0.0 };
        for c in 0..3 {
            bhat[c][l] = b[c] as f32 / norm;
        }
    }
}

/// The zero lanes from the flags of [`normalise`], with the slow-path lanes decided and
/// normalised in f64.
#[inline(always)]
fn finish(
    target: impl Fn(usize) -> ([f64; 3], f64),
    bhat: &mut V3,
    flags: &[Lanes; 2],
    set: impl Fn(&Lanes) -> u32,
) -> u32 {
    let (mut zero, odd) = (set(&flags[0]), set(&flags[1]));
    for l in ones(odd) {
        let l = l as usize;
        let (b, scale) = target(l);
        let n = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        zero = zero & !(1 << l) | (is_zero_norm(n, scale) as u32) << l;
        for c in 0..3 {
            bhat[c][l] = (b[c] / n) as f32;
        }
    }
    zero
}

/// The pulling fingers of a block's targets, summed in the reference's order: the lane's
/// push wrench and its norm (x, y, z, |·|), after 0 + when `from_zero`, then each of `then`.
pub(super) struct Pulls<'a> {
    pub(super) lane: [&'a [f64; L]; 4],
    pub(super) from_zero: bool,
    pub(super) then: &'a [[f64; 4]],
}

/// The sign of every certificate value of a block, one bit per lane: bit l of `sign[2i]` is
/// set when value i of lane l exceeds the band, of `sign[2i + 1]` when it lies below −band.
/// Certificates then cost a few word operations per 32 lanes instead of a min and a max per
/// value and lane.
pub(super) struct Signs {
    sign: [u32; 2 * MAX_VALUES],
    /// Bit l of `apart[p]`: the generators of pair p are not nearly opposite in lane l (hull
    /// test only).
    apart: [u32; MAX_PAIRS],
}

impl Signs {
    pub(super) const fn new() -> Signs {
        Signs { sign: [0; 2 * MAX_VALUES], apart: [0; MAX_PAIRS] }
    }

    #[inline(always)]
    fn set(&mut self, i: usize, (above, below): (u32, u32)) {
        (self.sign[2 * i], self.sign[2 * i + 1]) = (above, below);
    }

    /// Lanes where the certificate with `entries` holds: each entry's value on its side of the
    /// band, or every value on the other side.
    #[inline(always)]
    fn holds(&self, entries: &[u8]) -> u32 {
        let (mut up, mut down) = (!0u32, !0u32);
        for &e in entries {
            up &= self.sign[e as usize];
            down &= self.sign[e as usize ^ 1];
        }
        up | down
    }
}

/// One kind of certificate of [`Tables`] flattened for [`Signs::holds`]: `width` entries per
/// certificate, each 2i for "value i above the band" or 2i + 1 for "below −band", and for hull
/// non-members the pair that must not be nearly opposite.
struct CertList {
    width: usize,
    entries: Vec<u8>,
    pairs: Vec<u8>,
}

impl CertList {
    /// The certificates in the order given, each with its pair (0 where none is checked).
    fn new<'c>(certs: impl Iterator<Item = (usize, &'c Cert)>) -> CertList {
        let mut list = CertList { width: 0, entries: Vec::new(), pairs: Vec::new() };
        for (pair, c) in certs {
            let before = list.entries.len();
            list.entries.extend(c.pos.iter().map(|&i| 2 * i as u8).chain(c.neg.iter().map(|&i| 2 * i as u8 + 1)));
            list.width = list.entries.len() - before;
            list.pairs.push(pair as u8);
        }
        debug_assert_eq!(list.entries.len(), list.pairs.len() * list.width, "certificates of one kind have one size");
        list
    }

    /// The lanes where a certificate holds (and, with `apart`, its pair is not nearly
    /// opposite), trying certificates in order until every lane of `goal` is covered.
    #[inline(always)]
    fn any(&self, s: &Signs, apart: bool, goal: u32) -> u32 {
        let mut acc = 0;
        for (i, &pair) in self.pairs.iter().enumerate() {
            let hit = s.holds(&self.entries[i * self.width..][..self.width]);
            acc |= if apart { hit & s.apart[pair as usize] } else { hit };
            if acc & goal == goal {
                break;
            }
        }
        acc
    }
}

/// The certificate tables of one generator count, and their certificates flattened for the
/// lane kernel.
pub(super) struct Certs {
    pub(super) tables: Tables,
    hull_member: CertList,
    hull_outside: CertList,
    cone_member: CertList,
    cone_outside: CertList,
}

impl Certs {
    /// For m generators, of which the last two are a block's lane contact in M_k (D_k rows
    /// fix every generator; the order does not matter there). Non-member certificates whose
    /// pair lies in the row come first: a row's pairs alone settle most
    /// blocks they settle at all, and `any` then stops early.
    pub(super) fn new(m: usize) -> Certs {
        let t = Tables::new(m);
        const { assert!(2 * MAX_VALUES <= 256, "entries fit a byte") };
        let in_lane = |pair: usize| t.pairs[pair].iter().filter(|&&g| g as usize + 2 >= m).count();
        let mut by_row: Vec<usize> = (0..t.pairs.len()).collect();
        by_row.sort_by_key(|&p| in_lane(p));
        Certs {
            hull_member: CertList::new(t.hull_member.iter().map(|c| (0, c))),
            hull_outside: CertList::new(by_row.iter().map(|&p| (t.hull_outside[p].0, &t.hull_outside[p].1))),
            cone_member: CertList::new(t.cone_member.iter().map(|c| (0, c))),
            cone_outside: CertList::new(by_row.iter().map(|&p| (0, &t.cone_outside[p]))),
            tables: t,
        }
    }
}

/// The lanes of `v` above `hi` and those below `lo` (false for NaN, as the comparisons `>`
/// and `<` are), portably: the vectoriser turns this into a shift per lane, so the kernels
/// use [`x86`]'s compare-and-mask-move where the instruction set has it.
/// Unused in a build whose target has AVX2 (`-C target-cpu=native`), where every kernel takes
/// an arm above it.
#[cfg_attr(target_feature = "avx2", allow(dead_code))]
#[inline(always)]
fn pack_lanes(v: &Lanes, hi: f32, lo: f32) -> (u32, u32) {
    let (mut above, mut below) = (0u32, 0u32);
    for l in 0..L {
        above |= ((v[l] > hi) as u32) << l;
        below |= ((v[l] < lo) as u32) << l;
    }
    (above, below)
}

/// Ordered, quiet comparisons (`_CMP_GT_OQ`, `_CMP_LT_OQ`): false for NaN, like `>` and `<`.
#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::{Lanes, L};
    use std::arch::x86_64::*;

    /// # Safety
    /// The CPU must have AVX-512F.
    #[target_feature(enable = "avx512f")]
    #[inline]
    pub(super) unsafe fn pack_avx512(v: &Lanes, hi: f32, lo: f32) -> (u32, u32) {
        let halves: [__m512; L / 16] = bytemuck::cast(*v);
        let (h, l) = (_mm512_set1_ps(hi), _mm512_set1_ps(lo));
        let (mut above, mut below) = (0u32, 0u32);
        for (k, &x) in halves.iter().enumerate() {
            above |= (_mm512_cmp_ps_mask::<_CMP_GT_OQ>(x, h) as u32) << (16 * k);
            below |= (_mm512_cmp_ps_mask::<_CMP_LT_OQ>(x, l) as u32) << (16 * k);
        }
        (above, below)
    }

    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    #[inline]
    pub(super) unsafe fn pack_avx2(v: &Lanes, hi: f32, lo: f32) -> (u32, u32) {
        let quarters: [__m256; L / 8] = bytemuck::cast(*v);
        let (h, l) = (_mm256_set1_ps(hi), _mm256_set1_ps(lo));
        let (mut above, mut below) = (0u32, 0u32);
        for (k, &x) in quarters.iter().enumerate() {
            above |= (_mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(x, h)) as u32) << (8 * k);
            below |= (_mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(x, l)) as u32) << (8 * k);
        }
        (above, below)
    }
}

/// The lanes where hull member certificate `cert` holds, from its four determinants alone
/// (formed by [`triple`] into `scratch`, as [`signs`] forms them): a guess that settles a block
/// whose lanes one tetrahedron proves inside without the other values.
#[multiversion(targets("x86_64+avx512f+avx512bw+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn hull_member(
    c: &Certs,
    row: &RowGens,
    lane: &LaneGens<'_>,
    cert: usize,
    band: f32,
    scratch: &mut Signs,
) -> u32 {
    let list = &c.hull_member;
    let entries = &list.entries[cert * list.width..][..list.width];
    let mut v: Lanes = [0.0; L];
    for &e in entries {
        let i = e as usize / 2;
        let signs = match triple(row, Some(lane), c.tables.triples[i].map(|x| x as usize), &mut v) {
            Some(d) => (every(d > band), every(d < -band)),
            None => pack!(&v, band, -band),
        };
        scratch.set(i, signs);
    }
    scratch.holds(entries)
}

impl Certs {
    /// The hull member certificate that proves the most lanes of `rest` inside, if any.
    pub(super) fn best_hull_member(&self, s: &Signs, rest: u32) -> Option<usize> {
        let list = &self.hull_member;
        (0..list.pairs.len())
            .map(|i| (s.holds(&list.entries[i * list.width..][..list.width]) & rest).count_ones())
            .enumerate()
            .filter(|&(_, n)| n > 0)
            .max_by_key(|&(i, n)| (n, std::cmp::Reverse(i)))
            .map(|(i, _)| i)
    }
}

/// The cone test of a row whose generators are all fixed, so that lanes differ in b̂ alone
/// (D_k): the certificates of [`super::tables`] with their row-constant entries decided once
/// per row. What is left per lane is the sign of B(p, q) for a few pairs.
pub(super) struct RowCone {
    /// One entry each (see [`CertList`]): b̂ on the far side of a plane with every generator
    /// on the near side.
    outside: Vec<u8>,
    /// Three entries each: b̂ inside a simplicial cone of three generators.
    member: Vec<[u8; 3]>,
}

impl RowCone {
    pub(super) fn new() -> RowCone {
        RowCone { outside: Vec::with_capacity(2 * MAX_PAIRS), member: Vec::with_capacity(2 * MAX_VALUES) }
    }

    /// Compile the certificates of `c` for `row` (reusing this one's memory).
    pub(super) fn compile(&mut self, c: &Certs, row: &RowGens, band: f32, fixed: &mut Signs) {
        signs(&c.tables, row, None, None, band, fixed);
        let lane_from = 2 * c.tables.triples.len() as u8;
        // Call `keep` with the lane entries of each certificate whose fixed entries hold, in
        // either orientation.
        let each = |list: &CertList, keep: &mut dyn FnMut(&mut dyn Iterator<Item = u8>)| {
            // (`max(1)`: two generators have no triples, and an empty list no width.)
            for cert in list.entries.chunks_exact(list.width.max(1)) {
                for flip in [0, 1] {
                    if cert.iter().all(|&e| (e ^ flip) >= lane_from || fixed.sign[(e ^ flip) as usize] == !0) {
                        keep(&mut cert.iter().map(|&e| e ^ flip).filter(|&e| e >= lane_from));
                    }
                }
            }
        };
        self.outside.clear();
        self.member.clear();
        each(&c.cone_outside, &mut |e| self.outside.extend(e));
        each(&c.cone_member, &mut |e| self.member.push([0; 3].map(|_| e.next().expect("three B entries"))));
    }

    /// (lanes certainly members, lanes certainly non-members), as [`certify`] gives them,
    /// from the signs of the B values.
    pub(super) fn certify(&self, s: &Signs) -> (u32, u32) {
        let outside = self.outside.iter().fold(0, |acc, &e| acc | s.sign[e as usize]);
        let inside = self
            .member
            .iter()
            .fold(0, |acc, e| acc | (s.sign[e[0] as usize] & s.sign[e[1] as usize] & s.sign[e[2] as usize]));
        (inside & !outside, outside & !inside)
    }
}

/// (lanes certainly members, lanes certainly non-members) among `todo`, for the hull test
/// (`cone` false, target b = 0) or the cone test, from the block's [`Signs`]. The member
/// certificates are skipped when no lane is left. Each kind stops once it has covered the
/// lanes it can still settle, so a lane proven one way may miss a proof the other way; that
/// only matters for a lane with both, which goes to the reference either way.
pub(super) fn certify(c: &Certs, s: &Signs, cone: bool, todo: u32) -> (u32, u32) {
    let outside = if cone { c.cone_outside.any(s, false, todo) } else { c.hull_outside.any(s, true, todo) };
    let rest = todo & !outside;
    if rest == 0 {
        return (0, outside);
    }
    let inside = if cone { &c.cone_member } else { &c.hull_member }.any(s, false, rest);
    // A lane with both certificates cannot exist (they are sound); should rounding ever
    // produce one, leaving it undecided sends it to the reference.
    (inside & !outside, outside & !inside)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::shape::Shape;
    use crate::model::{norm3, AdhesionModel, Params, Problem, Wrench};

    /// The lanes' zero test is the reference's `is_zero` exactly, also within a few roundings
    /// of the threshold and where the threshold's square leaves the normal range; b̂ is within
    /// the documented 3.5·2⁻²⁴ of b/|b| everywhere.
    #[test]
    fn targets_repeat_the_reference_zero_test() {
        let contacts = Shape::parse("circle:10").unwrap().sample(8, 1.0).unwrap();
        let params =
            Params { mu: 0.3, pull_off: 1.0, adhesion_model: AdhesionModel::Exact, wext: [0.0; 3], radius: 1.0 };
        let load = Load::of(&Problem::new(&contacts, params));
        let mut cases = Vec::new();
        for scale in [0.0, 1e-300, 1e-160, 1e-5, 1.0, 1e3, 1e150, 1e200, 1e300] {
            let t = ZERO_TARGET_REL * scale;
            for rel in [-1e-9, -1e-12, -3e-16, -2.2e-16, -1.1e-16, 0.0, 1.1e-16, 2.2e-16, 3e-16, 1e-12, 1e-9] {
                for dir in [[1.0, 0.0, 0.0], [0.6, -0.8, 0.0], [0.36, 0.48, -0.8]] {
                    cases.push((dir.map(|d: f64| d * t * (1.0 + rel)), scale));
                }
            }
        }
        cases.extend([([0.0; 3], 1.0), ([1e30, 0.0, 0.0], 1.0), ([1e-25, 1e-25, 0.0], 1e-30), ([3.0, 4.0, 0.0], 5.0)]);
        // The three summation orders: the lanes alone, D_k's ρ + the rest's pulls, and M_k's
        // 0 + the lane contact + each row contact; the reference sums the same way.
        let tiny = [[1e-310, -2e-300, 3e-290, 1e-300], [2.5e-20, 0.0, -1e-21, 3e-20]];
        let orders: [(bool, &[[f64; 4]]); 3] = [(false, &[]), (false, &tiny[..1]), (true, &tiny)];
        for (from_zero, then) in orders {
            for chunk in cases.chunks(L) {
                let mut lane = [[0.0f64; L]; 4];
                for (l, (b, scale)) in chunk.iter().enumerate() {
                    (lane[0][l], lane[1][l], lane[2][l], lane[3][l]) = (b[0], b[1], b[2], *scale);
                }
                let pulls = Pulls { lane: lane.each_ref(), from_zero, then };
                let mut bhat = [[0.0f32; L]; 3];
                let zero = targets(&load, &pulls, &mut bhat);
                for (l, (b, scale)) in chunk.iter().enumerate() {
                    let mut sum = [b[0], b[1], b[2], *scale].map(|x| if from_zero { 0.0 + x } else { x });
                    for add in then {
                        (0..4).for_each(|c| sum[c] += add[c]);
                    }
                    let (b, scale) = load.target([sum[0], sum[1], sum[2]], sum[3]);
                    let w = Wrench::new(b[0], b[1], b[2]);
                    assert_eq!(zero >> l & 1 == 1, is_zero_norm(norm3(&w), scale), "b = {b:?}, scale {scale:e}");
                    if norm3(&w) > 0.0 {
                        let u = w / norm3(&w);
                        let err = (0..3).map(|c| (bhat[c][l] as f64 - u[c]).abs()).fold(0.0, f64::max);
                        assert!(err <= 3.5 * 2f64.powi(-24), "b̂ off by {err:e} for b = {b:?}");
                    }
                }
            }
        }
    }
}
