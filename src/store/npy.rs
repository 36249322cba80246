//! Export for Python users: one `.npy` of `uint32` words per map plus `meta.json`.
//!
//! ```python
//! import json, numpy as np
//! meta = json.load(open("out/meta.json"))
//! words = np.load("out/M3.npy", mmap_mode="r")          # little-endian uint32 words
//! bits = np.unpackbits(words.view(np.uint8), bitorder="little")[: meta["maps"]["M3"]["bit_count"]]
//! ```

use super::{MapFile, OutputDir};
use crate::{Error, Result};
use npyz::WriterBuilder;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// Write every map of `file` into the new folder `dir` (replacing an existing folder only
/// with `force`), atomically: the folder appears complete or not at all. Returns the files
/// written.
/// Setting `interrupt` stops between chunks of words and removes the partial folder.
pub fn export(file: &MapFile, dir: &Path, force: bool, interrupt: &AtomicBool) -> Result<Vec<std::path::PathBuf>> {
    file.whole("export")?;
    let checked = OutputDir::new(dir, &[file.path()], force, |name| name == "meta.json" || name.ends_with(".npy"))?;
    let out = checked.begin()?;
    let bytes = file.entries().iter().map(|e| e.word_count * 4 + 4096).sum();
    out.ensure_space(bytes)?;
    let mut written = Vec::new();
    let mut maps = serde_json::Map::new();
    for entry in file.entries() {
        let view = file.map(entry.id)?;
        let name = format!("{}.npy", entry.id);
        let (path, shown) = (out.file(&name), out.final_path(&name));
        let io = |e| Error::io(&shown, e);
        {
            let f = std::fs::File::create(&path).map_err(io)?;
            let mut w = std::io::BufWriter::new(f);
            let mut npy = npyz::WriteOptions::new()
                .default_dtype()
                .shape(&[view.words.len() as u64])
                .writer(&mut w)
                .begin_nd()
                .map_err(io)?;
            for chunk in view.words.chunks(1 << 20) {
                if interrupt.load(Ordering::Relaxed) {
                    return Err(Error::Interrupted);
                }
                npy.extend(chunk.iter().copied()).map_err(io)?;
            }
            npy.finish().map_err(io)?;
            w.flush().map_err(io)?;
            w.get_ref().sync_all().map_err(io)?;
        }
        maps.insert(
            entry.id.to_string(),
            serde_json::json!({
                "file": format!("{}.npy", entry.id),
                "k": entry.id.k,
                "bit_count": entry.bit_count,
                "first_word": entry.first_word,
                "members": view.count(),
                "bit_index": match entry.id.kind {
                    crate::index::MapKind::Equilibrium => "colex rank of the ascending tuple: sum_j C(i_j, j), j = 1..k",
                    crate::index::MapKind::Regrasp => "rank_{k-1}(R) * n + removed",
                },
            }),
        );
        written.push(shown);
    }
    let sidecar = serde_json::json!({
        "format": "gaitmap npy export 1: bit b of a map is bit b % 32 of word b / 32 (little-endian uint32)",
        "meta": file.meta(),
        "maps": maps,
    });
    let text = serde_json::to_string_pretty(&sidecar).expect("serialises");
    let path = out.file("meta.json");
    std::fs::write(&path, text).map_err(|e| Error::io(out.final_path("meta.json"), e))?;
    written.push(out.final_path("meta.json"));
    out.publish()?;
    Ok(written)
}
