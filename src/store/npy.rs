//! Export for Python users: one `.npy` of `uint32` words per map plus `meta.json`.
//!
//! ```python
//! import json, numpy as np
//! meta = json.load(open("out/meta.json"))
//! words = np.load("out/M3.npy", mmap_mode="r")          # little-endian uint32 words
//! bits = np.unpackbits(words.view(np.uint8), bitorder="little")[: meta["maps"]["M3"]["bit_count"]]
//! ```

use super::MapFile;
use crate::{Error, Result};
use npyz::WriterBuilder;
use std::io::Write;
use std::path::Path;

/// Write every map of `file` into `dir` (created if missing); returns the files written.
pub fn export(file: &MapFile, dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut written = Vec::new();
    let mut maps = serde_json::Map::new();
    for entry in file.entries() {
        let view = file.map(entry.id)?;
        let path = dir.join(format!("{}.npy", entry.id));
        let tmp = super::temp_beside(&path)?;
        {
            let mut w = std::io::BufWriter::new(tmp.as_file());
            let mut npy = npyz::WriteOptions::new()
                .default_dtype()
                .shape(&[view.words.len() as u64])
                .writer(&mut w)
                .begin_nd()
                .map_err(|e| Error::io(&path, e))?;
            npy.extend(view.words.iter().copied()).map_err(|e| Error::io(&path, e))?;
            npy.finish().map_err(|e| Error::io(&path, e))?;
            w.flush().map_err(|e| Error::io(&path, e))?;
        }
        tmp.persist(&path).map_err(|e| Error::io(&path, e.error))?;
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
        written.push(path);
    }
    let sidecar = serde_json::json!({
        "format": "gaitmap npy export 1: bit b of a map is bit b % 32 of word b / 32 (little-endian uint32)",
        "meta": file.meta(),
        "maps": maps,
    });
    let path = dir.join("meta.json");
    let text = serde_json::to_string_pretty(&sidecar).expect("serialises");
    super::write_atomic(&path, text.as_bytes())?;
    written.push(path);
    Ok(written)
}
