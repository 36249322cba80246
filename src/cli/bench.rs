//! `gaitmap bench`: backends side by side on one input, in one process.
//!
//! Each backend fills tiles of each map in a spread-out order until the map is done or its
//! time budget is spent, so a slow reference is measured on a representative sample instead of
//! taking hours. Tiles that two backends both filled are compared (by hash): the table says
//! whether every shared tile was identical.

use super::generate::Input;
use gaitmap::backend;
use gaitmap::generate::drive;
use gaitmap::index::{MapId, TileIter};
use gaitmap::model::domain::show;
use gaitmap::model::ModelRef;
use gaitmap::{Error, Result};
use serde_json::json;
use std::collections::HashMap;
use std::ops::ControlFlow;
use std::time::Instant;

/// The first item that repeats an earlier one.
fn repeated<T: PartialEq>(items: &[T]) -> Option<&T> {
    items.iter().enumerate().find_map(|(i, x)| items[..i].contains(x).then_some(x))
}

/// Words per compared block. Blocks are aligned to the map, not to tiles, and only blocks a
/// tile holds whole are hashed: tile sizes differ between backends and need not be multiples
/// of anything (a solid's CPU tile is 2¹⁵ / m words).
const COMPARE_WORDS: u64 = 64;

#[derive(clap::Args)]
pub(crate) struct Args {
    #[command(flatten)]
    input: Input,
    /// Comma-separated backends; the reference, when listed, is the speed-up baseline.
    #[arg(long, default_value = "cpu,reference")]
    backends: String,
    /// GPU adapter to use (part of its name).
    #[arg(long)]
    adapter: Option<String>,
    /// Comma-separated maps to time (default: every map of --fingers except M1).
    #[arg(long)]
    maps: Option<String>,
    /// Time budget per backend and map, in seconds.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Print one JSON object instead of tables.
    #[arg(long)]
    json: bool,
}

/// Peak resident set size of this process in bytes (Linux), and a way to reset it.
fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    Some(line.split_whitespace().nth(1)?.parse::<u64>().ok()? * 1024)
}

fn reset_peak_rss() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}

struct Run {
    backend: String,
    bits: u64,
    seconds: f64,
    coverage: f64,
    peak_rss: Option<u64>,
    hashes: HashMap<u64, u64>,
    detail: Option<serde_json::Value>,
}

pub(crate) fn run(a: Args) -> Result<()> {
    super::check_stdout(&a.input.inputs())?;
    let (object, _) = a.input.object()?;
    let req = a.input.request_for(&object, None)?;
    let model = req.model()?;
    let n = object.len();
    let maps: Vec<MapId> = match &a.maps {
        Some(list) => list.split(',').map(|m| m.trim().parse()).collect::<Result<_>>()?,
        None => MapId::all_for(req.fingers).into_iter().filter(|m| *m != MapId::m(1)).collect(),
    };
    if let Some(m) = maps.iter().find(|m| m.k > req.fingers) {
        return Err(Error::param("--maps", format!("{m} needs --fingers {}", m.k)));
    }
    // The report is keyed by map: a repeat would run twice and show once.
    if let Some(m) = repeated(&maps) {
        return Err(Error::param("--maps", format!("{m} is named twice")));
    }
    let names: Vec<&str> = a.backends.split(',').map(str::trim).collect();
    if let Some(b) = repeated(&names) {
        return Err(Error::param("--backends", format!("{b} is named twice")));
    }
    gaitmap::model::domain::finite_positive("--seconds", a.seconds)?;
    // The backend's own error names generate's --backend.
    let select = |b: &&str| {
        backend::select_for(b, a.adapter.as_deref(), &object).map_err(|e| match e {
            Error::Param { name, msg } if name == "--backend" => Error::param("--backends", msg),
            e => e,
        })
    };
    let backends: Vec<Box<dyn backend::Backend>> = names.iter().map(select).collect::<Result<_>>()?;
    let mut report = serde_json::Map::new();
    let mut text = String::new();
    for id in &maps {
        let runs: Vec<Run> =
            backends.iter().map(|b| measure(b.as_ref(), model.view(), *id, a.seconds)).collect::<Result<_>>()?;
        let rows = rows(&runs);
        if !a.json {
            text += &format!(
                "{id}: {} tuples (N = {n}, µ = {}, f_po = {})\n",
                id.bit_count(n).expect("validated"),
                show(req.physics.mu()),
                show(req.physics.pull_off())
            );
            text += &table(&runs, &rows);
        }
        report.insert(id.to_string(), rows.into());
    }
    if a.json {
        let out = json!({"n": n, "fingers": req.fingers, "threads": rayon::current_num_threads(),
            "params": req.physics, "maps": report});
        text = format!("{out}\n");
    }
    super::print(&text)
}

/// Fill tiles of map `id` with `backend` in a spread-out order for at most `seconds`.
fn measure(backend: &dyn backend::Backend, model: ModelRef<'_>, id: MapId, seconds: f64) -> Result<Run> {
    let n = model.n();
    let (words, bit_count) = (id.word_count(n).expect("validated"), id.bit_count(n).expect("validated"));
    reset_peak_rss();
    let start = Instant::now();
    let filler = backend.prepare(model)?;
    let tiles: Vec<_> = TileIter::new(0..words, backend::tile_words(backend, filler.as_ref())).collect();
    let mut hashes = HashMap::new();
    let mut bits = 0;
    drive(filler.as_ref(), id, spread(tiles.len()).map(|i| tiles[i]), &super::INTERRUPTED, |t, buf| {
        bits += t.bits(bit_count).end - t.bits(bit_count).start;
        // Blocks [b·B, min((b + 1)·B, words)) that lie wholly in the tile, keyed by b.
        let end = t.first_word + buf.len() as u64;
        for b in t.first_word.div_ceil(COMPARE_WORDS)..words.div_ceil(COMPARE_WORDS) {
            let (from, to) = (b * COMPARE_WORDS, ((b + 1) * COMPARE_WORDS).min(words));
            if to > end {
                break;
            }
            let block = &buf[(from - t.first_word) as usize..(to - t.first_word) as usize];
            hashes.insert(b, xxhash_rust::xxh3::xxh3_64(bytemuck::cast_slice(block)));
        }
        let out_of_time = start.elapsed().as_secs_f64() > seconds;
        Ok(if out_of_time { ControlFlow::Break(()) } else { ControlFlow::Continue(()) })
    })?;
    Ok(Run {
        backend: backend.name().into(),
        bits,
        seconds: start.elapsed().as_secs_f64(),
        coverage: bits as f64 / bit_count as f64,
        peak_rss: peak_rss(),
        hashes,
        detail: filler.report(),
    })
}

/// One JSON row per run: rates, the speed-up over the reference, whether every block two runs
/// share hashed the same, and how many of its blocks another run shares (0: nothing compared).
fn rows(runs: &[Run]) -> Vec<serde_json::Value> {
    let base = runs.iter().find(|r| r.backend == "reference").map(|r| r.bits as f64 / r.seconds);
    let identical = |r: &Run| runs.iter().all(|o| o.hashes.iter().all(|(t, h)| r.hashes.get(t).is_none_or(|x| x == h)));
    let compared = |r: &Run| {
        let others = || runs.iter().filter(|o| !std::ptr::eq(*o, r));
        r.hashes.keys().filter(|b| others().any(|o| o.hashes.contains_key(b))).count()
    };
    runs.iter()
        .map(|r| {
            let rate = r.bits as f64 / r.seconds;
            json!({
                "backend": r.backend, "tuples": r.bits, "seconds": r.seconds, "tuples_per_s": rate,
                "coverage": r.coverage, "speedup_vs_reference": base.map(|b| rate / b),
                "peak_rss_mb": r.peak_rss.map(|p| p as f64 / 1048576.0), "identical_to_others": identical(r),
                "blocks_compared": compared(r), "detail": r.detail,
            })
        })
        .collect()
}

/// The human-readable table of one map's runs, with the GPU's time split and the number of
/// tuples each fast backend left to the reference.
fn table(runs: &[Run], rows: &[serde_json::Value]) -> String {
    let mut text = format!(
        "  {:<10} {:>14} {:>10} {:>9} {:>10} {:>9}\n",
        "backend", "tuples/s", "vs ref", "covered", "peak MB", "same"
    );
    for (r, row) in runs.iter().zip(rows) {
        let vs = row["speedup_vs_reference"].as_f64().map_or("-".into(), |v| format!("{v:.1}×"));
        let mb = r.peak_rss.map_or("-".into(), |p| format!("{:.0}", p as f64 / 1048576.0));
        let same = if row["identical_to_others"] == true { "yes" } else { "NO" };
        text += &format!(
            "  {:<10} {:>14.3e} {:>10} {:>8.1}% {:>10} {:>9}\n",
            r.backend,
            r.bits as f64 / r.seconds,
            vs,
            100.0 * r.coverage,
            mb,
            same
        );
    }
    for r in runs {
        let Some(d) = &r.detail else { continue };
        let f = |k: &str| d[k].as_f64().unwrap_or(0.0);
        // A solid's tests by what decided them (the CPU's own, or the GPU's unsure bits).
        let solid = |who: &str, c: &serde_json::Value| {
            format!(
                "  {who}: {} tests held by the adhesion witness, {} separated, {} certified inside by a simplex, {} by balanced \
                 forces, {} held by a pair, {} fitted as the reference fits them ({:.1}% without a fit)\n",
                c["witnessed"],
                c["separated"],
                c["inside"],
                c["balanced"],
                c["paired"],
                c["fitted"],
                100.0 * c["without_fit_fraction"].as_f64().unwrap_or(0.0)
            )
        };
        if d.get("fitted").is_some() {
            text += &solid(r.backend.as_str(), d);
            continue;
        }
        if d.get("adapter").is_none() {
            text += &format!("  {}: {} tuples left to the reference\n", r.backend, d["unsure"]);
            continue;
        }
        let kernel = if d["sub_tiles"] == 0 {
            "none (every bit decided on the CPU)".into()
        } else if d["timestamps"] == true {
            format!("{:.3} s = {:.3e} tuples/s", f("kernel_s"), r.bits as f64 / f("kernel_s").max(1e-12))
        } else {
            "n/a (no timestamp queries)".into()
        };
        text += &format!(
            "  {} on {}: kernel {kernel}; upload {:.3} s, readback {:.3} s, CPU resolve {:.3} s ({} unsure); \
             fill {:.3} s (less than their sum when the two slots overlap); total {:.3} s\n",
            r.backend,
            d["adapter"].as_str().unwrap_or("?"),
            f("upload_s"),
            f("readback_s"),
            f("resolve_s"),
            d["unsure"],
            f("fill_s"),
            r.seconds
        );
        if let Some(c) = d.get("cpu") {
            text += &solid(&format!("{}'s unsure bits", r.backend), c);
        }
    }
    text
}

fn spread(n: usize) -> impl Iterator<Item = usize> {
    let mut stride = ((n as f64 / 1.618_033_988_75).round() as usize).max(1);
    while n > 1 && gcd(stride, n) != 1 {
        stride += 1;
    }
    (0..n).map(move |i| (i * stride) % n.max(1))
}

fn gcd(a: usize, b: usize) -> usize {
    if b == 0 {
        a
    } else {
        gcd(b, a % b)
    }
}
