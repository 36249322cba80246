//! Canonical tuples and their ranks (SPEC §2).
//!
//! A k-subset `i_1 < … < i_k` of `0..n` has the colexicographic rank `Σ_j C(i_j, j)`
//! (combinatorial number system), so M_k needs C(n, k) bits rather than n^k. A D_k bit is
//! `rank_{k-1}(R)·n + ρ`. Bits live in little-endian `u32` words; a tile is a word range.

mod tile;

pub use tile::{Tile, TileIter};

/// Largest tuple size any map stores; bounded so the per-tuple records stay fixed-size.
pub const MAX_K: usize = 4;

/// Binomial coefficients C(i, j) for `i < n + 1`, `j ≤ MAX_K`, as u64.
#[derive(Clone, Debug)]
pub struct Binomials {
    n: usize,
    table: Vec<[u64; MAX_K + 1]>,
}

impl Binomials {
    /// Table for subsets of `0..n`.
    pub fn new(n: usize) -> Self {
        let mut table = vec![[0u64; MAX_K + 1]; n + 1];
        for (i, row) in table.iter_mut().enumerate() {
            for (j, c) in row.iter_mut().enumerate() {
                *c = binomial(i as u64, j as u64).unwrap_or(u64::MAX);
            }
        }
        Binomials { n, table }
    }

    /// Number of contacts the table was built for.
    pub fn n(&self) -> usize {
        self.n
    }

    /// C(i, j).
    #[inline]
    pub fn c(&self, i: usize, j: usize) -> u64 {
        self.table[i][j]
    }

    /// Colex rank of an ascending tuple.
    #[inline]
    pub fn rank(&self, tuple: &[u32]) -> u64 {
        tuple.iter().enumerate().map(|(j, &i)| self.c(i as usize, j + 1)).sum()
    }

    /// Bit of (R, ρ) in D_k: rank(R)·N + ρ — the one place the D layout is defined. The
    /// WGSL `regrasp` kernel gets each tile's start split by [`Self::split_regrasp_bit`] and
    /// walks on from there with the same formula; the parity tests hold the two together.
    #[inline]
    pub fn regrasp_bit(&self, rest: &[u32], removed: u32) -> u64 {
        self.rank(rest) * self.n as u64 + removed as u64
    }

    /// The bit of a tuple of `id`: an ascending M_k tuple, or (R ascending, ρ) for D_k.
    #[inline]
    pub fn bit_of(&self, id: MapId, tuple: &[u32]) -> u64 {
        match id.kind {
            MapKind::Equilibrium => self.rank(tuple),
            MapKind::Regrasp => {
                let (rest, removed) = tuple.split_at(tuple.len() - 1);
                self.regrasp_bit(rest, removed[0])
            }
        }
    }

    /// Split a D_k bit into rank(R) and ρ.
    #[inline]
    pub fn split_regrasp_bit(&self, bit: u64) -> (u64, u32) {
        (bit / self.n as u64, (bit % self.n as u64) as u32)
    }

    /// The tuple of bit `bit` of `id` into `out` (length k), the inverse of [`Self::bit_of`].
    pub fn tuple_of(&self, id: MapId, bit: u64, out: &mut [u32]) {
        match id.kind {
            MapKind::Equilibrium => self.unrank(bit, id.k, out),
            MapKind::Regrasp => {
                let (rank, removed) = self.split_regrasp_bit(bit);
                self.unrank(rank, id.k - 1, &mut out[..id.k - 1]);
                out[id.k - 1] = removed;
            }
        }
    }

    /// The ascending k-tuple of colex rank `rank` (inverse of [`Binomials::rank`]).
    pub fn unrank(&self, mut rank: u64, k: usize, out: &mut [u32]) {
        let mut hi = self.n;
        for j in (1..=k).rev() {
            // Largest i < hi with C(i, j) <= rank, by binary search on the monotone column.
            let (mut lo, mut up) = (j - 1, hi);
            while up - lo > 1 {
                let mid = (lo + up) / 2;
                if self.c(mid, j) <= rank {
                    lo = mid;
                } else {
                    up = mid;
                }
            }
            out[j - 1] = lo as u32;
            rank -= self.c(lo, j);
            hi = lo;
        }
    }
}

/// Exact C(n, k), or `None` when it overflows u64.
pub fn binomial(n: u64, k: u64) -> Option<u64> {
    if k > n {
        return Some(0);
    }
    let k = k.min(n - k);
    let mut acc: u128 = 1;
    for i in 0..k {
        acc = acc * (n - i) as u128 / (i + 1) as u128;
        if acc > u64::MAX as u128 {
            return None;
        }
    }
    Some(acc as u64)
}

/// Advance an ascending tuple to its colex successor; returns false past the last one.
#[inline]
pub fn next_colex(tuple: &mut [u32], n: u32) -> bool {
    let k = tuple.len();
    for j in 0..k {
        let limit = if j + 1 < k { tuple[j + 1] } else { n };
        if tuple[j] + 1 < limit {
            tuple[j] += 1;
            for (l, t) in tuple[..j].iter_mut().enumerate() {
                *t = l as u32;
            }
            return true;
        }
    }
    false
}

/// Which family a map belongs to: equilibrium M_k or re-grasping D_k.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum MapKind {
    /// M_k: k-finger grasps in equilibrium.
    Equilibrium,
    /// D_k: (R, ρ) pairs from which finger ρ can be removed.
    Regrasp,
}

/// One map: its kind and its number of fingers k.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MapId {
    /// M or D.
    pub kind: MapKind,
    /// Number of fingers of the grasp (for D_k, before the removal).
    pub k: usize,
}

impl MapId {
    /// M_k.
    pub fn m(k: usize) -> Self {
        MapId { kind: MapKind::Equilibrium, k }
    }

    /// D_k.
    pub fn d(k: usize) -> Self {
        MapId { kind: MapKind::Regrasp, k }
    }

    /// Number of bits of this map over `n` contacts, `None` on overflow.
    pub fn bit_count(&self, n: usize) -> Option<u64> {
        match self.kind {
            MapKind::Equilibrium => binomial(n as u64, self.k as u64),
            MapKind::Regrasp => binomial(n as u64, self.k as u64 - 1)?.checked_mul(n as u64),
        }
    }

    /// Number of u32 words of this map over `n` contacts.
    pub fn word_count(&self, n: usize) -> Option<u64> {
        Some(self.bit_count(n)?.div_ceil(32))
    }

    /// The maps a `--fingers K` run makes, in file order: M_1..M_K, then D_2..D_K.
    pub fn all_for(fingers: usize) -> Vec<MapId> {
        let mut v: Vec<MapId> = (1..=fingers).map(MapId::m).collect();
        v.extend((2..=fingers).map(MapId::d));
        v
    }
}

impl std::fmt::Display for MapId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let c = match self.kind {
            MapKind::Equilibrium => 'M',
            MapKind::Regrasp => 'D',
        };
        write!(f, "{c}{}", self.k)
    }
}

impl std::str::FromStr for MapId {
    type Err = crate::Error;

    fn from_str(s: &str) -> crate::Result<Self> {
        let bad =
            || crate::Error::param("map", format!("'{s}' is not a map name (expected M1..M{MAX_K} or D2..D{MAX_K})"));
        let mut chars = s.chars();
        let kind = match chars.next().map(|c| c.to_ascii_uppercase()) {
            Some('M') => MapKind::Equilibrium,
            Some('D') => MapKind::Regrasp,
            _ => return Err(bad()),
        };
        // Digits only, no leading zero or sign: "M02" and "M+2" are typos, not M2.
        let digits = chars.as_str();
        if digits.starts_with('0') || !digits.bytes().all(|b| b.is_ascii_digit()) {
            return Err(bad());
        }
        let k: usize = digits.parse().map_err(|_| bad())?;
        let lo = if kind == MapKind::Equilibrium { 1 } else { 2 };
        if !(lo..=MAX_K).contains(&k) {
            return Err(bad());
        }
        Ok(MapId { kind, k })
    }
}

/// The positions of the set bits of `word`, lowest first.
#[inline]
pub fn ones(mut word: u32) -> impl Iterator<Item = u32> {
    std::iter::from_fn(move || {
        (word != 0).then(|| {
            let l = word.trailing_zeros();
            word &= word - 1;
            l
        })
    })
}

/// Read bit `b` of a word array.
#[inline]
pub fn bit(words: &[u32], b: u64) -> bool {
    (words[(b / 32) as usize] >> (b % 32)) & 1 == 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rank_unrank_round_trip_and_colex_order() {
        let n = 13;
        let b = Binomials::new(n);
        for k in 1..=MAX_K {
            let mut t: Vec<u32> = (0..k as u32).collect();
            let mut r = 0u64;
            loop {
                assert_eq!(b.rank(&t), r, "rank of {t:?}");
                let mut u = vec![0; k];
                b.unrank(r, k, &mut u);
                assert_eq!(u, t);
                r += 1;
                if !next_colex(&mut t, n as u32) {
                    break;
                }
            }
            assert_eq!(r, binomial(n as u64, k as u64).unwrap());
        }
    }

    #[test]
    fn map_names_parse_and_reject() {
        assert_eq!("M3".parse::<MapId>().unwrap(), MapId::m(3));
        assert_eq!("d2".parse::<MapId>().unwrap(), MapId::d(2));
        for bad in ["", "X3", "M0", "D1", "M9", "Mx"] {
            assert!(bad.parse::<MapId>().is_err(), "{bad}");
        }
    }
}
