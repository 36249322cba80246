//! `gaitmap sweep`: member counts against µ or f_po (the paper's Figs. 8, 11 and 12), as CSV
//! and a plot. Maps are counted tile by tile in memory; nothing is written but the results.

use gaitmap::backend;
use gaitmap::index::{MapId, TileIter};
use gaitmap::model::{AdhesionModel, Params, Problem};
use gaitmap::store::write_atomic;
use gaitmap::{Error, Result};
use std::path::PathBuf;

#[derive(clap::Args)]
pub(crate) struct Args {
    #[command(flatten)]
    source: super::source::ContactSource,
    /// Number of fingers K.
    #[arg(long, default_value_t = 3)]
    fingers: usize,
    /// Finger radius.
    #[arg(long)]
    radius: f64,
    /// µ values: one value, a list A,B,C or a range A:B:COUNT.
    #[arg(long)]
    mu: String,
    /// f_po values, same forms.
    #[arg(long, default_value = "0")]
    adhesion: String,
    /// exact or eq7.
    #[arg(long, default_value = "exact")]
    adhesion_model: String,
    /// auto, gpu, cpu or reference.
    #[arg(long, default_value = "auto")]
    backend: String,
    /// Output CSV.
    #[arg(short, long)]
    output: PathBuf,
    /// Also draw the counts of M2, M3 and D3 against the swept parameter.
    #[arg(long)]
    plot: Option<PathBuf>,
}

fn values(name: &str, spec: &str) -> Result<Vec<f64>> {
    let bad = || Error::param(name, format!("'{spec}' (give V, A,B,C or A:B:COUNT)"));
    let num = |s: &str| s.trim().parse::<f64>().map_err(|_| bad());
    if let Some((a, rest)) = spec.split_once(':') {
        let (b, n) = rest.split_once(':').ok_or_else(bad)?;
        let (a, b, n) = (num(a)?, num(b)?, n.trim().parse::<usize>().map_err(|_| bad())?);
        if n < 2 {
            return Err(bad());
        }
        return Ok((0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect());
    }
    spec.split(',').map(num).collect()
}

pub(crate) fn run(a: Args) -> Result<()> {
    let mus = values("--mu", &a.mu)?;
    let fpos = values("--adhesion", &a.adhesion)?;
    let model: AdhesionModel = a.adhesion_model.parse()?;
    let (contacts, _) = a.source.load(a.radius)?;
    let (swept, xs) = if mus.len() > 1 { ("mu", mus.clone()) } else { ("adhesion", fpos.clone()) };
    let backend = backend::select(&a.backend, None)?;
    let maps = MapId::all_for(a.fingers);
    let mut csv = format!("mu,adhesion,{}\n", maps.iter().map(|m| m.to_string()).collect::<Vec<_>>().join(","));
    let mut rows = Vec::new();
    for &mu in &mus {
        for &fpo in &fpos {
            let params = Params { mu, pull_off: fpo, adhesion_model: model, wext: [0.0; 3], radius: a.radius };
            let req = gaitmap::generate::Request { contacts: &contacts, params, fingers: a.fingers, shape: None };
            req.validate()?;
            let problem = Problem::new(&contacts, params);
            let filler = backend.prepare(&problem)?;
            let mut counts = Vec::new();
            for id in &maps {
                let mut c = 0u64;
                for t in TileIter::new(0..id.word_count(contacts.len()).expect("validated"), backend.tile_words()) {
                    if super::INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
                        return Err(Error::Interrupted);
                    }
                    let mut buf = vec![0u32; t.words as usize];
                    filler.fill(*id, t.first_word, &mut buf)?;
                    c += buf.iter().map(|w| w.count_ones() as u64).sum::<u64>();
                }
                counts.push(c);
            }
            csv += &format!("{mu},{fpo},{}\n", counts.iter().map(u64::to_string).collect::<Vec<_>>().join(","));
            eprintln!(
                "µ = {mu}, f_po = {fpo}: {}",
                maps.iter().zip(&counts).map(|(m, c)| format!("|{m}| = {c}")).collect::<Vec<_>>().join(", ")
            );
            rows.push(counts);
        }
    }
    write_atomic(&a.output, csv.as_bytes())?;
    if let Some(p) = &a.plot {
        let series: Vec<(String, Vec<f64>)> = ["M2", "M3", "D3"]
            .iter()
            .filter_map(|name| {
                let col = maps.iter().position(|m| m.to_string() == *name)?;
                Some((name.to_string(), rows.iter().map(|r| r[col] as f64).collect()))
            })
            .collect();
        let title = format!("counts vs {swept} (N = {}, r = {})", contacts.len(), a.radius);
        let img = gaitmap::render::line_plot(&title, swept, &xs, &series);
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(|e| Error::param("--plot", format!("PNG encoding failed: {e}")))?;
        write_atomic(p, &png)?;
    }
    Ok(())
}
