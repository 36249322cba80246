//! Backends fill the words of a tile of one map. They know nothing of files or the CLI; the
//! generation driver ([`crate::generate`]) streams their tiles into a map file.

mod cpu;
mod reference;
mod walk;

pub use cpu::Cpu;
pub use reference::Reference;
pub use walk::{walk_equilibrium, walk_regrasp};

use crate::index::MapId;
use crate::model::Problem;
use crate::{Error, Result};

/// A way of computing maps. [`Backend::prepare`] does the per-problem work once (tables,
/// uploads); the returned [`Filler`] then fills tiles.
pub trait Backend: Sync {
    /// Name as given to `--backend`.
    fn name(&self) -> &'static str;

    /// Preferred tile size in words (large enough to amortise setup, small enough for a
    /// responsive progress bar and bounded memory).
    fn tile_words(&self) -> u64;

    /// Per-problem setup.
    fn prepare<'a>(&self, problem: &'a Problem) -> Result<Box<dyn Filler + 'a>>;
}

/// Fills tiles of the maps of one prepared problem.
pub trait Filler: Sync {
    /// Fill `out` with words `first_word..first_word + out.len()` of map `id`. `out` is
    /// zeroed by the caller; bits past the map's end must stay zero.
    fn fill(&self, id: MapId, first_word: u64, out: &mut [u32]) -> Result<()>;
}

/// The backends this build can offer, by `--backend` name.
pub fn select(name: &str) -> Result<Box<dyn Backend>> {
    match name {
        "reference" => Ok(Box::new(Reference)),
        "cpu" | "auto" => Ok(Box::new(Cpu)),
        "gpu" => Err(Error::Backend {
            backend: name.into(),
            msg: "not built into this version yet; use --backend cpu".into(),
        }),
        other => Err(Error::param("--backend", format!("'{other}' (expected auto, gpu, cpu or reference)"))),
    }
}
