//! Count charts like the paper's Figs. 8, 11 and 12: absolute map sizes against the swept
//! parameter, one line (colour and marker) per map, the legend beside the data.

use super::figure::{legend, legend_width, marker, palette, short, title, Area, Drawn, Figure, Swatch, FONT};
use crate::Result;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use std::ops::Range;

/// One line of a chart: its legend label and a value for every x.
pub struct Line {
    /// Legend label.
    pub label: String,
    /// The values, one per x; on a log axis a 0 is left out, breaking the line.
    pub ys: Vec<f64>,
}

/// Pixels of the plot (inside the axes).
const PLOT: (u32, u32) = (620, 400);

/// A chart of `lines` against `xs`, on a linear or (`log`) logarithmic count axis.
pub fn line_chart(heading: &str, xlabel: &str, xs: &[f64], lines: &[Line], log: bool) -> Result<Figure> {
    let entries: Vec<(Swatch, String)> =
        lines.iter().enumerate().map(|(k, l)| (Swatch::Line(palette::series(k), Some(k)), l.label.clone())).collect();
    let legend_w = legend_width(&entries);
    let (lo, hi) = span(xs.iter().copied());
    let ys = || lines.iter().flat_map(|l| l.ys.iter().copied());
    let top = ys().fold(0.0, f64::max);
    let least = ys().filter(|&y| y > 0.0).fold(f64::INFINITY, f64::min);
    let (w, h) = (PLOT.0 + 120 + legend_w, PLOT.1 + 130);
    Figure::draw(w, h, |root: &Area<'_>| -> Drawn {
        title(root, heading)?;
        let (plot, side) = root.split_horizontally(PLOT.0 + 110);
        let side = side.margin(56, 0, 4, 0);
        legend(&side, &entries)?;
        if log && least.is_finite() {
            // Whole decades, so that the axis has at least two labelled ticks.
            let decade = |v: f64, round: fn(f64) -> f64| 10f64.powf(round(v.log10()));
            let y = (decade(least / 1.2, f64::floor)..decade(top * 1.2, f64::ceil)).log_scale();
            draw(root, &plot, lo..hi, y, xlabel, xs, lines, true)
        } else {
            draw(root, &plot, lo..hi, 0.0..(top * 1.08).max(1.0), xlabel, xs, lines, false)
        }
    })
}

/// The x range with a margin, never empty.
fn span(xs: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo { 0.04 * (hi - lo) } else { 0.1 * lo.abs().max(f64::MIN_POSITIVE) };
    // µ and f_po are never negative: the axis does not pretend they could be.
    let floor = if lo >= 0.0 { 0.0 } else { f64::NEG_INFINITY };
    let (lo, hi) = ((lo - pad).max(floor), hi + pad);
    if hi > lo {
        (lo, hi)
    } else {
        (0.0, 1.0)
    }
}

#[allow(clippy::too_many_arguments)]
fn draw<Y>(
    root: &Area<'_>,
    plot: &Area<'_>,
    x: Range<f64>,
    y: Y,
    xlabel: &str,
    xs: &[f64],
    lines: &[Line],
    log: bool,
) -> Drawn
where
    Y: AsRangedCoord<Value = f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    // Ticks a float's rounding away from 0 are labelled 0.
    let width = x.end - x.start;
    let mut chart = ChartBuilder::on(plot)
        .margin_top(44)
        .margin_right(16)
        .margin_left(8)
        .margin_bottom(8)
        .x_label_area_size(60)
        .y_label_area_size(84)
        .build_cartesian_2d(x, y)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(235, 235, 235))
        .x_labels(8)
        .y_labels(8)
        .x_label_formatter(&|v| short(if v.abs() < 1e-9 * width { 0.0 } else { *v }))
        .y_label_formatter(&|v| short(*v))
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 16))
        .x_desc(xlabel)
        .y_desc(if log { "count (log scale)" } else { "count" })
        .draw()?;
    for (k, line) in lines.iter().enumerate() {
        let colour = palette::series(k);
        let points: Vec<(f64, f64)> = xs.iter().copied().zip(line.ys.iter().copied()).collect();
        // A log axis has no 0: the line breaks there.
        for run in points.split(|p| log && p.1 <= 0.0).filter(|r| !r.is_empty()) {
            chart.draw_series(LineSeries::new(run.iter().copied(), colour.stroke_width(2)))?;
            for p in run {
                marker(root, chart.backend_coord(p), k, colour)?;
            }
        }
    }
    Ok(())
}
