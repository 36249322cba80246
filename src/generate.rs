//! The generation driver: contacts → wrench records → tiles → a backend → words → file.
//! Tiles are produced one at a time and streamed to the writer, so memory stays at one tile
//! whatever the map size.

use crate::backend::Backend;
use crate::index::{MapId, TileIter};
use crate::model::{ContactSet, Params, Problem};
use crate::store::{ContactColumns, MapWriter, Meta};
use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Largest number of fingers a map file stores.
pub use crate::index::MAX_K as MAX_FINGERS;

/// What to generate.
pub struct Request<'a> {
    /// The contacts.
    pub contacts: &'a ContactSet,
    /// Physics parameters.
    pub params: Params,
    /// Number of fingers K: maps M_1..M_K and D_2..D_K.
    pub fingers: usize,
    /// The shape spec the contacts came from, recorded in the metadata.
    pub shape: Option<String>,
}

impl Request<'_> {
    /// Check the request as a whole (parameters, finger count against N and storage).
    pub fn validate(&self) -> Result<()> {
        self.params.validate()?;
        if self.fingers == 0 || self.fingers > MAX_FINGERS {
            return Err(Error::param("--fingers", format!("{} (must be 1..={MAX_FINGERS})", self.fingers)));
        }
        let n = self.contacts.len();
        if n < self.fingers {
            return Err(Error::param(
                "--fingers",
                format!("{} fingers need at least as many contacts, the set has {n}", self.fingers),
            ));
        }
        for id in MapId::all_for(self.fingers) {
            if id.bit_count(n).is_none_or(|b| b > (1u64 << 46)) {
                return Err(Error::param("--samples", format!("{id} over {n} contacts is too large to store")));
            }
        }
        Ok(())
    }

    /// The metadata block for this request.
    pub fn meta(&self, problem: &Problem) -> Meta {
        Meta {
            tool_version: env!("CARGO_PKG_VERSION").to_string(),
            n: self.contacts.len(),
            fingers: self.fingers,
            params: self.params,
            origin: [problem.origin.x, problem.origin.y],
            torque_scale: problem.torque_scale,
            contacts_hash: format!("{:016x}", self.contacts.hash()),
            shape: self.shape.clone(),
            contacts: ContactColumns::from(self.contacts),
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
    dest: &Path,
    progress: &dyn Fn(u64),
    interrupt: &AtomicBool,
) -> Result<Counts> {
    req.validate()?;
    let problem = Problem::new(req.contacts, req.params);
    let n = problem.n();
    let maps: Vec<(MapId, std::ops::Range<u64>)> =
        MapId::all_for(req.fingers).into_iter().map(|id| (id, 0..id.word_count(n).expect("validated"))).collect();
    let filler = backend.prepare(&problem)?;
    let mut writer = MapWriter::create(dest, &req.meta(&problem), &maps)?;
    let mut counts = Counts::new();
    let mut done = 0u64;
    for (id, words) in &maps {
        let bit_count = id.bit_count(n).expect("validated");
        let mut members = 0u64;
        for tile in TileIter::new(words.clone(), backend.tile_words()) {
            if interrupt.load(Ordering::Relaxed) {
                return Err(Error::Interrupted);
            }
            let mut buf = vec![0u32; tile.words as usize];
            filler.fill(*id, tile.first_word, &mut buf)?;
            members += buf.iter().map(|w| w.count_ones() as u64).sum::<u64>();
            writer.write_words(&buf)?;
            let bits = tile.bits(bit_count);
            done += bits.end - bits.start;
            progress(done);
        }
        counts.insert(id.to_string(), members);
    }
    writer.finish()?;
    Ok(counts)
}

/// Total number of bits a request decides (for progress bars).
pub fn total_bits(n: usize, fingers: usize) -> u64 {
    MapId::all_for(fingers).iter().filter_map(|id| id.bit_count(n)).sum()
}
