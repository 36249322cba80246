//! The generation driver: contacts → wrench records → tiles → a backend → words → file.
//! Tiles are produced one at a time and streamed to the writer, so memory stays at one tile
//! whatever the map size.

use crate::backend::{Backend, Filler};
use crate::index::{MapId, Tile, TileIter};
use crate::model::solid::Vec3;
use crate::model::{Model, Object, Physics};
use crate::store::{check_contacts, Columns, MapWriter, Meta, Output};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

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
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            n: self.object.len(),
            fingers: self.fingers,
            params: self.physics,
            origin,
            torque_scale,
            contacts_hash: format!("{:016x}", self.object.hash()),
            shape: self.shape.clone(),
            contacts: Columns::from(self.object),
        }
    }
}

/// Number of members of each map, by name (`M2`, `D3`, …).
pub type Counts = BTreeMap<String, u64>;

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
    let model = req.model()?;
    let n = model.view().n();
    let maps: Vec<(MapId, std::ops::Range<u64>)> =
        MapId::all_for(req.fingers).into_iter().map(|id| (id, 0..id.word_count(n).expect("validated"))).collect();
    let meta = req.meta(&model);
    // What a reader would refuse is never written (library callers build their own contacts).
    check_contacts(&meta).map_err(|m| Error::param("contacts", m))?;
    let mut writer = MapWriter::create(dest, &meta, &maps)?;
    let filler = backend.prepare(model.view())?;
    let mut counts = Counts::new();
    let mut done = 0u64;
    for (id, words) in &maps {
        let bit_count = id.bit_count(n).expect("validated");
        let mut members = 0u64;
        drive(
            filler.as_ref(),
            *id,
            TileIter::new(words.clone(), crate::backend::tile_words(backend, filler.as_ref())),
            interrupt,
            |tile, buf| {
                members += popcount(buf);
                writer.write_words(buf)?;
                let bits = tile.bits(bit_count);
                done += bits.end - bits.start;
                progress(done);
                Ok(ControlFlow::Continue(()))
            },
        )?;
        counts.insert(id.to_string(), members);
    }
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

/// Total number of bits a request decides (for progress bars).
pub fn total_bits(n: usize, fingers: usize) -> u64 {
    MapId::all_for(fingers).iter().filter_map(|id| id.bit_count(n)).sum()
}
