//! Streaming writer: maps are written word range by word range into a file beside the
//! destination, checksummed on the way, and renamed into place only when complete — an
//! interrupted or failed run never leaves a half-written map. The header (magic included) is
//! written last, so an unfinished file is never taken for a map file.
//!
//! A resumable writer ([`MapWriter::resumable`]) writes `NAME.partial` and keeps a journal,
//! `NAME.journal`, of the words written so far and their checksums, replaced atomically at
//! each [`MapWriter::checkpoint`] after the words are synced; a run killed in any way
//! continues from its last checkpoint and writes the same bytes as an uninterrupted run.

use super::{align_up, MapEntry, Meta, Output, ALIGN, ENTRY_LEN, FORMAT_VERSION, HEADER_LEN, MAGIC};
use crate::index::MapId;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fs::File;
use std::io::{BufWriter, Read, Seek, SeekFrom, Write};
use std::ops::Range;
use std::path::{Path, PathBuf};

#[cfg(target_endian = "big")]
compile_error!("gaitmap writes little-endian words straight from memory");

/// Writes one `.gmap` file.
pub struct MapWriter<'o> {
    dest: &'o Output,
    staging: Staging,
    out: BufWriter<File>,
    prefix: Vec<u8>,
    table_offset: usize,
    entries: Vec<MapEntry>,
    file_len: u64,
    current: usize,
    done: u64,
    hasher: crc32fast::Hasher,
    /// Set bits written, per map.
    members: Vec<u64>,
    /// xxh3-64 of the metadata, for the journal.
    meta_hash: String,
}

/// Where the file is staged.
enum Staging {
    /// A temporary file, removed unless published.
    Temp(tempfile::NamedTempFile),
    /// A partial file kept across runs with its journal (the open file holds its lock).
    Partial { path: PathBuf, journal: PathBuf },
}

/// What a journal records: the run it belongs to and how far it got.
#[derive(Serialize, Deserialize, PartialEq, Debug)]
#[serde(deny_unknown_fields)]
struct Journal {
    /// xxh3-64 of the file's metadata (the request, and the shard of a part).
    meta: String,
    /// Each map's name and word range, as in the table.
    maps: Vec<(String, u64, u64)>,
    /// Words written, all maps in order.
    done: u64,
    /// CRC-32 of each map's words written so far (maps not begun: none).
    crcs: Vec<u32>,
}

impl<'o> MapWriter<'o> {
    /// Start a file at `dest` holding, for each `(map, words)`, that word range of the map, in
    /// a temporary file. Refuses, before writing anything, a file larger than the free space.
    pub fn create(dest: &'o Output, meta: &Meta, maps: &[(MapId, Range<u64>)]) -> Result<MapWriter<'o>> {
        let tmp = dest.temp_file()?;
        let file = tmp.reopen().map_err(|e| Error::io(tmp.path(), e))?;
        let mut w = MapWriter::new(dest, Staging::Temp(tmp), file, meta, maps, 0)?;
        w.begin()?;
        Ok(w)
    }

    /// [`MapWriter::create`] in the resumable partial file of `dest`, continuing the run its
    /// journal records when `resume` is set (a journal without `resume` is refused, so that
    /// no run's work is discarded unasked). Returns the writer and the number of words already
    /// written, all maps in order; the caller computes the rest.
    pub fn resumable(
        dest: &'o Output,
        meta: &Meta,
        maps: &[(MapId, Range<u64>)],
        resume: bool,
    ) -> Result<(MapWriter<'o>, u64)> {
        let (path, journal) = dest.partial_paths()?;
        let existed = std::fs::symlink_metadata(&path).is_ok();
        let file = open_own(&path, false)?;
        let made = MapWriter::open_partial(dest, meta, maps, resume, &path, &journal, file);
        if made.is_err() && !existed {
            let _ = std::fs::remove_file(&path); // made by this run, and holding nothing yet
        }
        made
    }

    /// [`MapWriter::resumable`] once the partial file at `path` is open.
    fn open_partial(
        dest: &'o Output,
        meta: &Meta,
        maps: &[(MapId, Range<u64>)],
        resume: bool,
        path: &Path,
        journal: &Path,
        file: File,
    ) -> Result<(MapWriter<'o>, u64)> {
        let (path, journal) = (path.to_path_buf(), journal.to_path_buf());
        // Only a lock held elsewhere stops the run: a file system without locks (NFS mounted
        // `nolock`, Lustre without `flock`) says so with another error, and the run goes on.
        if rustix::fs::flock(&file, rustix::fs::FlockOperation::NonBlockingLockExclusive)
            == Err(rustix::io::Errno::WOULDBLOCK)
        {
            return Err(Error::Input {
                path: path.clone(),
                msg: "another gaitmap run is writing this partial file (it is locked); wait for it or stop it".into(),
            });
        }
        let record = read_journal(&journal, &path)?;
        let kept = file.metadata().map_err(|e| Error::io(&path, e))?.len();
        if record.is_none() && kept > 0 {
            // Not a run of ours to continue or to overwrite: gaitmap writes a journal before
            // any word.
            return Err(Error::Input {
                path: path.clone(),
                msg: format!("exists without its journal {}; move or delete it first", journal.display()),
            });
        }
        let staging = Staging::Partial { path: path.clone(), journal: journal.clone() };
        let mut w = MapWriter::new(dest, staging, file, meta, maps, kept)?;
        let Some(record) = record else {
            w.begin()?;
            w.checkpoint()?;
            return Ok((w, 0));
        };
        let bad = |msg: String| Error::Input { path: journal.clone(), msg };
        let (done, of) = (record.done, w.entries.iter().map(|e| e.word_count).sum::<u64>().max(1));
        if !resume {
            return Err(bad(format!(
                "an interrupted run ({:.1}% done) is kept in {}; add --resume to continue it, or delete both files to \
                 start over",
                100.0 * done as f64 / of as f64,
                path.display()
            )));
        }
        if record != w.journal(&record.crcs, done) {
            return Err(bad(format!(
                "records a run of other inputs, parameters or shard than this one; delete it and {} to start over",
                path.display()
            )));
        }
        w.reopen_at(done, &record.crcs)?;
        Ok((w, done))
    }

    fn new(
        dest: &'o Output,
        staging: Staging,
        file: File,
        meta: &Meta,
        maps: &[(MapId, Range<u64>)],
        kept: u64,
    ) -> Result<MapWriter<'o>> {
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
        // `kept`: the bytes of a partial file already there, which a resumed run reuses.
        dest.ensure_space(offset.saturating_sub(kept))?;
        Ok(MapWriter {
            dest,
            staging,
            out: BufWriter::with_capacity(1 << 20, file),
            prefix,
            table_offset,
            entries,
            file_len: offset,
            current: 0,
            done: 0,
            hasher: crc32fast::Hasher::new(),
            members: vec![0; maps.len()],
            meta_hash: format!("{:016x}", xxhash_rust::xxh3::xxh3_64(&meta_json)),
        })
    }

    /// Write the file's start from scratch: zeros where the header goes (it is written last),
    /// then the padding before the first map.
    fn begin(&mut self) -> Result<()> {
        let io = |e| Error::io(self.staging.path(), e);
        self.out.get_mut().set_len(0).map_err(io)?;
        self.out.seek(SeekFrom::Start(0)).map_err(io)?;
        self.put(&vec![0u8; self.prefix.len()])?;
        self.pad_to(self.entries.first().map_or(self.file_len, |e| e.offset))?;
        self.skip_empty()
    }

    /// Continue after the first `done` words, checking them against the journal's `crcs` by
    /// reading them back (a partial file damaged since is refused, not trusted).
    fn reopen_at(&mut self, done: u64, crcs: &[u32]) -> Result<()> {
        let path = self.staging.path().to_path_buf();
        let io = |err| Error::io(&path, err);
        let damaged = |what: String| Error::Input {
            path: path.clone(),
            msg: format!("{what}; delete it and its journal to start over"),
        };
        // First only read, so that a file refused is left as it was.
        let (mut left, mut current, mut end) = (done, 0, self.entries.first().map_or(self.file_len, |e| e.offset));
        let file = self.out.get_mut();
        while current < self.entries.len() {
            let e = self.entries[current];
            let take = left.min(e.word_count);
            let mut hasher = crc32fast::Hasher::new();
            file.seek(SeekFrom::Start(e.offset)).map_err(io)?;
            let mut sink = HashWriter { hasher: &mut hasher, ones: 0 };
            let read = std::io::copy(&mut file.take(take * 4), &mut sink).map_err(io)?;
            self.members[current] = sink.ones;
            if read != take * 4 {
                let bytes = take * 4;
                return Err(damaged(format!("is shorter than its journal says ({read} of {bytes} bytes of {})", e.id)));
            }
            if crcs.get(current) != Some(&hasher.clone().finalize()) {
                return Err(damaged(format!("map {} does not match its journal's checksum", e.id)));
            }
            left -= take;
            if take < e.word_count {
                self.hasher = hasher;
                self.done = take;
                end = e.offset + take * 4;
                break;
            }
            self.entries[current].crc = hasher.finalize();
            end = self.entries.get(current + 1).map_or(self.file_len, |n| n.offset);
            current += 1;
        }
        self.current = current;
        // Then the bytes no checksum covers, written anew: the header's place, the padding
        // before the first map and after each complete one; and whatever followed the
        // checkpoint, cut off.
        let mut zeros = vec![(0, self.entries.first().map_or(self.file_len, |e| e.offset))];
        for (i, e) in self.entries[..current].iter().enumerate() {
            let next = self.entries.get(i + 1).map_or(self.file_len, |n| n.offset);
            zeros.push((e.offset + e.word_count * 4, next));
        }
        for (from, to) in zeros {
            file.seek(SeekFrom::Start(from)).map_err(io)?;
            file.write_all(&vec![0u8; (to - from) as usize]).map_err(io)?;
        }
        file.set_len(end).map_err(io)?;
        file.seek(SeekFrom::Start(end)).map_err(io)?;
        self.skip_empty()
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
            // Counted once written, so that a failed write leaves the journal's words and
            // checksums in step.
            self.put(bytes)?;
            self.hasher.update(bytes);
            self.members[self.current] += words[..take].iter().map(|w| w.count_ones() as u64).sum::<u64>();
            self.done += take as u64;
            words = &words[take..];
            self.skip_empty()?;
        }
        Ok(())
    }

    /// Each map with its set bits written so far.
    pub fn members(&self) -> impl Iterator<Item = (MapId, u64)> + '_ {
        self.entries.iter().zip(&self.members).map(|(e, &m)| (e.id, m))
    }

    /// Make the words written so far durable and record them in the journal (a resumable
    /// writer only), so that a run killed after this continues from here.
    pub fn checkpoint(&mut self) -> Result<()> {
        let Staging::Partial { path, journal, .. } = &self.staging else { return Ok(()) };
        let io = |e| Error::io(path, e);
        self.out.flush().map_err(io)?;
        self.out.get_ref().sync_data().map_err(io)?;
        let mut crcs: Vec<u32> = self.entries[..self.current].iter().map(|e| e.crc).collect();
        if self.current < self.entries.len() {
            crcs.push(self.hasher.clone().finalize());
        }
        let record = serde_json::to_vec(&self.journal(&crcs, self.words_done())).expect("journal serialises");
        // Replace only our own journal: a file another program put at its path is not lost.
        if journal.exists() && !is_journal_of(journal, &self.meta_hash) {
            return Err(Error::Input {
                path: journal.clone(),
                msg: "was replaced by a file that is not this run's journal; stopping (the partial file stays)".into(),
            });
        }
        let dir = journal.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
        let jio = |e| Error::io(journal, e);
        let mut staged = super::output::temp_file_in(dir, 0o644)?;
        staged.write_all(&record).and_then(|()| staged.as_file().sync_all()).map_err(jio)?;
        staged.persist(journal).map_err(|e| jio(e.error))?;
        super::output::sync_folder(dir);
        Ok(())
    }

    /// The journal of this file after `done` words with checksums `crcs`.
    fn journal(&self, crcs: &[u32], done: u64) -> Journal {
        Journal {
            meta: self.meta_hash.clone(),
            maps: self.entries.iter().map(|e| (e.id.to_string(), e.first_word, e.word_count)).collect(),
            done,
            crcs: crcs.to_vec(),
        }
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

    /// Write the table and the header with its checksum, sync and rename into place (and
    /// remove the journal of a resumable writer).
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
        let io = |e| Error::io(self.staging.path(), e);
        self.out.flush().map_err(io)?;
        let file = self.out.get_mut();
        file.seek(SeekFrom::Start(0)).map_err(io)?;
        file.write_all(&self.prefix).map_err(io)?;
        match self.staging {
            Staging::Temp(tmp) => self.dest.publish(tmp),
            Staging::Partial { path, journal } => {
                self.dest.publish_partial(&path, self.out.get_ref())?;
                if !is_journal_of(&journal, &self.meta_hash) {
                    return Ok(()); // gone, or another program's file now: not ours to remove
                }
                std::fs::remove_file(&journal).map_err(|e| Error::io(&journal, e))
            }
        }
    }

    /// Give up a run that wrote no words: its partial file and journal go too (a temporary
    /// file goes anyway), so that nothing blocks the next run.
    pub fn discard(self) {
        if let Staging::Partial { path, journal, .. } = &self.staging {
            let _ = std::fs::remove_file(journal);
            let _ = std::fs::remove_file(path);
        }
    }

    /// Words written so far, all maps in order (by this run and the one it resumes).
    pub fn words_done(&self) -> u64 {
        self.entries[..self.current].iter().map(|e| e.word_count).sum::<u64>() + self.done
    }

    fn put(&mut self, bytes: &[u8]) -> Result<()> {
        self.out.write_all(bytes).map_err(|e| Error::io(self.staging.path(), e))
    }

    fn pad_to(&mut self, offset: u64) -> Result<()> {
        self.pad_bytes(offset - self.prefix.len() as u64)
    }

    fn pad_bytes(&mut self, n: u64) -> Result<()> {
        debug_assert!(n < ALIGN + 8);
        self.put(&vec![0u8; n as usize])
    }
}

impl Staging {
    fn path(&self) -> &Path {
        match self {
            Staging::Temp(tmp) => tmp.path(),
            Staging::Partial { path, .. } => path,
        }
    }
}

/// Open (creating) a file of the writer's own for writing, `truncate`d or not: never through a
/// symbolic link and never anything but a regular file, so that a link or FIFO planted at
/// `NAME.partial` cannot make gaitmap overwrite another file or block.
fn open_own(path: &Path, truncate: bool) -> Result<File> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true).write(true).create(true).truncate(truncate);
    match super::output::open_regular(path, &mut options, false) {
        Ok(Some(file)) => Ok(file),
        Ok(None) => {
            Err(Error::Input { path: path.to_path_buf(), msg: "is not a regular file; move it away first".into() })
        }
        Err(e) => Err(Error::Input {
            path: path.to_path_buf(),
            msg: format!(
                "cannot be opened for writing ({e}); gaitmap keeps its work here until the map file is complete, \
                 and follows no symbolic link to it"
            ),
        }),
    }
}

/// The journal at `journal`, if there is one to continue (a journal whose partial file is gone
/// is stale: a run that finished but was killed before removing it).
fn read_journal(journal: &Path, partial: &Path) -> Result<Option<Journal>> {
    let text = match read_own(journal) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(Error::Input {
                path: journal.to_path_buf(),
                msg: format!(
                    "cannot be read as gaitmap's journal ({e}); delete it and {} to start over",
                    partial.display()
                ),
            })
        }
        Ok(text) => text,
    };
    let record: Journal = serde_json::from_slice(&text).map_err(|e| Error::Input {
        path: journal.to_path_buf(),
        msg: format!("is not a gaitmap journal ({e}); move it away, or delete it and {}", partial.display()),
    })?;
    if std::fs::metadata(partial).map(|m| m.len()).unwrap_or(0) == 0 {
        std::fs::remove_file(journal).map_err(|e| Error::io(journal, e))?;
        return Ok(None);
    }
    Ok(Some(record))
}

/// Whether `journal` is a gaitmap journal of the file whose metadata hashes to `meta`.
fn is_journal_of(journal: &Path, meta: &str) -> bool {
    read_own(journal).ok().and_then(|t| serde_json::from_slice::<Journal>(&t).ok()).is_some_and(|j| j.meta == meta)
}

/// Largest journal read: a real one takes a few hundred bytes.
const MAX_JOURNAL_BYTES: u64 = 1 << 16;

/// The bytes of a regular file of at most [`MAX_JOURNAL_BYTES`], read without following a
/// symbolic link or blocking on a FIFO.
fn read_own(path: &Path) -> std::io::Result<Vec<u8>> {
    let file = super::output::open_regular(path, std::fs::OpenOptions::new().read(true), false)?
        .filter(|f| f.metadata().is_ok_and(|m| m.len() <= MAX_JOURNAL_BYTES))
        .ok_or_else(|| std::io::Error::other("not a small regular file"))?;
    let mut text = Vec::new();
    file.take(MAX_JOURNAL_BYTES).read_to_end(&mut text)?;
    Ok(text)
}

/// Feeds what is copied into it to a CRC, counting its set bits.
struct HashWriter<'h> {
    hasher: &'h mut crc32fast::Hasher,
    ones: u64,
}

impl Write for HashWriter<'_> {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.hasher.update(buf);
        self.ones += buf.iter().map(|b| b.count_ones() as u64).sum::<u64>();
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
