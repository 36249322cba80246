//! A solid's sampled surface seen orthographically from a fixed direction: one disc per
//! contact, farthest first, shaded by its normal, with a grasp's contacts and finger spheres.

use super::figure::{legend, legend_width, palette, text, title, Area, Drawn, Figure, HPos, Swatch, VPos};
use crate::Result;
use plotters::prelude::*;

/// What the surface picture shows.
pub struct SurfacePicture<'a> {
    /// Title (N, r and the physics).
    pub title: String,
    /// Contact positions.
    pub points: &'a [[f64; 3]],
    /// Outward unit normals.
    pub normals: &'a [[f64; 3]],
    /// Which contacts a finger can reach.
    pub reachable: &'a [bool],
    /// The grasp's contacts, drawn with their finger spheres.
    pub grasp: &'a [usize],
    /// Finger radius.
    pub radius: f64,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let l = dot(v, v).sqrt();
    v.map(|x| x / l)
}

/// Blend `c` towards white: `shade` 1 keeps it, 0 gives white.
fn tint(c: RGBColor, shade: f64) -> RGBColor {
    let f = |b: u8| (255.0 - (255.0 - b as f64) * shade).round() as u8;
    RGBColor(f(c.0), f(c.1), f(c.2))
}

/// Draw the surface picture.
pub fn surface(pic: &SurfacePicture<'_>) -> Result<Figure> {
    let side = 720u32;
    // Towards the viewer w; screen axes u (horizontal, ⟂ z) and v = w × u (up).
    let w = unit([1.0, -1.6, 1.1]);
    let u = unit([-w[1], w[0], 0.0]);
    let v = [w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0]];
    let light = unit([w[0] + 0.3, w[1], w[2] + 0.8]);
    let (points, normals, radius) = (pic.points, pic.normals, pic.radius);
    let centres: Vec<[f64; 3]> =
        pic.grasp.iter().map(|&i| std::array::from_fn(|d| points[i][d] + radius * normals[i][d])).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (p, grow) in points.iter().map(|p| (p, 0.0)).chain(centres.iter().map(|c| (c, radius))) {
        for (d, axis) in [u, v].iter().enumerate() {
            lo[d] = lo[d].min(dot(*p, *axis) - grow);
            hi[d] = hi[d].max(dot(*p, *axis) + grow);
        }
    }
    let margin = 30.0;
    let scale = (side as f64 - 2.0 * margin) / (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
    let at = |p: [f64; 3]| {
        let (x, y) = (dot(p, u) - (lo[0] + hi[0]) / 2.0, dot(p, v) - (lo[1] + hi[1]) / 2.0);
        ((side as f64 / 2.0 + x * scale).round() as i32, (side as f64 / 2.0 - y * scale).round() as i32)
    };
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| dot(points[a], w).total_cmp(&dot(points[b], w)));
    let dot_r = ((side as f64 - 2.0 * margin) / (points.len() as f64).sqrt() / 3.0).clamp(2.0, 7.0);
    let mut entries = vec![(Swatch::Fill(palette::BLUE), "contact (shaded by normal)".to_string())];
    if pic.reachable.contains(&false) {
        entries.push((Swatch::Fill(palette::ORANGE), "unreachable contact".into()));
    }
    if !pic.grasp.is_empty() {
        entries.push((Swatch::Ring(palette::VERMILLION), "grasp: contacts, finger spheres".into()));
    }
    Figure::draw(side + 20 + legend_width(&entries), side + 44, |root: &Area<'_>| -> Drawn {
        title(root, &pic.title)?;
        let (plot, side_area) = root.margin(44, 0, 0, 0).split_horizontally(side);
        for i in order {
            let facing = dot(normals[i], w);
            let shade = if facing < 0.0 { 0.25 } else { 0.35 + 0.65 * dot(normals[i], light).max(0.0) };
            let base = if pic.reachable[i] { palette::BLUE } else { palette::ORANGE };
            let r = if facing < 0.0 { dot_r * 0.6 } else { dot_r };
            plot.draw(&Circle::new(at(points[i]), r.round().max(1.0) as i32, tint(base, shade).filled()))?;
        }
        let label = text(14.0, HPos::Left, VPos::Center);
        for (k, &i) in pic.grasp.iter().enumerate() {
            plot.draw(&Circle::new(at(points[i]), (dot_r + 2.0) as i32, palette::VERMILLION.filled()))?;
            let (cx, cy) = at(centres[k]);
            let rr = (radius * scale).round() as i32;
            plot.draw(&Circle::new((cx, cy), rr, palette::VERMILLION.stroke_width(2)))?;
            plot.draw(&Text::new(i.to_string(), (cx + rr + 4, cy), label.clone()))?;
        }
        legend(&side_area.margin(8, 0, 8, 0), &entries)
    })
}
