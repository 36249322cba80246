//! The generation driver: contacts → wrench records → tiles → a backend → words → file.
//! Tiles are produced one at a time and streamed to the writer, so memory stays at one tile
//! whatever the map size.

use crate::backend::{Backend, Filler};
use crate::index::{MapId, Tile, TileIter};
use crate::model::solid::Vec3;
use crate::model::{Model, Object, Physics};
use crate::shard::{self, ShardSpec};
use crate::store::{check_contacts, Columns, MapWriter, Meta, Output, Part};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Largest number of fingers a map file stores.
pub use crate::index::MAX_K as MAX_FINGERS;

/// What to generate.
pub struct Request<'a> {
    /// The contacts, planar or solid.
    pub object: &'a Object,
    /// Physics parameters, of the same dimension.
    pub physics: Physics,
    /// Number of fingers K: maps M_1..M_K and D_2..D_K.
    pub fingers: usize,
    /// The shape spec the contacts came from, recorded in the metadata.
    pub shape: Option<String>,
    /// A solid's torque reference point o (`--origin`), instead of its volume centroid or
    /// mean contact.
    pub origin: Option<Vec3>,
}

/// The revision of the solid decision's definition, recorded in a solid file's version so
/// that `merge` and `--resume` never join parts decided under different definitions. Raised
/// whenever a change can move a bit: 2 since 2026-12-22, when the small fit's solves and the
/// simplex check that the reference's fallback asks were rounded anew (docs/BACKENDS.md); 3
/// since that fallback also asks three balanced forces (`SolidProblem::balanced`).
const SOLID_REVISION: u32 = 3;

impl Request<'_> {
    /// Check the request as a whole and build its wrench records.
    pub fn model(&self) -> Result<Model> {
        check_size(self.object.len(), self.fingers)?;
        Model::new(self.object, &self.physics, self.origin)
    }

    /// Check the request as a whole (parameters, finger count against N and storage).
    pub fn validate(&self) -> Result<()> {
        self.model().map(drop)
    }

    /// The metadata block for this request.
    pub fn meta(&self, model: &Model) -> Meta {
        let (origin, torque_scale) = model.frame();
        Meta {
            tool_version: match self.physics {
                Physics::Plane(_) => env!("CARGO_PKG_VERSION").to_string(),
                Physics::Space(_) => format!("{}+solid.{SOLID_REVISION}", env!("CARGO_PKG_VERSION")),
            },
            n: self.object.len(),
            fingers: self.fingers,
            params: self.physics,
            origin,
            torque_scale,
            contacts_hash: format!("{:016x}", self.object.hash()),
            shape: self.shape.clone(),
            contacts: Columns::from(self.object),
            shard: None,
        }
    }
}

/// Number of members of each map, by name (`M2`, `D3`, …).
pub type Counts = BTreeMap<String, u64>;

/// How [`generate_with`] runs beyond what it computes.
#[derive(Clone, Debug, Default)]
pub struct Options {
    /// Compute only this shard of the maps, into a part file for `merge` ([`crate::shard`]).
    pub shard: Option<ShardSpec>,
    /// Keep a journal to resume from; without one the file is staged in a temporary file that
    /// a failure removes.
    pub journal: Option<Journaling>,
}

/// A resumable run's journal ([`MapWriter::resumable`]).
#[derive(Clone, Copy, Debug)]
pub struct Journaling {
    /// Continue the run the journal records (a journal found without it is refused).
    pub resume: bool,
    /// Checkpoint after a tile once this long has passed since the last checkpoint (each one
    /// syncs the file, so not after every tile of a fast backend).
    pub every: Duration,
}

/// Generate every map of `req` with `backend` into `dest` (atomically). `progress` gets the
/// number of bits done after each tile; setting `interrupt` stops at the next tile and
/// leaves nothing behind.
pub fn generate(
    req: &Request<'_>,
    backend: &dyn Backend,
    dest: &Output,
    progress: &dyn Fn(u64),
    interrupt: &AtomicBool,
) -> Result<Counts> {
    generate_with(req, backend, dest, &Options::default(), &|done, _| progress(done), interrupt)
}

/// [`generate`] with [`Options`]: `progress` gets the bits done and the bits this run decides
/// in all (those of its shard; a resumed run starts past what was done). An interrupted or
/// failed run with a journal checkpoints what it has, and `--resume` continues it.
pub fn generate_with(
    req: &Request<'_>,
    backend: &dyn Backend,
    dest: &Output,
    options: &Options,
    progress: &dyn Fn(u64, u64),
    interrupt: &AtomicBool,
) -> Result<Counts> {
    let model = req.model()?;
    let n = model.view().n();
    let mut meta = req.meta(&model);
    let maps: Vec<(MapId, std::ops::Range<u64>)> = match options.shard {
        None => {
            MapId::all_for(req.fingers).into_iter().map(|id| (id, 0..id.word_count(n).expect("validated"))).collect()
        }
        Some(spec) if !spec.is_valid() => {
            return Err(Error::param("--shard", format!("{}/{} does not exist", spec.index, spec.count)));
        }
        Some(spec) => {
            let request = meta.request_hash();
            meta.shard = Some(Part { index: spec.index, count: spec.count, request });
            shard::plan(model.view(), req.fingers, spec.count).swap_remove(spec.index)
        }
    };
    // What a reader would refuse is never written (library callers build their own contacts).
    check_contacts(&meta).map_err(|m| Error::param("contacts", m))?;
    // Prepared first: a backend that cannot start leaves nothing to resume behind.
    let filler = backend.prepare(model.view())?;
    let (mut writer, mut skip) = match options.journal {
        None => (MapWriter::create(dest, &meta, &maps)?, 0),
        Some(j) => MapWriter::resumable(dest, &meta, &maps, j.resume)?,
    };
    let resumed = skip;
    let bits_of = |id: MapId, words: &std::ops::Range<u64>| {
        let bit_count = id.bit_count(n).expect("validated");
        (words.end * 32).min(bit_count).saturating_sub(words.start * 32)
    };
    let total: u64 = maps.iter().map(|(id, words)| bits_of(*id, words)).sum();
    let every = options.journal.map(|j| j.every);
    let mut last = Instant::now();
    let mut done = 0u64;
    let mut fill_all = || -> Result<()> {
        for (id, words) in &maps {
            let skipped = skip.min(words.end - words.start);
            skip -= skipped;
            done += bits_of(*id, &(words.start..words.start + skipped));
            progress(done, total);
            let tiles =
                TileIter::new(words.start + skipped..words.end, crate::backend::tile_words(backend, filler.as_ref()));
            drive(filler.as_ref(), *id, tiles, interrupt, |tile, buf| {
                writer.write_words(buf)?;
                done += bits_of(*id, &(tile.first_word..tile.first_word + tile.words));
                progress(done, total);
                if every.is_some_and(|e| last.elapsed() >= e) {
                    writer.checkpoint()?;
                    last = Instant::now();
                }
                Ok(ControlFlow::Continue(()))
            })?;
        }
        // A stop asked for during the last tile's report still stops: nothing is published.
        match interrupt.load(Ordering::Relaxed) {
            true => Err(Error::Interrupted),
            false => Ok(()),
        }
    };
    if let Err(e) = fill_all() {
        // Keep what was done for --resume (the error says why the run stopped); a fresh run
        // that wrote nothing leaves nothing.
        if resumed == 0 && writer.words_done() == 0 {
            writer.discard();
        } else {
            let _ = writer.checkpoint();
        }
        return Err(e);
    }
    let counts = writer.members().map(|(id, m)| (id.to_string(), m)).collect();
    writer.finish()?;
    Ok(counts)
}

/// The one tile loop of generation, sweeps and benchmarks: fill each tile of map `id` in
/// turn and hand its words to `sink`, stopping cleanly when `interrupt` is set or when
/// `sink` breaks.
pub fn drive(
    filler: &dyn Filler,
    id: MapId,
    tiles: impl IntoIterator<Item = Tile>,
    interrupt: &AtomicBool,
    mut sink: impl FnMut(Tile, &[u32]) -> Result<ControlFlow<()>>,
) -> Result<()> {
    let mut buf = Vec::new();
    for tile in tiles {
        if interrupt.load(Ordering::Relaxed) {
            return Err(Error::Interrupted);
        }
        buf.clear();
        buf.resize(tile.words as usize, 0);
        filler.fill(id, tile.first_word, &mut buf)?;
        if sink(tile, &buf)?.is_break() {
            break;
        }
    }
    Ok(())
}

/// Number of set bits in `words`.
pub fn popcount(words: &[u32]) -> u64 {
    words.iter().map(|w| w.count_ones() as u64).sum()
}

/// Largest map a file stores, in bits (2^46 bits = 8 TiB).
pub const MAX_MAP_BITS: u64 = 1 << 46;

/// Check that `fingers` fingers over `n` contacts give maps a file can store — before any
/// contact is sampled or read.
pub fn check_size(n: usize, fingers: usize) -> Result<()> {
    if fingers == 0 || fingers > MAX_FINGERS {
        return Err(Error::param("--fingers", format!("{fingers} (must be 1..={MAX_FINGERS})")));
    }
    if n < fingers {
        return Err(Error::param(
            "--fingers",
            format!("{fingers} fingers need at least as many contacts, the set has {n}"),
        ));
    }
    for id in MapId::all_for(fingers) {
        match id.bit_count(n) {
            Some(b) if b <= MAX_MAP_BITS => {}
            bits => {
                let size =
                    bits.map_or("more than 2^64 bits".to_string(), |b| format!("{}", indicatif::HumanBytes(b / 8)));
                return Err(Error::param(
                    "--samples",
                    format!(
                        "{id} over {n} contacts would take {size}; a map holds at most {} (fewer samples or fingers)",
                        indicatif::HumanBytes(MAX_MAP_BITS / 8)
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Total number of bits a request decides, all maps together.
pub fn total_bits(n: usize, fingers: usize) -> u64 {
    MapId::all_for(fingers).iter().filter_map(|id| id.bit_count(n)).sum()
}
