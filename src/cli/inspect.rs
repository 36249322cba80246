//! `gaitmap stats`, `list` and `export`: reading map files.

use gaitmap::index::MapId;
use gaitmap::model::domain::show;
use gaitmap::model::Physics;
use gaitmap::store::{npy, MapFile, STDOUT};
use gaitmap::{Error, Result};
use std::io::Write;
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct StatsArgs {
    /// Map file.
    file: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    json: bool,
    /// Skip the map checksums (the header is always checked).
    #[arg(long)]
    no_verify: bool,
}

pub(crate) fn stats(a: StatsArgs) -> Result<()> {
    super::check_stdout(&[&a.file])?;
    let file = MapFile::open(&a.file, !a.no_verify)?;
    let meta = file.meta();
    let mut counts = serde_json::Map::new();
    for e in file.entries() {
        counts.insert(e.id.to_string(), file.map(e.id)?.count().into());
    }
    let text = if a.json {
        let mut out = serde_json::json!({
            "n": meta.n, "fingers": meta.fingers, "counts": counts, "params": meta.params, "origin": meta.origin,
        });
        if let Some(p) = file.part() {
            let words: serde_json::Map<String, serde_json::Value> = file
                .entries()
                .iter()
                .map(|e| (e.id.to_string(), serde_json::json!([e.first_word, e.first_word + e.word_count])))
                .collect();
            out["shard"] =
                serde_json::json!({ "index": p.index, "count": p.count, "request": p.request, "words": words });
        }
        format!("{out}\n")
    } else {
        let p = &meta.params;
        let list = |v: &[f64]| format!("[{}]", v.iter().map(|&x| show(x)).collect::<Vec<_>>().join(", "));
        let (wext, extra) = match p {
            Physics::Plane(q) => (list(&q.wext), String::new()),
            Physics::Space(q) => {
                let soft = if q.torsion > 0.0 { format!(", torsion γ = {}", show(q.torsion)) } else { String::new() };
                let o = list(&meta.origin);
                (list(&q.wext), format!(", m = {} pyramid edges{soft}, torque about o = {o}, solid", q.edges))
            }
        };
        let model = match p {
            Physics::Plane(q) => q.adhesion_model,
            Physics::Space(q) => q.adhesion_model,
        };
        let mut text = format!(
            "{}: N = {}, K = {} fingers, µ = {}, f_po = {} ({model:?}), w_ext = {wext}, r = {}{extra}\n",
            a.file.display(),
            meta.n,
            meta.fingers,
            show(p.mu()),
            show(p.pull_off()),
            show(p.radius())
        );
        if let Some(p) = file.part() {
            text += &format!(
                "  a part: shard {} of {} (request {}); members counted in the words it holds\n",
                p.index, p.count, p.request
            );
        }
        for e in file.entries() {
            let c = file.map(e.id)?.count();
            let end = e.first_word + e.word_count;
            let (bits, held) = match file.part() {
                None => (e.bit_count, String::new()),
                Some(_) => (
                    (end * 32).min(e.bit_count).saturating_sub(e.first_word * 32),
                    format!("  (words {}..{end} of {})", e.first_word, e.bit_count.div_ceil(32)),
                ),
            };
            text += &format!(
                "  {:<3} {:>14} of {:>16} ({:.4}%){held}\n",
                e.id.to_string(),
                c,
                bits,
                100.0 * c as f64 / bits.max(1) as f64
            );
        }
        text
    };
    super::print(&text)
}

#[derive(clap::Args)]
pub(crate) struct ListArgs {
    /// Map file.
    file: PathBuf,
    /// Which map (M1..M4, D2..D4).
    #[arg(long)]
    map: String,
    /// Skip the map checksums.
    #[arg(long)]
    no_verify: bool,
}

pub(crate) fn list(a: ListArgs) -> Result<()> {
    super::check_stdout(&[&a.file])?;
    let id: MapId = a.map.parse()?;
    let file = MapFile::open(&a.file, !a.no_verify)?;
    file.whole("list")?;
    let view = file.map(id)?;
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::with_capacity(1 << 16, stdout.lock());
    let io = |e| Error::io(STDOUT, e);
    for t in view.members() {
        let line: Vec<String> = t.iter().map(u32::to_string).collect();
        writeln!(out, "{}", line.join(" ")).map_err(io)?;
    }
    out.flush().map_err(io)
}

#[derive(clap::Args)]
pub(crate) struct ExportArgs {
    /// Map file.
    file: PathBuf,
    /// Folder for one .npy per map and meta.json.
    #[arg(long)]
    npy: PathBuf,
    /// Skip the map checksums.
    #[arg(long)]
    no_verify: bool,
}

pub(crate) fn export(a: ExportArgs) -> Result<()> {
    super::folder(&a.npy)?;
    let file = MapFile::open(&a.file, !a.no_verify)?;
    let written = super::with_cleanup(|| npy::export(&file, &a.npy, super::forced(), &super::INTERRUPTED))?;
    for p in written {
        note!("wrote {}", p.display());
    }
    Ok(())
}
