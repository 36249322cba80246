//! Where map bits come from: a memory-mapped `.gmap` (each test one rank lookup), or computed
//! on demand by the CPU backend's SIMD kernel, one 32-tuple word at a time, memoised — for
//! samplings far too fine to precompute.

use crate::backend::{Backend, Cpu, Filler};
use crate::index::{Binomials, MapId, MapKind, MAX_K};
use crate::model::Problem;
use crate::store::{MapFile, MapView};
use crate::Result;
use rustc_hash::FxHashMap as HashMap;
use std::cell::RefCell;
use std::sync::atomic::{AtomicBool, Ordering};

/// Membership tests the planner needs.
pub trait MapSource {
    /// Number of contacts.
    fn n(&self) -> usize;
    /// Largest k with maps.
    fn fingers(&self) -> usize;
    /// Is the ascending tuple in M_k (k = tuple length)?
    fn equilibrium(&self, tuple: &[u32]) -> bool;
    /// Is (R, ρ) in D_k (k = |R| + 1)?
    fn regrasp(&self, rest: &[u32], removed: u32) -> bool;
    /// Heap bytes the source holds (a cache), counted against the planner's memory budget.
    fn memory_bytes(&self) -> usize {
        0
    }
}

/// Maps read from a file, zero-copy.
pub struct FileMaps<'a> {
    file: &'a MapFile,
    binomials: Binomials,
    /// The views, looked up once: `[kind][k]`.
    views: [[Option<MapView<'a>>; MAX_K + 1]; 2],
}

impl<'a> FileMaps<'a> {
    /// Maps of an open file; a part file is refused ([`MapFile::whole`]).
    pub fn new(file: &'a MapFile) -> Result<Self> {
        file.whole("the planner")?;
        let view = |id: MapId| file.map(id).ok();
        let views = [std::array::from_fn(|k| view(MapId::m(k))), std::array::from_fn(|k| view(MapId::d(k)))];
        Ok(FileMaps { binomials: Binomials::new(file.meta().n), file, views })
    }

    fn bit(&self, id: MapId, bit: u64) -> bool {
        // A map the file lacks answers false.
        let kind = (id.kind == MapKind::Regrasp) as usize;
        self.views[kind][id.k].as_ref().and_then(|v| v.bit(bit)).unwrap_or(false)
    }
}

impl MapSource for FileMaps<'_> {
    fn n(&self) -> usize {
        self.file.meta().n
    }
    fn fingers(&self) -> usize {
        self.file.meta().fingers
    }
    fn equilibrium(&self, tuple: &[u32]) -> bool {
        tuple.len() <= self.fingers() && self.bit(MapId::m(tuple.len()), self.binomials.rank(tuple))
    }
    fn regrasp(&self, rest: &[u32], removed: u32) -> bool {
        let k = rest.len() + 1;
        (2..=self.fingers()).contains(&k) && self.bit(MapId::d(k), self.binomials.regrasp_bit(rest, removed))
    }
}

/// Maps evaluated on demand, a word (32 neighbouring tuples) at a time, and memoised.
pub struct OnDemandMaps<'a> {
    filler: Box<dyn Filler + 'a>,
    binomials: Binomials,
    n: usize,
    fingers: usize,
    cache: RefCell<HashMap<(MapId, u64), u32>>,
    /// M2 in full when N ≤ [`DENSE_PAIRS_N`]: the planner's bound tests every pair, so it is
    /// computed up front in large tiles (C(N,2)/8 bytes: 25 MB at N = 20,000).
    pairs: Vec<u32>,
}

/// Largest N whose M2 is computed up front (C(N,2)/8 = 67 MB).
pub const DENSE_PAIRS_N: usize = 1 << 15;

/// Words of M2 filled per call, so that Ctrl-C stops the fill promptly.
const PAIR_TILE: usize = 1 << 18;

impl<'a> OnDemandMaps<'a> {
    /// Maps of `problem` for up to `fingers` fingers, computed by the CPU backend as needed
    /// (M2 up front for N ≤ [`DENSE_PAIRS_N`]); `interrupt` stops that fill with
    /// [`crate::Error::Interrupted`].
    pub fn new(problem: &'a Problem, fingers: usize, interrupt: Option<&AtomicBool>) -> Result<Self> {
        let filler = Cpu::new().prepare(problem.into())?;
        let words = MapId::m(2).word_count(problem.n()).filter(|_| problem.n() <= DENSE_PAIRS_N);
        let mut pairs = vec![0u32; words.unwrap_or(0) as usize];
        for (t, chunk) in pairs.chunks_mut(PAIR_TILE).enumerate() {
            if interrupt.is_some_and(|f| f.load(Ordering::Relaxed)) {
                return Err(crate::Error::Interrupted);
            }
            filler.fill(MapId::m(2), (t * PAIR_TILE) as u64, chunk)?;
        }
        Ok(OnDemandMaps {
            filler,
            binomials: Binomials::new(problem.n()),
            n: problem.n(),
            fingers: fingers.min(MAX_K),
            cache: RefCell::new(HashMap::default()),
            pairs,
        })
    }

    /// Number of words computed so far (M2's up front included).
    pub fn words_computed(&self) -> usize {
        self.cache.borrow().len() + self.pairs.len()
    }

    fn bit(&self, id: MapId, bit: u64) -> bool {
        let word = bit / 32;
        if id == MapId::m(2) && !self.pairs.is_empty() {
            return self.pairs[word as usize] >> (bit % 32) & 1 == 1;
        }
        let mut cache = self.cache.borrow_mut();
        let w = *cache.entry((id, word)).or_insert_with(|| {
            let mut out = [0u32];
            self.filler.fill(id, word, &mut out).expect("the CPU backend does not fail");
            out[0]
        });
        w >> (bit % 32) & 1 == 1
    }
}

impl MapSource for OnDemandMaps<'_> {
    fn n(&self) -> usize {
        self.n
    }
    fn fingers(&self) -> usize {
        self.fingers
    }
    fn equilibrium(&self, tuple: &[u32]) -> bool {
        tuple.len() <= self.fingers && self.bit(MapId::m(tuple.len()), self.binomials.rank(tuple))
    }
    fn regrasp(&self, rest: &[u32], removed: u32) -> bool {
        let k = rest.len() + 1;
        (2..=self.fingers).contains(&k) && self.bit(MapId::d(k), self.binomials.regrasp_bit(rest, removed))
    }
    fn memory_bytes(&self) -> usize {
        super::table_bytes(self.cache.borrow().capacity(), std::mem::size_of::<((MapId, u64), u32)>())
            + 4 * self.pairs.capacity()
    }
}
