//! Memory-mapped, zero-copy reading with full validation: a truncated, corrupted or
//! future-version file gets an error naming the problem, never a panic or a wrong answer.

use super::{MapEntry, Meta, ENTRY_LEN, FORMAT_VERSION, HEADER_LEN, MAGIC};
use crate::index::{Binomials, MapId, MapKind, MAX_K};
use crate::{Error, Result};
use std::path::{Path, PathBuf};

/// An open map file.
pub struct MapFile {
    path: PathBuf,
    mmap: memmap2::Mmap,
    meta: Meta,
    entries: Vec<MapEntry>,
    binomials: Binomials,
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes"))
}

fn u64_at(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().expect("8 bytes"))
}

/// The fixed header fields, before they are trusted.
struct Header {
    count: usize,
    meta: std::ops::Range<usize>,
    table_off: u64,
    table_end: usize,
    file_len: u64,
}

impl MapFile {
    /// Open and validate `path`; with `verify`, also check every map's checksum.
    pub fn open(path: &Path, verify: bool) -> Result<MapFile> {
        let bad = |msg: String| Error::Format { path: path.to_path_buf(), msg };
        // Checked before opening: opening a FIFO would block, and only files can be mapped.
        let kind = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if kind.is_dir() {
            return Err(bad("is a folder, not a map file".into()));
        }
        if !kind.is_file() {
            return Err(bad("is not a regular file (map files are memory-mapped)".into()));
        }
        let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
        let len = file.metadata().map_err(|e| Error::io(path, e))?.len();
        if len < HEADER_LEN as u64 {
            return Err(bad(format!(
                "truncated or not a map file: {len} bytes, less than the {HEADER_LEN}-byte header"
            )));
        }
        // SAFETY: the map is read-only and gaitmap never modifies a finished file in place
        // (writers rename a new file over it), so the bytes cannot change under us unless
        // another program rewrites the file in place while we read it.
        let mmap = unsafe { memmap2::Mmap::map(&file) }.map_err(|e| Error::io(path, e))?;
        let b: &[u8] = &mmap;
        let header = read_header(b, len).map_err(bad)?;
        let meta: Meta =
            serde_json::from_slice(&b[header.meta.clone()]).map_err(|e| bad(format!("unreadable metadata: {e}")))?;
        if !meta.contacts.consistent()
            || meta.contacts.len() != meta.n
            || meta.n < 3
            || meta.fingers == 0
            || meta.fingers > MAX_K
        {
            return Err(bad("inconsistent metadata".into()));
        }
        check_frame(&meta).map_err(|m| bad(format!("metadata outside the input domain: {m}")))?;
        check_contacts(&meta).map_err(|m| bad(format!("inconsistent metadata: {m}")))?;
        let entries = read_table(b, &header, meta.n).map_err(bad)?;
        let maps: Vec<MapId> = entries.iter().map(|e| e.id).collect();
        if maps != MapId::all_for(meta.fingers) {
            let names: Vec<String> = maps.iter().map(|m| m.to_string()).collect();
            return Err(bad(format!(
                "inconsistent metadata: K = {} fingers, but the file holds {}",
                meta.fingers,
                names.join(", ")
            )));
        }
        check_ranges(&meta, &entries).map_err(|m| bad(format!("inconsistent metadata: {m}")))?;
        if verify {
            for e in &entries {
                let bytes = &b[e.offset as usize..(e.offset + e.word_count * 4) as usize];
                if crc32fast::hash(bytes) != e.crc {
                    return Err(bad(format!("map {} is corrupted (checksum mismatch)", e.id)));
                }
            }
        }
        let binomials = Binomials::new(meta.n);
        Ok(MapFile { path: path.to_path_buf(), mmap, meta, entries, binomials })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The metadata.
    pub fn meta(&self) -> &Meta {
        &self.meta
    }

    /// The rank table of the file's N, shared by its views.
    pub fn binomials(&self) -> &Binomials {
        &self.binomials
    }

    /// The map table.
    pub fn entries(&self) -> &[MapEntry] {
        &self.entries
    }

    /// Which shard a part file holds (`generate --shard`); `None` for a whole file.
    pub fn part(&self) -> Option<&super::Part> {
        self.meta.shard.as_ref()
    }

    /// Refuse a part file where `what` needs every bit of the maps.
    pub fn whole(&self, what: &str) -> Result<()> {
        match self.part() {
            None => Ok(()),
            Some(p) => Err(Error::Format {
                path: self.path.clone(),
                msg: format!(
                    "is shard {} of {} of a map file, not a whole one; {what} needs the whole file (join the parts \
                     with `gaitmap merge`)",
                    p.index, p.count
                ),
            }),
        }
    }

    /// A zero-copy view of one map, or a clear error if the file lacks it.
    pub fn map(&self, id: MapId) -> Result<MapView<'_>> {
        let entry = *self.entries.iter().find(|e| e.id == id).ok_or_else(|| {
            let have: Vec<String> = self.entries.iter().map(|e| e.id.to_string()).collect();
            Error::param("--map", format!("{id} is not in {} (it has {})", self.path.display(), have.join(", ")))
        })?;
        let bytes = &self.mmap[entry.offset as usize..(entry.offset + entry.word_count * 4) as usize];
        // Offsets are 64-byte aligned within a page-aligned mapping, so the cast cannot fail.
        let words: &[u32] = bytemuck::cast_slice(bytes);
        Ok(MapView { entry, words, binomials: &self.binomials })
    }
}

/// A whole file holds every word of every map; a part, any range (its shard in range).
fn check_ranges(meta: &Meta, entries: &[MapEntry]) -> std::result::Result<(), String> {
    match &meta.shard {
        None => match entries.iter().find(|e| e.first_word != 0 || e.word_count != e.bit_count.div_ceil(32)) {
            Some(e) => Err(format!("a whole file holding only words {}.. of {}", e.first_word, e.id)),
            None => Ok(()),
        },
        Some(p) if !crate::shard::ShardSpec { index: p.index, count: p.count }.is_valid() => {
            Err(format!("shard {} of {}", p.index, p.count))
        }
        Some(_) => Ok(()),
    }
}

/// The stored contacts, parameters, o and L must be what gaitmap writes: inside the input
/// domain, of one dimension, with L (and the planar o) those of the contacts (readers use them
/// as stored).
fn check_frame(meta: &Meta) -> std::result::Result<(), String> {
    use crate::model::{domain, Physics};
    use crate::store::Columns;
    let (o, l) = match (&meta.contacts, &meta.params, meta.origin.as_slice()) {
        (Columns::Plane(c), Physics::Plane(params), &[x, y]) => {
            let (o, l) = domain::frame(&c.to_set())?;
            params.validate().map_err(|e| e.to_string())?;
            domain::check_params(params, l).map_err(|e| e.to_string())?;
            ((crate::model::Vec2::new(x, y) - o).norm(), l)
        }
        (Columns::Space(c), Physics::Space(params), &[x, y, z]) => {
            let (_, l, size) =
                c.to_set().frame(Some(crate::model::solid::Vec3::new(x, y, z))).map_err(|e| e.to_string())?;
            params.validate(size, l).map_err(|e| e.to_string())?;
            (0.0, l)
        }
        _ => return Err("the contacts, parameters and origin are of different dimensions".into()),
    };
    if !(o <= 1e-9 * l && (meta.torque_scale - l).abs() <= 1e-9 * l) {
        return Err(format!("stored o = {:?}, L = {} do not match the contacts' own", meta.origin, meta.torque_scale));
    }
    Ok(())
}

/// The embedded contacts must be what a contact file may hold (unit normals, reachable 0 or 1,
/// no point twice, planar arc lengths increasing) and match the stored hash.
pub(crate) fn check_contacts(meta: &Meta) -> std::result::Result<(), String> {
    use crate::store::Columns;
    let unit = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() <= 1e-6;
    let object = meta.contacts.to_object();
    let (reachable, points): (&[u8], Vec<[u64; 3]>) = match &meta.contacts {
        Columns::Plane(c) => {
            if let Some(i) = (0..c.len()).find(|&i| !unit(&[c.nx[i], c.ny[i]])) {
                return Err(format!("contact {i} has a normal of length other than 1"));
            }
            if let Some(i) =
                (1..c.len()).find(|&i| c.s[i].partial_cmp(&c.s[i - 1]) != Some(std::cmp::Ordering::Greater))
            {
                return Err(format!("contact {i}'s arc length does not increase"));
            }
            (&c.reachable, (0..c.len()).map(|i| [c.x[i].to_bits(), c.y[i].to_bits(), 0]).collect())
        }
        Columns::Space(c) => {
            if let Some(i) = (0..c.x.len()).find(|&i| !unit(&[c.nx[i], c.ny[i], c.nz[i]])) {
                return Err(format!("contact {i} has a normal of length other than 1"));
            }
            (&c.reachable, (0..c.x.len()).map(|i| [c.x[i], c.y[i], c.z[i]].map(f64::to_bits)).collect())
        }
    };
    if let Some(i) = reachable.iter().position(|&r| r > 1) {
        return Err(format!("contact {i} has reachable = {} (0 or 1)", reachable[i]));
    }
    let mut seen = std::collections::HashSet::with_capacity(points.len());
    if let Some(i) = points.iter().position(|p| !seen.insert(*p)) {
        return Err(format!("contact {i} repeats an earlier one"));
    }
    let hash = format!("{:016x}", object.hash());
    if meta.contacts_hash != hash {
        return Err(format!("the contacts hash to {hash}, not to the stored {}", meta.contacts_hash));
    }
    Ok(())
}

/// Check the magic, the section offsets and the header checksum — the checksum before the
/// version, so that a flipped version byte reads as corruption, not as a newer format.
fn read_header(b: &[u8], len: u64) -> std::result::Result<Header, String> {
    if &b[..8] != MAGIC {
        return Err("not a gaitmap map file (wrong magic bytes)".into());
    }
    let version = u32_at(b, 8);
    let count = u32_at(b, 12) as usize;
    let (meta_off, meta_len, table_off, file_len) = (u64_at(b, 16), u64_at(b, 24), u64_at(b, 32), u64_at(b, 40));
    let table_end = (count as u64).checked_mul(ENTRY_LEN as u64).and_then(|t| t.checked_add(table_off));
    let structural = meta_off == HEADER_LEN as u64
        && meta_off.checked_add(meta_len).is_some_and(|e| e <= table_off)
        && table_end.is_some_and(|e| e <= file_len && e <= len)
        && count <= 2 * MAX_K;
    let crc_ok = structural && {
        let mut prefix = b[..table_end.expect("checked") as usize].to_vec();
        prefix[48..52].fill(0);
        crc32fast::hash(&prefix) == u32_at(b, 48)
    };
    if version > FORMAT_VERSION && !crc_ok {
        return Err(format!(
            "corrupted header, or a format newer than this gaitmap reads (version field {version}, this \
             gaitmap reads {FORMAT_VERSION})"
        ));
    }
    if version > FORMAT_VERSION {
        return Err(format!(
            "format version {version} is newer than this gaitmap reads ({FORMAT_VERSION}); upgrade gaitmap"
        ));
    }
    if len < file_len {
        return Err(format!("truncated: {len} bytes, the header says {file_len}"));
    }
    if len > file_len {
        return Err(format!("{} unexpected bytes after the end of the maps", len - file_len));
    }
    if !structural {
        return Err("corrupted header (section offsets out of range)".into());
    }
    if !crc_ok {
        return Err("header checksum mismatch: the header, metadata or map table is corrupted".into());
    }
    if version == 0 {
        return Err("format version 0 is invalid (corrupted header)".into());
    }
    Ok(Header {
        count,
        meta: meta_off as usize..(meta_off + meta_len) as usize,
        table_off,
        table_end: table_end.expect("checked") as usize,
        file_len,
    })
}

/// Decode and check the map table against the file and N, and the zero padding around maps.
fn read_table(b: &[u8], h: &Header, n: usize) -> std::result::Result<Vec<MapEntry>, String> {
    let mut entries = Vec::with_capacity(h.count);
    let mut expect_off = h.table_end as u64;
    for i in 0..h.count {
        let e = &b[h.table_off as usize + i * ENTRY_LEN..][..ENTRY_LEN];
        let kind = match e[0] {
            b'M' => MapKind::Equilibrium,
            b'D' => MapKind::Regrasp,
            _ => return Err(format!("map table entry {i}: unknown kind byte {}", e[0])),
        };
        let id = MapId { kind, k: e[1] as usize };
        let entry = MapEntry {
            id,
            bit_count: u64_at(e, 8),
            first_word: u64_at(e, 16),
            word_count: u64_at(e, 24),
            offset: u64_at(e, 32),
            crc: u32_at(e, 40),
        };
        let total_words = id.word_count(n);
        let end = entry.word_count.checked_mul(4).and_then(|l| l.checked_add(entry.offset));
        let ok = (1..=MAX_K).contains(&id.k)
            && Some(entry.bit_count) == id.bit_count(n)
            && total_words.is_some_and(|t| entry.first_word.checked_add(entry.word_count).is_some_and(|e| e <= t))
            && entry.offset.is_multiple_of(super::ALIGN)
            && entry.offset >= expect_off
            && end.is_some_and(|e| e <= h.file_len);
        if !ok {
            return Err(format!("map table entry {i} ({id}) is inconsistent with the file"));
        }
        if b[expect_off as usize..entry.offset as usize].iter().any(|&x| x != 0) {
            return Err(format!("corrupted padding before map {id}"));
        }
        expect_off = end.expect("checked");
        entries.push(entry);
    }
    if b[expect_off as usize..].iter().any(|&x| x != 0) {
        return Err("corrupted padding after the last map".into());
    }
    Ok(entries)
}

/// One map's words, straight from the mapping.
#[derive(Clone, Copy)]
pub struct MapView<'a> {
    /// The table entry.
    pub entry: MapEntry,
    /// The words held (the entry's word range).
    pub words: &'a [u32],
    binomials: &'a Binomials,
}

impl MapView<'_> {
    /// Bit `b` of the whole map, `None` outside the range this file holds.
    #[inline]
    pub fn bit(&self, b: u64) -> Option<bool> {
        let w = (b / 32).checked_sub(self.entry.first_word)?;
        let word = *self.words.get(w as usize)?;
        Some(word >> (b % 32) & 1 == 1)
    }

    /// Membership of an ascending M_k tuple — one O(k) rank lookup.
    pub fn contains(&self, tuple: &[u32]) -> Option<bool> {
        self.bit(self.binomials.rank(tuple))
    }

    /// Membership of (R, ρ) in D_k, R ascending.
    pub fn contains_regrasp(&self, rest: &[u32], removed: u32) -> Option<bool> {
        self.bit(self.binomials.regrasp_bit(rest, removed))
    }

    /// Word `i` of the view with the padding bits past the map's end cleared (they are zero in
    /// a valid file; only a file opened without verification can have them set).
    fn word(&self, i: usize) -> u32 {
        let w = self.words[i];
        let first = (self.entry.first_word + i as u64) * 32;
        match self.entry.bit_count.saturating_sub(first) {
            0 => 0,
            left if left < 32 => w & ((1u32 << left) - 1),
            _ => w,
        }
    }

    /// Number of members held.
    pub fn count(&self) -> u64 {
        (0..self.words.len()).map(|i| self.word(i).count_ones() as u64).sum()
    }

    /// Every member held, in bit order — D maps as (R, ρ). Bits that no valid map sets
    /// (ρ ∈ R, padding) are skipped, so a corrupted file opened without verification never
    /// lists an impossible tuple.
    pub fn members(&self) -> impl Iterator<Item = Vec<u32>> + '_ {
        let id = self.entry.id;
        (0..self.words.len()).flat_map(move |wi| {
            let base = (self.entry.first_word + wi as u64) * 32;
            crate::index::ones(self.word(wi)).filter_map(move |b| {
                let mut t = vec![0; id.k];
                self.binomials.tuple_of(id, base + b as u64, &mut t);
                let possible = id.kind == MapKind::Equilibrium || !t[..id.k - 1].contains(&t[id.k - 1]);
                possible.then_some(t)
            })
        })
    }
}
