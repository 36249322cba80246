//! The f32 lane kernel: determinants for a block of `L` tuples that share all but one
//! contact, then the certificates of [`super::tables`]. Straight-line loops over fixed-size
//! lane arrays, compiled once per instruction set by `multiversion` and picked at run time.
//!
//! Every operation is a single IEEE f32 operation (Rust never fuses multiply-adds on its own),
//! so results do not depend on the instruction set, and the error bound behind [`BAND`] holds
//! on every target.

// Index loops over lanes and generator indices are the idiom the vectoriser and the paper's
// notation both want here.
#![allow(clippy::needless_range_loop)]

use crate::backend::tables::{Cert, Tables};
use multiversion::multiversion;

/// Lanes per block: one u32 word of output.
pub(super) const L: usize = 32;
/// One f32 value per lane.
pub(super) type Lanes = [f32; L];
/// A 3-vector per lane.
pub(super) type V3 = [Lanes; 3];
/// A 3-vector per lane, borrowed from the per-contact arrays.
pub(super) type V3Ref<'a> = [&'a Lanes; 3];
pub(super) use crate::backend::shared::{BAND, MAX_VALUES, OPPOSITE};

/// Generators fixed for a row, and the values among them that every lane shares.
pub(super) struct RowGens {
    /// Unit generators g_0..g_{mr−1}.
    pub(super) g: Vec<[f32; 3]>,
    /// g_a × g_b for a < b (indexed [a][b]).
    pub(super) cross: [[[f32; 3]; 8]; 8],
}

impl RowGens {
    pub(super) fn new(g: Vec<[f64; 3]>) -> RowGens {
        let mut cross = [[[0.0f32; 3]; 8]; 8];
        for a in 0..g.len() {
            for b in a + 1..g.len() {
                let (u, v) = (g[a], g[b]);
                cross[a][b] = [
                    (u[1] * v[2] - u[2] * v[1]) as f32,
                    (u[2] * v[0] - u[0] * v[2]) as f32,
                    (u[0] * v[1] - u[1] * v[0]) as f32,
                ];
            }
        }
        RowGens { g: g.iter().map(|v| v.map(|x| x as f32)).collect(), cross }
    }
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

/// Fill `vals` (triple determinants, then D(g_a, g_b, b̂) when `bhat` is given) and `dots`
/// (pair dot products, for the hull test) for generators = row ++ lane.
#[multiversion(targets("x86_64+avx512f+avx512bw+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn values(
    t: &Tables,
    row: &RowGens,
    lane: Option<&LaneGens<'_>>,
    bhat: Option<&V3>,
    vals: &mut [Lanes],
    dots: &mut [Lanes],
) {
    let bhat = bhat.map(|b| [&b[0], &b[1], &b[2]]);
    let mr = row.g.len();
    for (i, &[a, b, c]) in t.triples.iter().enumerate() {
        let (a, b, c) = (a as usize, b as usize, c as usize);
        let out = &mut vals[i];
        if c < mr {
            let cr = row.cross[a][b];
            let d = cr[0] * row.g[c][0] + cr[1] * row.g[c][1] + cr[2] * row.g[c][2];
            *out = [d; L];
        } else if let Some(lane) = lane {
            if b < mr {
                dot_const(&row.cross[a][b], lane.e[c - mr], out);
            } else {
                dot_const(&row.g[a], lane.cross, out);
            }
        }
    }
    if let Some(bh) = bhat {
        let nt = t.triples.len();
        let mut tmp: V3 = [[0.0; L]; 3];
        for (i, &[a, b]) in t.pairs.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            let out = &mut vals[nt + i];
            if b < mr {
                dot_const(&row.cross[a][b], bh, out);
            } else if let Some(lane) = lane {
                if a < mr {
                    // D(g_a, e_j, b̂) = (b̂ × g_a) · e_j.
                    let g = row.g[a];
                    for l in 0..L {
                        tmp[0][l] = bh[1][l] * g[2] - bh[2][l] * g[1];
                        tmp[1][l] = bh[2][l] * g[0] - bh[0][l] * g[2];
                        tmp[2][l] = bh[0][l] * g[1] - bh[1][l] * g[0];
                    }
                    dot_lanes([&tmp[0], &tmp[1], &tmp[2]], lane.e[b - mr], out);
                } else {
                    dot_lanes(lane.cross, bh, out);
                }
            }
        }
    } else {
        for (i, &[a, b]) in t.pairs.iter().enumerate() {
            let (a, b) = (a as usize, b as usize);
            let out = &mut dots[i];
            if b < mr {
                let d = row.g[a][0] * row.g[b][0] + row.g[a][1] * row.g[b][1] + row.g[a][2] * row.g[b][2];
                *out = [d; L];
            } else if let Some(lane) = lane {
                if a < mr {
                    dot_const(&row.g[a], lane.e[b - mr], out);
                } else {
                    *out = *lane.dot;
                }
            }
        }
    }
}

/// Per lane, whether the certificate holds (0 or 1), OR-ed into `hit`: all `pos` values
/// > `band` and all `neg` values < −`band`, or the reverse.
#[inline(always)]
fn same_sign(vals: &[Lanes], cert: &Cert, band: f32, hit: &mut [u32; L]) {
    let (mut pos_lo, mut pos_hi) = ([f32::INFINITY; L], [f32::NEG_INFINITY; L]);
    let (mut neg_lo, mut neg_hi) = ([f32::INFINITY; L], [f32::NEG_INFINITY; L]);
    for &i in &cert.pos {
        let v = &vals[i as usize];
        for l in 0..L {
            pos_lo[l] = if v[l] < pos_lo[l] { v[l] } else { pos_lo[l] };
            pos_hi[l] = if v[l] > pos_hi[l] { v[l] } else { pos_hi[l] };
        }
    }
    for &i in &cert.neg {
        let v = &vals[i as usize];
        for l in 0..L {
            neg_lo[l] = if v[l] < neg_lo[l] { v[l] } else { neg_lo[l] };
            neg_hi[l] = if v[l] > neg_hi[l] { v[l] } else { neg_hi[l] };
        }
    }
    for l in 0..L {
        let up = (pos_lo[l] > band) & (neg_hi[l] < -band);
        let down = (pos_hi[l] < -band) & (neg_lo[l] > band);
        hit[l] |= (up | down) as u32;
    }
}

#[inline(always)]
fn to_mask(hit: &[u32; L]) -> u32 {
    let mut mask = 0u32;
    for (l, h) in hit.iter().enumerate() {
        mask |= h << l;
    }
    mask
}

/// (lanes certainly members, lanes certainly non-members) among `todo`, for the hull test
/// (`cone` false, target b = 0) or the cone test. Non-member certificates are tried first
/// (most tuples are not grasps), all of them: a lane may be proven outside by any one. The
/// member phase runs only when lanes remain and stops, checked every four certificates, once
/// every remaining lane is proven inside.
#[multiversion(targets("x86_64+avx512f+avx512bw+avx512vl+avx2+fma", "x86_64+avx2+fma", "aarch64+neon"))]
pub(super) fn certify(t: &Tables, vals: &[Lanes], dots: &[Lanes], cone: bool, band: f32, todo: u32) -> (u32, u32) {
    let mut outside = [0u32; L];
    let mut out_mask = 0;
    if cone {
        for cert in &t.cone_outside {
            same_sign(vals, cert, band, &mut outside);
        }
        out_mask = to_mask(&outside);
    } else {
        for (pair, cert) in &t.hull_outside {
            let mut hit = [0u32; L];
            same_sign(vals, cert, band, &mut hit);
            let d = &dots[*pair];
            for l in 0..L {
                outside[l] |= hit[l] & (d[l] > OPPOSITE) as u32;
            }
        }
        out_mask |= to_mask(&outside);
    }
    let rest = todo & !out_mask;
    if rest == 0 {
        return (0, out_mask);
    }
    let mut inside = [0u32; L];
    let member = if cone { &t.cone_member } else { &t.hull_member };
    for (i, cert) in member.iter().enumerate() {
        same_sign(vals, cert, band, &mut inside);
        if i % 4 == 3 && to_mask(&inside) & rest == rest {
            break;
        }
    }
    let in_mask = to_mask(&inside);
    // A lane with both certificates cannot exist (they are sound); should rounding ever
    // produce one, leaving it undecided sends it to the reference.
    (in_mask & !out_mask, out_mask & !in_mask)
}
