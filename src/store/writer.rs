//! Streaming writer: maps are written word range by word range into a temporary file next
//! to the destination, checksummed on the way, and renamed into place only when complete —
//! an interrupted or failed run never leaves a half-written map.

use super::{align_up, MapEntry, Meta, Output, ALIGN, ENTRY_LEN, FORMAT_VERSION, HEADER_LEN, MAGIC};
use crate::index::MapId;
use crate::{Error, Result};
use std::io::{BufWriter, Seek, SeekFrom, Write};
use std::ops::Range;

#[cfg(target_endian = "big")]
compile_error!("gaitmap writes little-endian words straight from memory");

/// Writes one `.gmap` file.
pub struct MapWriter<'o> {
    dest: &'o Output,
    tmp: tempfile::NamedTempFile,
    out: BufWriter<std::fs::File>,
    prefix: Vec<u8>,
    table_offset: usize,
    entries: Vec<MapEntry>,
    file_len: u64,
    current: usize,
    done: u64,
    hasher: crc32fast::Hasher,
}

impl<'o> MapWriter<'o> {
    /// Start a file at `dest` holding, for each `(map, words)`, that word range of the map.
    /// Refuses, before writing anything, a file larger than the free space.
    pub fn create(dest: &'o Output, meta: &Meta, maps: &[(MapId, Range<u64>)]) -> Result<MapWriter<'o>> {
        let tmp = dest.temp_file()?;
        let out = BufWriter::with_capacity(1 << 20, tmp.reopen().map_err(|e| Error::io(tmp.path(), e))?);
        let meta_json = serde_json::to_vec(meta).expect("metadata serialises");
        let table_offset = (HEADER_LEN + meta_json.len()).div_ceil(8) * 8;
        let mut offset = align_up((table_offset + ENTRY_LEN * maps.len()) as u64);
        let mut entries = Vec::with_capacity(maps.len());
        for (id, words) in maps {
            let bit_count =
                id.bit_count(meta.n).ok_or_else(|| Error::param("--samples", "map too large to address"))?;
            let word_count = words.end - words.start;
            entries.push(MapEntry { id: *id, bit_count, first_word: words.start, word_count, offset, crc: 0 });
            offset = align_up(offset + word_count * 4);
        }
        let mut prefix = vec![0u8; table_offset + ENTRY_LEN * maps.len()];
        prefix[..8].copy_from_slice(MAGIC);
        prefix[8..12].copy_from_slice(&FORMAT_VERSION.to_le_bytes());
        prefix[12..16].copy_from_slice(&(maps.len() as u32).to_le_bytes());
        prefix[16..24].copy_from_slice(&(HEADER_LEN as u64).to_le_bytes());
        prefix[24..32].copy_from_slice(&(meta_json.len() as u64).to_le_bytes());
        prefix[32..40].copy_from_slice(&(table_offset as u64).to_le_bytes());
        prefix[40..48].copy_from_slice(&offset.to_le_bytes());
        prefix[HEADER_LEN..HEADER_LEN + meta_json.len()].copy_from_slice(&meta_json);
        dest.ensure_space(offset)?;
        let mut w = MapWriter {
            dest,
            tmp,
            out,
            prefix,
            table_offset,
            entries,
            file_len: offset,
            current: 0,
            done: 0,
            hasher: crc32fast::Hasher::new(),
        };
        let prefix = w.prefix.clone();
        w.put(&prefix)?;
        w.pad_to(w.entries.first().map_or(w.file_len, |e| e.offset))?;
        w.skip_empty()?;
        Ok(w)
    }

    /// Append the next words, in map order and word order.
    pub fn write_words(&mut self, mut words: &[u32]) -> Result<()> {
        while !words.is_empty() {
            let entry = self
                .entries
                .get(self.current)
                .ok_or_else(|| Error::param("map writer", "more words than the maps hold"))?;
            let take = ((entry.word_count - self.done) as usize).min(words.len());
            let bytes: &[u8] = bytemuck::cast_slice(&words[..take]);
            self.hasher.update(bytes);
            self.put(bytes)?;
            self.done += take as u64;
            words = &words[take..];
            self.skip_empty()?;
        }
        Ok(())
    }

    /// Close the current map(s) once all their words are in, padding to the next offset.
    fn skip_empty(&mut self) -> Result<()> {
        while let Some(&e) = self.entries.get(self.current) {
            if self.done < e.word_count {
                break;
            }
            let crc = std::mem::take(&mut self.hasher).finalize();
            self.entries[self.current].crc = crc;
            let next = self.entries.get(self.current + 1).map_or(self.file_len, |n| n.offset);
            let end = e.offset + e.word_count * 4;
            self.current += 1;
            self.done = 0;
            self.pad_bytes(next - end)?;
        }
        Ok(())
    }

    /// Write the table and header checksums, sync and rename into place.
    pub fn finish(mut self) -> Result<()> {
        if self.current != self.entries.len() {
            return Err(Error::param("map writer", "finished before every map was written"));
        }
        for (i, e) in self.entries.iter().enumerate() {
            let at = self.table_offset + i * ENTRY_LEN;
            self.prefix[at..at + ENTRY_LEN].copy_from_slice(&e.encode());
        }
        let crc = crc32fast::hash(&self.prefix);
        self.prefix[48..52].copy_from_slice(&crc.to_le_bytes());
        let tmp_path = self.tmp.path().to_path_buf();
        let io = |e| Error::io(&tmp_path, e);
        self.out.flush().map_err(io)?;
        let file = self.out.get_mut();
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        file.write_all(&self.prefix).map_err(io)?;
        self.dest.publish(self.tmp)
    }

    fn put(&mut self, bytes: &[u8]) -> Result<()> {
        self.out.write_all(bytes).map_err(|e| Error::io(self.tmp.path(), e))
    }

    fn pad_to(&mut self, offset: u64) -> Result<()> {
        self.pad_bytes(offset - self.prefix.len() as u64)
    }

    fn pad_bytes(&mut self, n: u64) -> Result<()> {
        debug_assert!(n < ALIGN + 8);
        self.put(&vec![0u8; n as usize])
    }
}
