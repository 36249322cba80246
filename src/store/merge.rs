//! `gaitmap merge`: part files of one request ([`crate::shard`]) joined into the file an
//! unsharded `generate` writes, byte for byte. The parts may come in any order; parts of
//! other requests, versions or shard counts, a shard given twice, and gaps or overlaps
//! between the parts' word ranges are refused, naming the files and ranges. Words stream
//! through a small buffer, checked against each part's checksums on the way, so no map is ever
//! held in memory and a damaged part never reaches the merged file.

use super::{MapFile, MapWriter, Meta, Output};
use crate::index::MapId;
use crate::{Error, Result};
use std::io::{Read, Seek, SeekFrom};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Words copied per read.
const CHUNK_WORDS: usize = 1 << 18;

/// Merge `parts` into `dest`; `progress` gets the words written and the words in all.
/// Returns each map's member count.
pub fn merge(
    parts: &[PathBuf],
    dest: &Output,
    progress: &dyn Fn(u64, u64),
    interrupt: &AtomicBool,
) -> Result<Vec<(MapId, u64)>> {
    let files = parts.iter().map(|p| open_part(p)).collect::<Result<Vec<_>>>()?;
    let first = files.first().ok_or_else(|| Error::param("PARTS", "give the part files to merge"))?;
    check_same_request(&files)?;
    let meta = whole(first);
    let maps: Vec<(MapId, Range<u64>)> = first.entries().iter().map(|e| (e.id, 0..e.bit_count.div_ceil(32))).collect();
    let sources = check_coverage(&files, &maps)?;
    let total: u64 = maps.iter().map(|(_, w)| w.end).sum();
    let mut writer = MapWriter::create(dest, &meta, &maps)?;
    let mut buf = vec![0u32; CHUNK_WORDS];
    let mut done = 0;
    for (m, pieces) in sources.iter().enumerate() {
        for &p in pieces {
            let (file, entry) = (&files[p], files[p].entries()[m]);
            let io = |e| Error::io(file.path(), e);
            let mut f = reopen(file)?;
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
                    path: file.path().to_path_buf(),
                    msg: format!("map {} is corrupted (checksum mismatch); nothing was merged", entry.id),
                });
            }
        }
    }
    let counts = writer.members().collect();
    writer.finish()?;
    Ok(counts)
}

/// Open a part, checking its header and metadata (its words are checked as they are copied).
fn open_part(path: &Path) -> Result<MapFile> {
    let file = MapFile::open(path, false)?;
    let bad = |msg: String| Error::Format { path: path.to_path_buf(), msg };
    let Some(part) = file.part() else {
        return Err(bad("is a whole map file, not a part (`generate --shard I/N` writes parts)".into()));
    };
    if part.request != file.meta().request_hash() {
        return Err(bad(format!(
            "its metadata does not match the request hash it records ({}); the part was altered",
            part.request
        )));
    }
    Ok(file)
}

/// The whole file's metadata of a part.
fn whole(part: &MapFile) -> Meta {
    Meta { shard: None, ..part.meta().clone() }
}

/// The part's file opened again to stream its words (the words are checked against the
/// validated table's checksums as they go), refusing anything swapped in that is not a regular
/// file.
fn reopen(part: &MapFile) -> Result<std::fs::File> {
    let path = part.path();
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(rustix::fs::OFlags::NONBLOCK.bits() as i32);
    }
    let file = options.open(path).map_err(|e| Error::io(path, e))?;
    if !file.metadata().map_err(|e| Error::io(path, e))?.is_file() {
        return Err(Error::Format { path: path.to_path_buf(), msg: "is no longer a regular file".into() });
    }
    Ok(file)
}

/// All parts of one request, one version and one shard count, each shard at most once.
fn check_same_request(files: &[MapFile]) -> Result<()> {
    let first = &files[0];
    let p0 = first.part().expect("checked by open_part");
    let mut seen: Vec<Option<&Path>> = vec![None; p0.count];
    for file in files {
        let p = file.part().expect("checked by open_part");
        let differ = |what: String| Error::Format {
            path: file.path().to_path_buf(),
            msg: format!("{what} than {}; merge only the parts of one `generate --shard` run", first.path().display()),
        };
        if file.meta().tool_version != first.meta().tool_version {
            return Err(differ(format!("was written by gaitmap {}, another version", file.meta().tool_version)));
        }
        if p.count != p0.count {
            return Err(differ(format!("is shard {} of {}, another shard count", p.index, p.count)));
        }
        // The metadata themselves, not only their hashes: a crafted collision must not merge.
        if p.request != p0.request || whole(file) != whole(first) {
            return Err(differ("has other contacts or parameters".into()));
        }
        if let Some(other) = seen[p.index].replace(file.path()) {
            return Err(Error::Format {
                path: file.path().to_path_buf(),
                msg: format!("is shard {} of {}, and so is {}; give each part once", p.index, p.count, other.display()),
            });
        }
    }
    Ok(())
}

/// For each map, the parts that hold its words, in word order; refuses gaps and overlaps.
fn check_coverage(files: &[MapFile], maps: &[(MapId, Range<u64>)]) -> Result<Vec<Vec<usize>>> {
    let mut problems = Vec::new();
    let mut sources = Vec::new();
    for (m, (id, whole)) in maps.iter().enumerate() {
        let mut pieces: Vec<usize> = (0..files.len()).filter(|&p| files[p].entries()[m].word_count > 0).collect();
        pieces.sort_by_key(|&p| files[p].entries()[m].first_word);
        let mut next = whole.start;
        let mut last: Option<usize> = None;
        for &p in &pieces {
            let e = files[p].entries()[m];
            if e.first_word > next {
                problems.push(format!("{id} words {next}..{} are in no part", e.first_word));
            } else if e.first_word < next {
                let other = files[last.expect("a part before")].path().display();
                problems.push(format!(
                    "{} and {other} both hold {id} words {}..{}",
                    files[p].path().display(),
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
        sources.push(pieces);
    }
    if problems.is_empty() {
        return Ok(sources);
    }
    let count = files[0].part().expect("a part").count;
    let mut have = vec![false; count];
    for f in files {
        have[f.part().expect("a part").index] = true;
    }
    let missing: Vec<String> = (0..count).filter(|&i| !have[i]).map(|i| i.to_string()).collect();
    let lead = if missing.is_empty() {
        format!("the {} parts do not fit together", files.len())
    } else {
        format!("missing shard{} {} of {count}", if missing.len() == 1 { "" } else { "s" }, missing.join(", "))
    };
    Err(Error::param("PARTS", format!("{lead}: {}", problems.join("; "))))
}
