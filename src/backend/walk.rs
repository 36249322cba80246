//! Visiting the tuples behind a bit range in colex order, without unranking every bit.

use crate::index::{next_colex, Binomials, MAX_K};
use std::ops::Range;

/// Call `f(bit, tuple)` for every M_k bit in `bits` (k = tuple size).
pub fn walk_equilibrium(b: &Binomials, k: usize, bits: Range<u64>, mut f: impl FnMut(u64, &[u32])) {
    if bits.is_empty() {
        return;
    }
    let mut t = [0u32; MAX_K];
    b.unrank(bits.start, k, &mut t[..k]);
    for bit in bits {
        f(bit, &t[..k]);
        next_colex(&mut t[..k], b.n() as u32);
    }
}

/// Call `f(bit, rest, firsts)` for every row of M_k bits in `bits`: the tuples (a, rest…) for a
/// in `firsts`, whose bits run from `bit` on (colex order moves the first contact fastest, so
/// a row of one `rest` is a run of consecutive bits).
pub fn walk_rows(b: &Binomials, k: usize, bits: Range<u64>, mut f: impl FnMut(u64, &[u32], Range<u32>)) {
    if bits.is_empty() {
        return;
    }
    let n = b.n() as u32;
    let mut t = [0u32; MAX_K];
    b.unrank(bits.start, k, &mut t[..k]);
    let mut bit = bits.start;
    while bit < bits.end {
        let limit = if k > 1 { t[1] } else { n };
        let run = ((limit - t[0]) as u64).min(bits.end - bit) as u32;
        f(bit, &t[1..k], t[0]..t[0] + run);
        bit += run as u64;
        t[0] = limit - 1;
        if !next_colex(&mut t[..k], n) {
            break;
        }
    }
}

/// Call `f(bit, rest, removed)` for every D_k bit in `bits` (in [`Binomials::regrasp_bit`] order).
pub fn walk_regrasp(b: &Binomials, k: usize, bits: Range<u64>, mut f: impl FnMut(u64, &[u32], u32)) {
    if bits.is_empty() {
        return;
    }
    let n = b.n() as u64;
    let mut rest = [0u32; MAX_K];
    let (rank, mut rho) = b.split_regrasp_bit(bits.start);
    b.unrank(rank, k - 1, &mut rest[..k - 1]);
    for bit in bits {
        f(bit, &rest[..k - 1], rho);
        rho += 1;
        if rho as u64 == n {
            rho = 0;
            next_colex(&mut rest[..k - 1], n as u32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_visit_the_tuples_of_the_bits_in_order() {
        let n = 9;
        let b = Binomials::new(n);
        for k in 1..=4 {
            let total = crate::index::binomial(n as u64, k as u64).expect("small");
            for (start, end) in [(0, total), (3, total), (0, 1), (5, 6), (7, total - 2), (total, total)] {
                let mut want = Vec::new();
                walk_equilibrium(&b, k, start..end, |bit, t| want.push((bit, t.to_vec())));
                let mut got = Vec::new();
                walk_rows(&b, k, start..end, |bit, rest, firsts| {
                    for (i, a) in firsts.enumerate() {
                        got.push((bit + i as u64, [&[a][..], rest].concat()));
                    }
                });
                assert_eq!(got, want, "k = {k}, bits {start}..{end}");
            }
        }
    }
}
