//! `gaitmap merge`: part files of one request ([`crate::shard`]) joined into the file an
//! unsharded `generate` writes, byte for byte. The parts may come in any order. Refused, naming
//! the files and ranges: parts of other requests, versions or shard counts; a shard given
//! twice or missing; gaps or overlaps between the parts' word ranges. Each part is opened,
//! checked and closed in turn, keeping only its table, so memory does not grow with the
//! contacts times the parts; words then stream through a small buffer, checked against each
//! part's checksums on the way, so no map is ever held in memory and a damaged part never
//! reaches the merged file.

use super::{MapEntry, MapFile, MapWriter, Meta, Output, Part};
use crate::index::MapId;
use crate::{Error, Result};
use std::io::{Read, Seek, SeekFrom};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Words copied per read.
const CHUNK_WORDS: usize = 1 << 18;

/// What merging keeps of a part once it is checked.
struct Piece {
    path: PathBuf,
    part: Part,
    entries: Vec<MapEntry>,
}

/// Merge `parts` into `dest`; `progress` gets the words written and the words in all.
/// Returns each map's member count.
pub fn merge(
    parts: &[PathBuf],
    dest: &Output,
    progress: &dyn Fn(u64, u64),
    interrupt: &AtomicBool,
) -> Result<Vec<(MapId, u64)>> {
    let (first, rest) = parts.split_first().ok_or_else(|| Error::param("PARTS", "give the part files to merge"))?;
    let (piece, meta) = open_part(first)?;
    let mut seen: Vec<Option<usize>> = vec![None; piece.part.count];
    let mut pieces = Vec::with_capacity(parts.len());
    for path in rest {
        if interrupt.load(Ordering::Relaxed) {
            return Err(Error::Interrupted);
        }
        let (other, other_meta) = open_part(path)?;
        check_same_request(&piece, &meta, &other, &other_meta)?;
        pieces.push(other);
    }
    pieces.insert(0, piece);
    for (i, p) in pieces.iter().enumerate() {
        if let Some(before) = seen[p.part.index].replace(i) {
            return Err(Error::Format {
                path: p.path.clone(),
                msg: format!(
                    "is shard {} of {}, and so is {}; give each part once",
                    p.part.index,
                    p.part.count,
                    pieces[before].path.display()
                ),
            });
        }
    }
    let maps: Vec<(MapId, Range<u64>)> =
        pieces[0].entries.iter().map(|e| (e.id, 0..e.bit_count.div_ceil(32))).collect();
    let sources = check_coverage(&pieces, &maps, &seen)?;
    let total: u64 = maps.iter().map(|(_, w)| w.end).sum();
    let mut writer = MapWriter::create(dest, &Meta { shard: None, ..meta }, &maps)?;
    let mut buf = vec![0u32; CHUNK_WORDS];
    let mut done = 0;
    for (m, from) in sources.iter().enumerate() {
        for &p in from {
            let (path, entry) = (&pieces[p].path, pieces[p].entries[m]);
            let io = |e| Error::io(path, e);
            let mut f = reopen(path)?;
            f.seek(SeekFrom::Start(entry.offset)).map_err(io)?;
            let mut hasher = crc32fast::Hasher::new();
            let mut left = entry.word_count;
            while left > 0 {
                if interrupt.load(Ordering::Relaxed) {
                    return Err(Error::Interrupted);
                }
                let take = left.min(CHUNK_WORDS as u64) as usize;
                let bytes: &mut [u8] = bytemuck::cast_slice_mut(&mut buf[..take]);
                f.read_exact(bytes).map_err(io)?;
                hasher.update(bytes);
                writer.write_words(&buf[..take])?;
                left -= take as u64;
                done += take as u64;
                progress(done, total);
            }
            if hasher.finalize() != entry.crc {
                return Err(Error::Format {
                    path: path.clone(),
                    msg: format!("map {} is corrupted (checksum mismatch); nothing was merged", entry.id),
                });
            }
        }
    }
    let counts = writer.members().collect();
    writer.finish()?;
    Ok(counts)
}

/// Open a part, check its header and metadata (its words are checked as they are copied), and
/// keep its table and the whole file's metadata; the mapping is closed again.
fn open_part(path: &Path) -> Result<(Piece, Meta)> {
    let file = MapFile::open(path, false)?;
    let bad = |msg: String| Error::Format { path: path.to_path_buf(), msg };
    let Some(part) = file.part().cloned() else {
        return Err(bad("is a whole map file, not a part (`generate --shard I/N` writes parts)".into()));
    };
    let meta = Meta { shard: None, ..file.meta().clone() };
    if part.request != meta.request_hash() {
        return Err(bad(format!(
            "its metadata does not match the request hash it records ({}); the part was altered",
            part.request
        )));
    }
    Ok((Piece { path: path.to_path_buf(), part, entries: file.entries().to_vec() }, meta))
}

/// The file of a part opened again to stream its words (the words are checked against the
/// validated table's checksums as they go), refusing anything swapped in that is not a regular
/// file.
fn reopen(path: &Path) -> Result<std::fs::File> {
    super::output::open_regular(path, std::fs::OpenOptions::new().read(true), true)
        .map_err(|e| Error::io(path, e))?
        .ok_or_else(|| Error::Format { path: path.to_path_buf(), msg: "is no longer a regular file".into() })
}

/// A part of one request, one version and one shard count with the first: compared by their
/// metadata themselves, not only by their hashes, so that a crafted collision cannot merge.
fn check_same_request(first: &Piece, meta: &Meta, other: &Piece, other_meta: &Meta) -> Result<()> {
    let differ = |what: String| Error::Format {
        path: other.path.clone(),
        msg: format!("{what} than {}; merge only the parts of one `generate --shard` run", first.path.display()),
    };
    // Said first: the version is part of the request too.
    if other_meta.tool_version != meta.tool_version {
        return Err(differ(format!("was written by gaitmap {}, another version", other_meta.tool_version)));
    }
    if other.part.count != first.part.count {
        return Err(differ(format!("is shard {} of {}, another shard count", other.part.index, other.part.count)));
    }
    if other.part.request != first.part.request || other_meta != meta {
        return Err(differ(format!("has {}", difference(meta, other_meta))));
    }
    Ok(())
}

/// Which part of two metadata blocks differs, for the message.
fn difference(a: &Meta, b: &Meta) -> String {
    let (a, b) = (serde_json::to_value(a).expect("serialises"), serde_json::to_value(b).expect("serialises"));
    let keys = a.as_object().into_iter().flat_map(|o| o.keys());
    match keys.into_iter().find(|k| a.get(k.as_str()) != b.get(k.as_str())).map(String::as_str) {
        Some("shape") => format!("another shape spec ({} against {})", b["shape"], a["shape"]),
        Some("contacts" | "contacts_hash" | "n" | "origin" | "torque_scale") => "other contacts".into(),
        Some("params") => format!("other parameters ({} against {})", b["params"], a["params"]),
        Some("fingers") => format!("another finger count ({} against {})", b["fingers"], a["fingers"]),
        _ => "other contacts or parameters".into(),
    }
}

/// For each map, the parts that hold its words, in word order; refuses missing shards, gaps
/// and overlaps.
fn check_coverage(pieces: &[Piece], maps: &[(MapId, Range<u64>)], seen: &[Option<usize>]) -> Result<Vec<Vec<usize>>> {
    let mut problems = Vec::new();
    let mut sources = Vec::new();
    for (m, (id, whole)) in maps.iter().enumerate() {
        let mut from: Vec<usize> = (0..pieces.len()).filter(|&p| pieces[p].entries[m].word_count > 0).collect();
        from.sort_by_key(|&p| pieces[p].entries[m].first_word);
        let mut next = whole.start;
        let mut last: Option<usize> = None;
        for &p in &from {
            let e = pieces[p].entries[m];
            if e.first_word > next {
                problems.push(format!("{id} words {next}..{} are in no part", e.first_word));
            } else if e.first_word < next {
                let other = pieces[last.expect("a part before")].path.display();
                problems.push(format!(
                    "{} and {other} both hold {id} words {}..{}",
                    pieces[p].path.display(),
                    e.first_word,
                    next.min(e.first_word + e.word_count)
                ));
            }
            next = next.max(e.first_word + e.word_count);
            last = Some(p);
        }
        if next < whole.end {
            problems.push(format!("{id} words {next}..{} are in no part", whole.end));
        }
        sources.push(from);
    }
    // Every shard must be there, even one whose ranges are empty: a set with a part missing is
    // not the set `generate --shard` made, whatever it happens to cover.
    let missing: Vec<String> = (0..seen.len()).filter(|&i| seen[i].is_none()).map(|i| i.to_string()).collect();
    if problems.is_empty() && missing.is_empty() {
        return Ok(sources);
    }
    let count = seen.len();
    let shown = if missing.len() > 20 {
        format!("{} … ({} in all)", missing[..20].join(", "), missing.len())
    } else {
        missing.join(", ")
    };
    let lead = if missing.is_empty() {
        format!("the {} parts do not fit together", pieces.len())
    } else {
        format!("missing shard{} {shown} of {count}", if missing.len() == 1 { "" } else { "s" })
    };
    let more = problems.len().saturating_sub(10);
    problems.truncate(10);
    if more > 0 {
        problems.push(format!("{more} more"));
    }
    let detail = if problems.is_empty() { String::new() } else { format!(": {}", problems.join("; ")) };
    Err(Error::param("PARTS", format!("{lead}{detail}")))
}
