//! The `.gmap` map file (SPEC §2) and the numpy export.
//!
//! Layout, all little-endian:
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 8 | magic `GAITMAP\0` |
//! | 8 | 4 | format version (1) |
//! | 12 | 4 | number of maps |
//! | 16 | 8 | metadata offset (64) |
//! | 24 | 8 | metadata length (UTF-8 JSON, [`Meta`]) |
//! | 32 | 8 | map table offset |
//! | 40 | 8 | file length |
//! | 48 | 4 | CRC-32 of bytes 0..table end, this field read as zero |
//! | 52 | 12 | reserved, zero |
//!
//! The map table has one 48-byte [`MapEntry`] per map; each map's `u32` words start at a
//! 64-byte-aligned offset and carry their own CRC-32. A file may hold only a word range of a
//! map (a shard); the entry records which.

mod merge;
mod meta;
pub mod npy;
pub mod output;
mod reader;
mod writer;

pub use merge::merge;
pub use meta::{Columns, ContactColumns, Meta, Part, Planar, SolidColumns};
pub use output::{record_stdout_at_start, Output, OutputDir, StagedDir, STDOUT};
pub(crate) use reader::check_contacts;
pub use reader::{MapFile, MapView};
pub use writer::MapWriter;

use crate::index::{MapId, MapKind};

/// File magic.
pub const MAGIC: &[u8; 8] = b"GAITMAP\0";
/// The format version this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const HEADER_LEN: usize = 64;
const ENTRY_LEN: usize = 48;
const ALIGN: u64 = 64;

/// One row of the map table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MapEntry {
    /// Which map.
    pub id: MapId,
    /// Bits in the whole map, C(N, k) for M_k, C(N, k−1)·N for D_k.
    pub bit_count: u64,
    /// First word of the map held in this file.
    pub first_word: u64,
    /// Number of words held.
    pub word_count: u64,
    /// Byte offset of the words in the file.
    pub offset: u64,
    /// CRC-32 of the words' bytes.
    pub crc: u32,
}

impl MapEntry {
    fn encode(&self) -> [u8; ENTRY_LEN] {
        let mut b = [0u8; ENTRY_LEN];
        b[0] = match self.id.kind {
            MapKind::Equilibrium => b'M',
            MapKind::Regrasp => b'D',
        };
        b[1] = self.id.k as u8;
        b[8..16].copy_from_slice(&self.bit_count.to_le_bytes());
        b[16..24].copy_from_slice(&self.first_word.to_le_bytes());
        b[24..32].copy_from_slice(&self.word_count.to_le_bytes());
        b[32..40].copy_from_slice(&self.offset.to_le_bytes());
        b[40..44].copy_from_slice(&self.crc.to_le_bytes());
        b
    }
}

fn align_up(x: u64) -> u64 {
    x.div_ceil(ALIGN) * ALIGN
}
