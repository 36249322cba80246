//! Map pictures like the paper's Figs. 4–7: a slice of a map drawn over the curvilinear
//! abscissa of two fingers, with axes labelled in arc length.

use font8x8::UnicodeFonts;
use image::{Rgb, RgbImage};

const WHITE: Rgb<u8> = Rgb([255, 255, 255]);
const BLACK: Rgb<u8> = Rgb([0, 0, 0]);
const MEMBER: Rgb<u8> = Rgb([31, 78, 160]);
const UNREACHABLE: Rgb<u8> = Rgb([225, 225, 225]);
const MARK: Rgb<u8> = Rgb([200, 30, 30]);
const LEFT: u32 = 64;
const BOTTOM: u32 = 44;
const TOP: u32 = 28;
const RIGHT: u32 = 16;

/// What one picture shows: `member(i, j)` for contacts i (x axis) and j (y axis).
pub struct PairPicture<'a> {
    /// Title drawn above the plot.
    pub title: String,
    /// Arc length of each contact.
    pub s: &'a [f64],
    /// Perimeter (axis length).
    pub perimeter: f64,
    /// Which contacts a finger can reach (unreachable rows and columns are greyed).
    pub reachable: &'a [bool],
    /// A contact to mark on both axes (the fixed or removed finger), if any.
    pub marked: Option<usize>,
}

/// Draw `member` for every pair of contacts.
pub fn pair_map(pic: &PairPicture<'_>, member: impl Fn(usize, usize) -> bool) -> RgbImage {
    let n = pic.s.len();
    let (scale, shrink) = if n <= 600 { (600 / n.max(1), 1) } else { (1, n.div_ceil(1200)) };
    let scale = scale.max(1);
    let side = (n.div_ceil(shrink) * scale) as u32;
    let mut img = RgbImage::from_pixel(LEFT + side + RIGHT, TOP + side + BOTTOM, WHITE);
    for py in 0..side {
        for px in 0..side {
            let i = px as usize / scale * shrink;
            let j = (side - 1 - py) as usize / scale * shrink;
            let block = |f: &dyn Fn(usize, usize) -> bool| {
                (i..(i + shrink).min(n)).any(|a| (j..(j + shrink).min(n)).any(|b| f(a, b)))
            };
            let colour = if pic.marked.is_some_and(|m| (i..i + shrink).contains(&m) || (j..j + shrink).contains(&m)) {
                MARK
            } else if block(&|a, b| a != b && member(a, b)) {
                MEMBER
            } else if !block(&|a, b| pic.reachable[a] && pic.reachable[b]) {
                UNREACHABLE
            } else {
                WHITE
            };
            img.put_pixel(LEFT + px, TOP + py, colour);
        }
    }
    frame(&mut img, side);
    axes(&mut img, side, pic.perimeter);
    text(&mut img, LEFT, 8, &pic.title);
    img
}

fn frame(img: &mut RgbImage, side: u32) {
    for t in 0..=side {
        for (x, y) in [(LEFT + t, TOP), (LEFT + t, TOP + side), (LEFT, TOP + t), (LEFT + side, TOP + t)] {
            if x < img.width() && y < img.height() {
                img.put_pixel(x, y, BLACK);
            }
        }
    }
}

fn axes(img: &mut RgbImage, side: u32, perimeter: f64) {
    let step = nice_step(perimeter / 5.0);
    let mut v = 0.0;
    while v <= perimeter + 1e-9 {
        let off = (v / perimeter * side as f64).round() as u32;
        let label = if step >= 1.0 { format!("{v:.0}") } else { format!("{v:.2}") };
        for d in 0..5 {
            img.put_pixel(LEFT + off.min(side), TOP + side + d, BLACK);
            img.put_pixel(LEFT - d, TOP + side - off.min(side), BLACK);
        }
        let w = 8 * label.len() as u32;
        text(img, (LEFT + off).saturating_sub(w / 2), TOP + side + 8, &label);
        text(img, LEFT.saturating_sub(w + 8), (TOP + side - off.min(side)).saturating_sub(4), &label);
        v += step;
    }
    text(img, LEFT + side / 2 - 64, TOP + side + 24, "s finger 1 (arc)");
    text(img, 2, TOP.saturating_sub(12), "s finger 2");
}

fn nice_step(raw: f64) -> f64 {
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * p).find(|&s| s >= raw).unwrap_or(10.0 * p)
}

/// Draw `s` with the 8×8 bitmap font, clipped to the image.
pub fn text(img: &mut RgbImage, x: u32, y: u32, s: &str) {
    for (ci, ch) in s.chars().enumerate() {
        let Some(glyph) = font8x8::BASIC_FONTS.get(ch) else {
            continue;
        };
        for (row, bits) in glyph.iter().enumerate() {
            for col in 0..8 {
                if bits >> col & 1 == 1 {
                    let (px, py) = (x + ci as u32 * 8 + col, y + row as u32);
                    if px < img.width() && py < img.height() {
                        img.put_pixel(px, py, BLACK);
                    }
                }
            }
        }
    }
}
