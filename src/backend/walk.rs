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
