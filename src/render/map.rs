//! Map pictures like the paper's Figs. 4–7: a slice of one map, or of two maps overlaid in two
//! colours (Fig. 6), over the positions of two fingers, with the unreachable contacts as grey
//! bands.

use super::figure::{legend, legend_width, palette, short, title, Area, Drawn, Figure, Swatch, FONT};
use crate::{Error, Result};
use plotters::prelude::*;

/// Most cells along an axis: beyond, a cell stands for a block of contacts and is coloured when
/// any pair of its block is a member, so a map of any N keeps one pixel or more per cell.
const MAX_CELLS: usize = 600;

/// Pixels of the square plot.
const SIDE: u32 = 600;

/// What a pair picture shows, besides its members.
pub struct PairPicture<'a> {
    /// Title above the plot (the map, N and the physics).
    pub title: String,
    /// Where each contact's cell starts along both axes: arc length on a contour, the sample
    /// index on a solid. Cell i spans `s[i]..s[i + 1]`, the last one up to `length`.
    pub s: &'a [f64],
    /// Axis length (the perimeter, or N).
    pub length: f64,
    /// Axis name after "finger 1: " (e.g. "arc length s").
    pub axis: &'a str,
    /// Which contacts a finger can reach (the others are grey bands).
    pub reachable: &'a [bool],
    /// A contact to mark on both axes (the fixed or removed finger; a black line, apart from
    /// every cell colour) and its legend label.
    pub marked: Option<(usize, String)>,
}

/// One map drawn: its legend label and its members. Every slice drawn (M2, M3 with a fixed
/// finger, D3 with a removed one) is symmetric in the two fingers, so `member(i, j)` is asked
/// for i < j only and drawn at (i, j) and (j, i).
pub struct Layer<'a> {
    /// Legend label.
    pub label: String,
    /// Whether the pair i < j is a member.
    pub member: &'a dyn Fn(usize, usize) -> bool,
}

/// Fill colour of a cell by which layers hold it (bit l: layer l); index 0 is unused.
fn fill(layers: usize, class: u8) -> RGBColor {
    match (layers, class) {
        (1, _) | (_, 3) => palette::BLUE,
        (_, 1) => palette::ORANGE,
        _ => palette::SKY,
    }
}

/// The legend labels of the cell classes that `layers` layers give, in class order 1, 2, 3.
fn class_labels(layers: &[Layer<'_>]) -> Result<Vec<(u8, String)>> {
    match layers {
        [one] => Ok(vec![(1, one.label.clone())]),
        [a, b] => Ok(vec![(1, format!("{} only", a.label)), (2, format!("{} only", b.label)), (3, "both".into())]),
        _ => Err(Error::Render { msg: format!("a pair picture shows one map or two, not {}", layers.len()) }),
    }
}

/// The cells: block size, cell count, and the class (layer bits) of every cell, row-major with
/// the y cell outer.
fn cells(n: usize, layers: &[Layer<'_>]) -> (usize, usize, Vec<u8>) {
    let block = n.div_ceil(MAX_CELLS).max(1);
    let count = n.div_ceil(block);
    let mut class = vec![0u8; count * count];
    for (l, layer) in layers.iter().enumerate() {
        for j in 1..n {
            for i in 0..j {
                if (layer.member)(i, j) {
                    class[(j / block) * count + i / block] |= 1 << l;
                    class[(i / block) * count + j / block] |= 1 << l;
                }
            }
        }
    }
    (block, count, class)
}

/// Runs of equal, non-empty classes along each row of cells: (row, first cell, end cell, class).
fn runs(count: usize, class: &[u8]) -> Vec<(usize, usize, usize, u8)> {
    let mut out = Vec::new();
    for row in 0..count {
        let line = &class[row * count..(row + 1) * count];
        let mut i = 0;
        while i < count {
            let c = line[i];
            let start = i;
            while i < count && line[i] == c {
                i += 1;
            }
            if c != 0 {
                out.push((row, start, i, c));
            }
        }
    }
    out
}

/// Draw `layers` (one map, or two overlaid) for every pair of contacts.
pub fn pair_map(pic: &PairPicture<'_>, layers: &[Layer<'_>]) -> Result<Figure> {
    let n = pic.s.len();
    let (block, count, class) = cells(n, layers);
    let edge = |cell: usize| if cell * block < n { pic.s[cell * block] } else { pic.length };
    // A class without cells says so (an overlay of nested maps has no "only" cells of the
    // smaller one), so that the legend still names both maps.
    let mut entries: Vec<(Swatch, String)> = class_labels(layers)?
        .into_iter()
        .map(|(c, label)| {
            let label = if class.contains(&c) { label } else { format!("{label} (none)") };
            (Swatch::Fill(fill(layers.len(), c)), label)
        })
        .collect();
    let unreachable = unreachable_runs(pic.reachable, block, count);
    if !unreachable.is_empty() {
        entries.push((Swatch::Fill(palette::UNREACHABLE), "unreachable".into()));
    }
    if let Some((_, label)) = &pic.marked {
        entries.push((Swatch::Line(BLACK, None), label.clone()));
    }
    if block > 1 {
        entries.push((Swatch::Fill(WHITE), format!("cell: {block}×{block} contacts")));
    }
    let legend_w = legend_width(&entries);
    let (w, h) = (SIDE + 110 + legend_w, SIDE + 120);
    Figure::draw(w, h, |root: &Area<'_>| -> Drawn {
        title(root, &pic.title)?;
        let (plot, side) = root.split_horizontally(SIDE + 100);
        let mut chart = ChartBuilder::on(&plot)
            .margin_top(44)
            .margin_right(12)
            .margin_left(8)
            .margin_bottom(8)
            .x_label_area_size(60)
            .y_label_area_size(78)
            .build_cartesian_2d(0.0..pic.length, 0.0..pic.length)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(7)
            .y_labels(7)
            .x_label_formatter(&|v| short(*v))
            .y_label_formatter(&|v| short(*v))
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .x_desc(format!("finger 1: {}", pic.axis))
            .y_desc(format!("finger 2: {}", pic.axis))
            .draw()?;
        let area = chart.plotting_area();
        for &(a, b) in &unreachable {
            let (lo, hi) = (edge(a), edge(b));
            area.draw(&Rectangle::new([(lo, 0.0), (hi, pic.length)], palette::UNREACHABLE.filled()))?;
            area.draw(&Rectangle::new([(0.0, lo), (pic.length, hi)], palette::UNREACHABLE.filled()))?;
        }
        for (row, a, b, c) in runs(count, &class) {
            let style = fill(layers.len(), c).filled();
            area.draw(&Rectangle::new([(edge(a), edge(row)), (edge(b), edge(row + 1))], style))?;
        }
        if let Some((m, _)) = &pic.marked {
            let at = (edge(m / block) + edge(m / block + 1)) / 2.0;
            let style = BLACK.stroke_width(2);
            area.draw(&PathElement::new(vec![(at, 0.0), (at, pic.length)], style))?;
            area.draw(&PathElement::new(vec![(0.0, at), (pic.length, at)], style))?;
        }
        // The frame on top of the cells.
        area.draw(&Rectangle::new([(0.0, 0.0), (pic.length, pic.length)], BLACK.stroke_width(1)))?;
        legend(&side.margin(56, 0, 4, 0), &entries)
    })
}

/// Maximal runs of cells whose contacts are all unreachable: (first cell, end cell).
fn unreachable_runs(reachable: &[bool], block: usize, count: usize) -> Vec<(usize, usize)> {
    let dead = |c: usize| reachable[c * block..((c + 1) * block).min(reachable.len())].iter().all(|r| !r);
    let mut out: Vec<(usize, usize)> = Vec::new();
    for c in (0..count).filter(|&c| dead(c)) {
        match out.last_mut() {
            Some(last) if last.1 == c => last.1 = c + 1,
            _ => out.push((c, c + 1)),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_cover_the_cells_exactly() {
        let class = [1, 1, 0, 3, 3, 2, 0, 0, 1];
        assert_eq!(runs(3, &class), [(0, 0, 2, 1), (1, 0, 2, 3), (1, 2, 3, 2), (2, 2, 3, 1)]);
    }

    #[test]
    fn blocks_keep_any_member() {
        let member = |i: usize, j: usize| (i, j) == (3, 1500);
        let (block, count, class) = cells(1600, &[Layer { label: "M2".into(), member: &member }]);
        assert_eq!((block, count), (3, 534));
        assert_eq!(class.iter().filter(|&&c| c != 0).count(), 2);
        assert_eq!((class[count + 500], class[500 * count + 1]), (1, 1));
    }
}
