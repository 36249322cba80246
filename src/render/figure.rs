//! One drawing path for every picture: plotters draws SVG, laid out with the bundled DejaVu
//! Sans, and resvg rasterises that same SVG, so a PNG or a GIF frame is the anti-aliased twin
//! of the vector file rather than a second drawing that could drift from it.

use crate::{Error, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::Pos;
pub(super) use plotters::style::text_anchor::{HPos, VPos};
use resvg::{tiny_skia, usvg};
use std::borrow::Cow;
use std::path::Path;
use std::sync::{Arc, OnceLock};

/// The font family every picture names; registered with plotters (for layout) and resvg (for
/// drawing) as the bundled DejaVu Sans.
pub(super) const FONT: &str = "sans-serif";

/// A drawing area of an SVG picture.
pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// What drawing returns: plotters' error, turned into [`Error::Render`] by [`Figure::draw`].
pub(super) type Drawn = std::result::Result<(), DrawingAreaErrorKind<std::io::Error>>;

/// The picture formats, picked by the extension of the output path.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Vector: text stays text, every cell and line an element.
    Svg,
    /// Raster, rendered from the SVG.
    Png,
}

impl Format {
    /// The format `path` asks for by its extension; `flag` names the option in the error.
    pub fn of(path: &Path, flag: &str) -> Result<Format> {
        match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
            Some("svg") => Ok(Format::Svg),
            Some("png") => Ok(Format::Png),
            _ => Err(Error::param(
                flag,
                format!("'{}': the picture format follows the extension, .svg or .png", path.display()),
            )),
        }
    }
}

/// A finished picture: its SVG text and size in pixels.
pub struct Figure {
    svg: String,
    width: u32,
    height: u32,
}

impl Figure {
    /// Draw a `width` × `height` picture with `paint`.
    pub fn draw(width: u32, height: u32, paint: impl FnOnce(&Area<'_>) -> Drawn) -> Result<Figure> {
        fonts();
        let mut svg = String::new();
        {
            let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
            root.fill(&WHITE).map_err(failed)?;
            paint(&root).map_err(failed)?;
            root.present().map_err(failed)?;
        }
        Ok(Figure { svg, width, height })
    }

    /// Size in pixels at scale 1.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The picture rasterised at `scale` (2 = twice the pixels each way), as RGBA.
    pub fn rgba(&self, scale: f32) -> Result<image::RgbaImage> {
        let tree = usvg::Tree::from_str(&self.svg, options()).map_err(failed)?;
        let (w, h) = ((self.width as f32 * scale).round() as u32, (self.height as f32 * scale).round() as u32);
        let mut pixmap = tiny_skia::Pixmap::new(w.max(1), h.max(1))
            .ok_or_else(|| Error::Render { msg: format!("cannot hold a {w}×{h} picture") })?;
        resvg::render(&tree, tiny_skia::Transform::from_scale(scale, scale), &mut pixmap.as_mut());
        // The background is opaque white, so premultiplied and straight alpha agree.
        image::RgbaImage::from_raw(pixmap.width(), pixmap.height(), pixmap.take())
            .ok_or_else(|| Error::Render { msg: "the rendered buffer has the wrong size".into() })
    }

    /// The scale a PNG is rendered at: [`PNG_SCALE`], less where that would pass
    /// [`MAX_PNG_PIXELS`] (a long plan's contact sheet).
    pub fn png_scale(&self) -> f32 {
        let pixels = self.width as f64 * self.height as f64;
        (MAX_PNG_PIXELS as f64 / pixels).sqrt().min(PNG_SCALE as f64) as f32
    }

    /// The picture encoded as `format`; PNGs at [`Figure::png_scale`].
    pub fn encode(&self, format: Format) -> Result<Cow<'_, [u8]>> {
        match format {
            Format::Svg => Ok(Cow::Borrowed(self.svg.as_bytes())),
            Format::Png => {
                // RGBA as rendered: converting to RGB first would hold a second copy.
                let img = self.rgba(self.png_scale())?;
                let mut png = Vec::new();
                img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png).map_err(failed)?;
                Ok(Cow::Owned(png))
            }
        }
    }
}

/// PNG pixels per SVG pixel: 2 gives print-ready rasters from screen-sized layouts.
const PNG_SCALE: f32 = 2.0;

/// Most pixels of a PNG (80 MB of RGBA while it is encoded).
const MAX_PNG_PIXELS: u64 = 20 << 20;

/// A drawing or encoding library's error, as gaitmap's.
pub(crate) fn failed(e: impl std::fmt::Display) -> Error {
    Error::Render { msg: e.to_string() }
}

/// Register the bundled font with plotters once, so text is measured as resvg will draw it.
fn fonts() {
    static DONE: OnceLock<()> = OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the bundled font parses"));
    });
}

/// resvg's options: the bundled font under every generic family name.
pub(crate) fn options() -> &'static usvg::Options<'static> {
    static OPTIONS: OnceLock<usvg::Options<'static>> = OnceLock::new();
    OPTIONS.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(dejavu::sans::regular().to_vec());
        db.set_sans_serif_family("DejaVu Sans");
        db.set_serif_family("DejaVu Sans");
        usvg::Options { font_family: "DejaVu Sans".into(), fontdb: Arc::new(db), ..usvg::Options::default() }
    })
}

/// The Okabe–Ito palette: told apart by readers with any common colour-vision deficiency.
pub(super) mod palette {
    use plotters::style::RGBColor;
    /// Blue.
    pub(crate) const BLUE: RGBColor = RGBColor(0, 114, 178);
    /// Orange.
    pub(crate) const ORANGE: RGBColor = RGBColor(230, 159, 0);
    /// Sky blue.
    pub(crate) const SKY: RGBColor = RGBColor(86, 180, 233);
    /// Bluish green.
    pub(crate) const GREEN: RGBColor = RGBColor(0, 158, 115);
    /// Vermillion: marks and highlights.
    pub(crate) const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    /// Reddish purple.
    pub(crate) const PURPLE: RGBColor = RGBColor(204, 121, 167);
    /// Light grey: what a finger cannot reach.
    pub(crate) const UNREACHABLE: RGBColor = RGBColor(221, 221, 221);
    /// The object's fill in plan pictures.
    pub(crate) const OBJECT: RGBColor = RGBColor(215, 220, 228);
    /// Series colours in order.
    const SERIES: [RGBColor; 6] = [BLUE, ORANGE, GREEN, VERMILLION, PURPLE, SKY];

    /// The colour of series (or finger) `k`, 0-based.
    pub(crate) fn series(k: usize) -> RGBColor {
        SERIES[k % SERIES.len()]
    }
}

/// How a legend entry is drawn.
pub(super) enum Swatch {
    /// A filled square.
    Fill(RGBColor),
    /// A line, with the series' marker if any.
    Line(RGBColor, Option<usize>),
    /// An outlined circle.
    Ring(RGBColor),
    /// A cross.
    Cross(RGBColor),
}

/// Draw the series marker `kind` (circle, square, triangle, diamond, …) at `at`.
pub(super) fn marker<'a>(area: &Area<'a>, at: (i32, i32), kind: usize, colour: RGBColor) -> Drawn {
    let r = 5;
    let style = colour.filled();
    let (x, y) = at;
    match kind % 4 {
        0 => area.draw(&Circle::new(at, r, style)),
        1 => area.draw(&Rectangle::new([(x - r + 1, y - r + 1), (x + r - 1, y + r - 1)], style)),
        2 => area.draw(&Polygon::new(vec![(x, y - r - 1), (x + r, y + r - 1), (x - r, y + r - 1)], style)),
        _ => area.draw(&Polygon::new(vec![(x, y - r - 1), (x + r, y), (x, y + r + 1), (x - r, y)], style)),
    }
}

/// Width of a [`legend`] of `entries`: the widest label as the font measures it.
pub(super) fn legend_width(entries: &[(Swatch, String)]) -> u32 {
    fonts();
    let font = (FONT, 15).into_font();
    let widest = entries.iter().map(|(_, label)| font.box_size(label).map_or(0, |(w, _)| w)).max().unwrap_or(0);
    40 + widest
}

/// A legend: one row per entry, top-down from the area's top-left corner.
pub(super) fn legend<'a>(area: &Area<'a>, entries: &[(Swatch, String)]) -> Drawn {
    let style = text(15.0, HPos::Left, VPos::Center);
    for (k, (swatch, label)) in entries.iter().enumerate() {
        let y = 12 + 24 * k as i32;
        match *swatch {
            Swatch::Fill(c) => area.draw(&Rectangle::new([(4, y - 7), (18, y + 7)], c.filled()))?,
            Swatch::Line(c, m) => {
                area.draw(&PathElement::new(vec![(0, y), (22, y)], c.stroke_width(2)))?;
                if let Some(m) = m {
                    marker(area, (11, y), m, c)?;
                }
            }
            Swatch::Ring(c) => area.draw(&Circle::new((11, y), 7, c.stroke_width(2)))?,
            Swatch::Cross(c) => area.draw(&Cross::new((11, y), 6, c.stroke_width(2)))?,
        }
        area.draw(&Text::new(label.clone(), (30, y), style.clone()))?;
    }
    Ok(())
}

/// Black text of nominal `size` in the bundled font, anchored at (`h`, `v`) (plotters writes
/// `size` / 1.24 as the SVG font size, and measures it the same way).
pub(super) fn text(size: f64, h: HPos, v: VPos) -> TextStyle<'static> {
    TextStyle::from((FONT, size).into_font()).color(&BLACK).pos(Pos::new(h, v))
}

/// A title centred along the top of `area`.
pub(super) fn title(area: &Area<'_>, heading: &str) -> Drawn {
    let style = text(18.0, HPos::Center, VPos::Top);
    area.draw(&Text::new(heading.to_string(), (area.dim_in_pixel().0 as i32 / 2, 8), style))
}

/// A number for an axis or a legend, short: 7,644,117 as "7.64M", 0.30000000000000004 as "0.3".
pub(super) fn short(v: f64) -> String {
    let a = v.abs();
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if a >= 1e9 {
        format!("{v:.1e}")
    } else if a >= 1e6 {
        format!("{}M", trim(format!("{:.2}", v / 1e6)))
    } else if a >= 1e4 {
        format!("{}k", trim(format!("{:.1}", v / 1e3)))
    } else if a == 0.0 || a >= 0.01 {
        trim(format!("{v:.3}"))
    } else {
        format!("{v:.1e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_numbers_read_as_written() {
        assert_eq!(short(7_644_117.0), "7.64M");
        assert_eq!(short(44_849.0), "44.8k");
        assert_eq!(short(3200.0), "3200");
        assert_eq!(short(0.1 + 0.2), "0.3");
        assert_eq!(short(0.0), "0");
        assert_eq!(short(0.002), "2.0e-3");
        assert_eq!(short(2e15), "2.0e15");
    }

    #[test]
    fn big_pictures_get_fewer_png_pixels() {
        let sized = |width, height| Figure { svg: String::new(), width, height };
        assert_eq!(sized(900, 700).png_scale(), PNG_SCALE);
        let sheet = sized(1280, 24_000);
        let s = sheet.png_scale() as f64;
        assert!(s < 1.0 && 1280.0 * 24_000.0 * s * s <= MAX_PNG_PIXELS as f64 * 1.0001, "{s}");
    }

    #[test]
    fn the_extension_picks_the_format() {
        assert_eq!(Format::of(Path::new("a/b.SVG"), "-o").unwrap(), Format::Svg);
        assert_eq!(Format::of(Path::new("b.png"), "-o").unwrap(), Format::Png);
        let e = Format::of(Path::new("/dev/null"), "-o").unwrap_err().to_string();
        assert!(e.contains("-o") && e.contains(".svg or .png"), "{e}");
    }
}
