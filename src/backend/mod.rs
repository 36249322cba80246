//! Backends fill the words of a tile of one map. They know nothing of files or the CLI; the
//! generation driver ([`crate::generate`]) streams their tiles into a map file.

mod cpu;
mod gpu;
mod reference;
mod separate;
mod shared;
mod tables;
mod walk;

pub use cpu::Cpu;
pub use gpu::{adapters, shader_source, solid_shader_source, Gpu};
pub use reference::Reference;
pub use walk::{walk_equilibrium, walk_regrasp, walk_rows};

use crate::index::{ones, Binomials, MapId, MAX_K};
use crate::model::{decide, ModelRef, Problem};
use crate::{Error, Result};

/// A way of computing maps. [`Backend::prepare`] does the per-problem work once (tables,
/// uploads); the returned [`Filler`] then fills tiles.
pub trait Backend: Sync {
    /// Name as given to `--backend`.
    fn name(&self) -> &'static str;

    /// Preferred tile size in words (large enough to amortise setup, small enough for a
    /// responsive progress bar and bounded memory).
    fn tile_words(&self) -> u64;

    /// Per-problem setup, for a planar part or a solid (`Problem` converts with `.into()`).
    fn prepare<'a>(&self, model: ModelRef<'a>) -> Result<Box<dyn Filler + 'a>>;
}

/// Fills tiles of the maps of one prepared problem.
pub trait Filler: Sync {
    /// Fill `out` with words `first_word..first_word + out.len()` of map `id`. `out` is
    /// zeroed by the caller; bits past the map's end must stay zero.
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()>;

    /// A tile size of its own, in words, where the backend's ([`Backend::tile_words`]) would
    /// make tiles of this problem too slow to stop promptly.
    fn tile_words(&self) -> Option<u64> {
        None
    }

    /// Backend-specific timings and counters so far (the GPU splits upload, kernel, readback
    /// and CPU resolution time), for `gaitmap bench`.
    fn report(&self) -> Option<serde_json::Value> {
        None
    }
}

/// The tile size to drive `filler` of `backend` with.
pub fn tile_words(backend: &dyn Backend, filler: &dyn Filler) -> u64 {
    filler.tile_words().unwrap_or(backend.tile_words())
}

/// The compatibility bit matrix shared by the fast backends: bit j of row i (rows of
/// `stride` = ⌈N/32⌉ words) is set when contacts i and j can be touched together, by the
/// reference's own f64 test.
pub(crate) fn compat_matrix(problem: &Problem) -> Result<(Vec<u32>, usize)> {
    compat_bits(problem.n(), |i, j| problem.compatible(i, j))
}

/// The compatibility bit matrix of `n` contacts under `compatible`, of either dimension.
pub(crate) fn compat_bits(n: usize, compatible: impl Fn(u32, u32) -> bool + Sync) -> Result<(Vec<u32>, usize)> {
    use rayon::prelude::*;
    let stride = n.div_ceil(32);
    let bytes = (n as u64) * (stride as u64) * 4;
    if bytes > MAX_COMPAT_BYTES {
        return Err(Error::param(
            "--samples",
            format!(
                "{n} contacts need a {} compatibility matrix in memory; the fast backends allow {} (about {} contacts)",
                indicatif::HumanBytes(bytes),
                indicatif::HumanBytes(MAX_COMPAT_BYTES),
                ((MAX_COMPAT_BYTES * 8) as f64).sqrt() as u64
            ),
        ));
    }
    let mut compat = vec![0u32; n * stride];
    compat.par_chunks_mut(stride).enumerate().for_each(|(i, row)| {
        for j in 0..n {
            if compatible(i as u32, j as u32) {
                row[j / 32] |= 1 << (j % 32);
            }
        }
    });
    Ok((compat, stride))
}

/// Largest compatibility matrix the fast backends build (N ≈ 185,000).
const MAX_COMPAT_BYTES: u64 = 4 << 30;

/// M_1 for the fast backends: N bits, where the reference is as fast as anything.
pub(crate) fn fill_singles(problem: &Problem, first_word: u64, out: &mut [u32]) -> Result<()> {
    Reference.prepare(problem.into())?.fill(MapId::m(1), first_word, out)
}

/// Decide every bit flagged in `unsure` (words from bit `first_bit` of map `id`) with the
/// reference, setting or clearing it in `out`; returns how many there were. The fast backends
/// hand the reference whole tuples this way; the CPU's lane loops instead call the reference
/// on the one remaining test of a tuple whose other tests they already decided.
pub(crate) fn resolve_unsure(
    problem: &Problem,
    binomials: &Binomials,
    id: MapId,
    first_bit: u64,
    unsure: &[u32],
    out: &mut [u32],
) -> u64 {
    let mut count = 0;
    let mut t = [0u32; MAX_K];
    for (w, &word) in unsure.iter().enumerate() {
        for l in ones(word) {
            count += 1;
            binomials.tuple_of(id, first_bit + w as u64 * 32 + l as u64, &mut t[..id.k]);
            if decide::member(problem, id, &t[..id.k]) {
                out[w] |= 1 << l;
            } else {
                out[w] &= !(1 << l);
            }
        }
    }
    count
}

/// [`select`] for `object`: `auto` takes the CPU backend for a solid (the GPU's solid kernels
/// decide only certificates of "no" and the adhesion witness; every member still costs the CPU
/// a fit, so the GPU is not the faster one there).
pub fn select_for(name: &str, adapter: Option<&str>, object: &crate::model::Object) -> Result<Box<dyn Backend>> {
    match (name, object) {
        ("auto", crate::model::Object::Space(_)) => Ok(Box::new(Cpu::new())),
        _ => select(name, adapter),
    }
}

/// The backends this build can offer, by `--backend` name.
///
/// `adapter` picks a GPU adapter by name (`--adapter`); `auto` uses a hardware GPU when there
/// is one and the SIMD CPU backend otherwise.
pub fn select(name: &str, adapter: Option<&str>) -> Result<Box<dyn Backend>> {
    if adapter.is_some() && !matches!(name, "gpu" | "auto") {
        return Err(Error::param("--adapter", format!("applies to --backend gpu or auto, not {name}")));
    }
    match name {
        "reference" => Ok(Box::new(Reference)),
        "cpu" => Ok(Box::new(Cpu::new())),
        "gpu" => Ok(Box::new(Gpu::open(adapter, false)?)),
        // A software Vulkan device is slower than the SIMD path: auto takes hardware only.
        "auto" if adapter.is_none() && !gpu::hardware_may_exist() => Ok(Box::new(Cpu::new())),
        "auto" => match Gpu::open(adapter, adapter.is_none()) {
            Ok(gpu) => Ok(Box::new(gpu)),
            Err(_) if adapter.is_none() => Ok(Box::new(Cpu::new())),
            Err(e) => Err(e),
        },
        other => Err(Error::param("--backend", format!("'{other}' (expected auto, gpu, cpu or reference)"))),
    }
}
