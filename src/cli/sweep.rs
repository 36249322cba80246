//! `gaitmap sweep`: member counts against µ or f_po (the paper's Figs. 8, 11 and 12), as CSV
//! and a plot. Maps are counted tile by tile in memory; nothing is written but the results.

use gaitmap::backend;
use gaitmap::generate::{drive, popcount, Request};
use gaitmap::index::{MapId, TileIter};
use gaitmap::model::domain::show;
use gaitmap::model::AdhesionModel;
use gaitmap::render::Line;
use gaitmap::{Error, Result};
use std::ops::ControlFlow;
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
    /// µ values: one value, a list A,B,C or a range A:B:COUNT (COUNT evenly spaced values
    /// from A to B, those between rounded to 10⁻¹⁰ of the step: 0.1:0.7:7 gives 0.3, not
    /// 0.30000000000000004).
    #[arg(long, allow_hyphen_values = true)]
    mu: String,
    /// f_po values, same forms.
    #[arg(long, default_value = "0", allow_hyphen_values = true)]
    adhesion: String,
    /// exact or eq7.
    #[arg(long, default_value = "exact")]
    adhesion_model: String,
    #[command(flatten)]
    solid: super::source::SolidArgs,
    /// auto, gpu, cpu or reference.
    #[arg(long, default_value = "auto")]
    backend: String,
    /// Output CSV (`-`: standard output).
    #[arg(short, long)]
    output: PathBuf,
    /// Also draw the counts of M2, M3, D3 and D4 (where the maps have them) against the swept
    /// parameter: .svg or .png by the extension; repeat for both.
    #[arg(long)]
    plot: Vec<PathBuf>,
    /// Draw the counts on a logarithmic axis (maps of very different sizes side by side; a
    /// count of 0 is left out).
    #[arg(long, requires = "plot")]
    log: bool,
}

/// Most parameter values in one sweep (each is a whole map computation).
const MAX_VALUES: usize = 10_000;

fn values(name: &str, spec: &str) -> Result<Vec<f64>> {
    let bad = || Error::param(name, format!("'{spec}' (give V, A,B,C or A:B:COUNT)"));
    let num = |s: &str| match s.trim().parse::<f64>() {
        // −0 is 0 (and prints so).
        Ok(v) if v.is_finite() => Ok(v + 0.0),
        Ok(_) => Err(Error::param(name, format!("'{}' in '{spec}' is not finite", s.trim()))),
        Err(_) => Err(bad()),
    };
    if let Some((a, rest)) = spec.split_once(':') {
        let (b, n) = rest.split_once(':').ok_or_else(bad)?;
        let (a, b, n) = (num(a)?, num(b)?, n.trim().parse::<usize>().map_err(|_| bad())?);
        if !(2..=MAX_VALUES).contains(&n) {
            return Err(Error::param(name, format!("'{spec}': COUNT must be 2..={MAX_VALUES}")));
        }
        // Both ends exactly as given, in either direction; the values between on a decimal grid
        // 10⁻¹⁰ of the step fine, so that 0.1:0.7:7 gives µ = 0.3 (the number a user types), not
        // its binary neighbour 0.30000000000000004.
        if !(b - a).is_finite() {
            return Err(Error::param(name, format!("'{spec}': the range is wider than a double can hold")));
        }
        let step = (b - a).abs() / (n - 1) as f64;
        let decimals = (step > 0.0).then(|| (10 - step.log10().floor() as i64).max(0) as usize);
        let on_grid = |v: f64| match decimals {
            Some(d) => format!("{v:.d$}").parse::<f64>().unwrap_or(v),
            None => v,
        };
        return Ok((0..n)
            .map(|i| match i {
                0 => a,
                _ if i + 1 == n => b,
                // + 0.0: a value rounded to zero from below is 0, not −0.
                _ => on_grid(a + (b - a) * (i as f64 / (n - 1) as f64)) + 0.0,
            })
            .collect());
    }
    spec.split(',').map(num).collect()
}

pub(crate) fn run(a: Args) -> Result<()> {
    let mus = values("--mu", &a.mu)?;
    let fpos = values("--adhesion", &a.adhesion)?;
    if mus.len() * fpos.len() > MAX_VALUES {
        return Err(Error::param(
            "--mu",
            format!("{} × {} parameter pairs (at most {MAX_VALUES})", mus.len(), fpos.len()),
        ));
    }
    let model: AdhesionModel = a.adhesion_model.parse()?;
    let inputs = a.source.inputs();
    let output = super::output(&a.output, &inputs)?;
    let plots = super::picture_outputs(&a.plot, &inputs, &[&output], "--plot")?;
    let (object, _) = a.source.load(a.radius, Some(a.fingers))?;
    let model_at = |mu: f64, fpo: f64| {
        let (physics, origin) = super::source::physics(&object, mu, fpo, model, None, a.radius, &a.solid)?;
        Request { object: &object, physics, fingers: a.fingers, shape: None, origin }.model()
    };
    let values: Vec<(f64, f64)> = mus.iter().flat_map(|&mu| fpos.iter().map(move |&fpo| (mu, fpo))).collect();
    // Every value is checked before any map is computed.
    for &(mu, fpo) in &values {
        model_at(mu, fpo)?;
    }
    // The x axis is µ unless only f_po takes several values.
    let by_mu = mus.len() > 1 || fpos.len() == 1;
    let backend = backend::select_for(&a.backend, None, &object)?;
    let maps = MapId::all_for(a.fingers);
    let mut csv = format!("mu,adhesion,{}\n", maps.iter().map(|m| m.to_string()).collect::<Vec<_>>().join(","));
    let mut rows = Vec::new();
    for &(mu, fpo) in &values {
        let model = model_at(mu, fpo)?;
        let filler = backend.prepare(model.view())?;
        let mut counts = Vec::new();
        for id in &maps {
            let mut c = 0u64;
            let tiles = TileIter::new(
                0..id.word_count(object.len()).expect("validated"),
                backend::tile_words(backend.as_ref(), filler.as_ref()),
            );
            drive(filler.as_ref(), *id, tiles, &super::INTERRUPTED, |_, buf| {
                c += popcount(buf);
                Ok(ControlFlow::Continue(()))
            })?;
            counts.push(c);
        }
        let (mu, fpo) = (show(mu), show(fpo));
        csv += &format!("{mu},{fpo},{}\n", counts.iter().map(u64::to_string).collect::<Vec<_>>().join(","));
        note!(
            "µ = {mu}, f_po = {fpo}: {}",
            maps.iter().zip(&counts).map(|(m, c)| format!("|{m}| = {c}")).collect::<Vec<_>>().join(", ")
        );
        rows.push(counts);
    }
    // A CSV file first, so that a plot that cannot be written loses no counts; standard output
    // last, so that a closed or full stdout (`-o -`) leaves the pictures complete.
    if !output.is_stdout() {
        super::write(&output, csv.as_bytes())?;
    }
    if !plots.is_empty() {
        let lines = plot_series(&maps, &rows, mus.len(), &fpos);
        // The other parameter, when it has one value, goes in the title.
        let (name, label, xs, fixed) = if by_mu {
            (
                "friction µ",
                "friction coefficient µ",
                &mus,
                (fpos.len() == 1).then(|| format!(", f_po = {}", show(fpos[0]))),
            )
        } else {
            ("pull-off force f_po", "pull-off force f_po", &fpos, Some(format!(", µ = {}", show(mus[0]))))
        };
        let title = format!(
            "Map sizes against {name}: N = {}, r = {}{}",
            object.len(),
            show(a.radius),
            fixed.unwrap_or_default()
        );
        if a.log && lines.iter().all(|l| l.ys.iter().all(|&y| y == 0.0)) {
            note!("gaitmap: warning: every count is 0, which a log axis cannot show; the plot's axis is linear");
        }
        super::write_figure(&gaitmap::render::line_chart(&title, label, xs, &lines, a.log)?, &plots)?;
    }
    if output.is_stdout() {
        super::write(&output, csv.as_bytes())?;
    }
    Ok(())
}

/// The plotted lines: M2, M3, D3 and D4 (those the maps have) against the swept parameter. Rows run µ-major, so with
/// both µ and f_po swept each f_po value is a line of its own against µ.
fn plot_series(maps: &[MapId], rows: &[Vec<u64>], mus: usize, fpos: &[f64]) -> Vec<Line> {
    let lines = if mus > 1 { fpos.len() } else { 1 };
    let mut series = Vec::new();
    for name in ["M2", "M3", "D3", "D4"] {
        let Some(col) = maps.iter().position(|m| m.to_string() == name) else { continue };
        for (j, fpo) in fpos.iter().enumerate().take(lines) {
            let label = if lines > 1 { format!("{name}, f_po = {}", show(*fpo)) } else { name.to_string() };
            series.push(Line { label, ys: rows.iter().skip(j).step_by(lines).map(|r| r[col] as f64).collect() });
        }
    }
    series
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_end_exactly_on_both_ends() {
        assert_eq!(values("--mu", "0.5:0.1:3").unwrap(), [0.5, 0.3, 0.1]);
        assert_eq!(*values("--mu", "0.1:0.7:7").unwrap().last().unwrap(), 0.7);
    }

    #[test]
    fn ranges_give_the_decimals_a_user_types() {
        assert_eq!(values("--mu", "0.1:0.7:7").unwrap(), [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]);
        assert_eq!(values("--adhesion", "0:10:11").unwrap(), (0..=10).map(f64::from).collect::<Vec<_>>());
        assert_eq!(values("--adhesion", "-0.3:0.3:3").unwrap(), [-0.3, 0.0, 0.3]);
        assert_eq!(values("--mu", "1e-300:3e-300:3").unwrap(), [1e-300, 2e-300, 3e-300]);
        assert_eq!(values("--mu", "1e200:3e200:3").unwrap(), [1e200, 2e200, 3e200]);
        // A step with no short decimal stays within 10⁻¹⁰ of a step of its exact value.
        let thirds = values("--mu", "0:1:4").unwrap();
        assert!((thirds[1] - 1.0 / 3.0).abs() < 1e-11 && (thirds[2] - 2.0 / 3.0).abs() < 1e-11);
        // A range narrow against its values keeps them apart.
        assert_eq!(values("--mu", "0.3:0.3000000000001:3").unwrap(), [0.3, 0.30000000000005, 0.3000000000001]);
        assert_eq!(values("--mu", "0.5:0.5:3").unwrap(), [0.5; 3]);
        assert_eq!(values("--mu", "-0").unwrap()[0].to_bits(), 0.0f64.to_bits());
        // Across zero: b − a rounds to 0.7999999999999999, which the grid absorbs, and the value
        // at zero is +0 (a −1.4·10⁻¹⁷ rounded).
        let across = values("--adhesion", "-0.1:0.7:9").unwrap();
        assert_eq!(across, [-0.1, 0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7]);
        assert_eq!(across[1].to_bits(), 0.0f64.to_bits());
        assert!(values("--mu", "-1e308:1e308:3").is_err());
    }

    #[test]
    fn both_swept_gives_one_line_per_adhesion_value() {
        let maps = MapId::all_for(3);
        let col = maps.iter().position(|m| *m == MapId::m(2)).unwrap();
        // µ ∈ {a, b, c} × f_po ∈ {0, 1}: row value 10·µ index + f_po index in the M2 column.
        let width = maps.len();
        let rows: Vec<Vec<u64>> = (0..3)
            .flat_map(|i| (0..2).map(move |j| (0..width).map(|c| if c == col { 10 * i + j } else { 0 }).collect()))
            .collect();
        let series = plot_series(&maps, &rows, 3, &[0.0, 1.0]);
        let m2: Vec<_> = series.iter().filter(|l| l.label.starts_with("M2")).collect();
        assert_eq!(m2.len(), 2);
        assert_eq!((m2[0].label.as_str(), &m2[0].ys[..]), ("M2, f_po = 0", &[0.0, 10.0, 20.0][..]));
        assert_eq!((m2[1].label.as_str(), &m2[1].ys[..]), ("M2, f_po = 1", &[1.0, 11.0, 21.0][..]));
        let one = plot_series(&maps, &rows[..3], 1, &[0.0, 1.0, 2.0]);
        assert_eq!(one.iter().filter(|l| l.label == "M2").count(), 1);
    }
}
