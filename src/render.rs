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

/// Most frames [`plan_frames`] draws (about 0.5 MB each, all held for the contact sheet).
pub const MAX_FRAMES: usize = 200;

/// Plan pictures like the paper's Figs. 9–16: the object outline in its rotated pose, fingers as
/// discs with their labels, the acting finger highlighted; one frame per key step (the start,
/// every place and remove, and the end of every run of rolls). A plan with more key steps than
/// [`MAX_FRAMES`] gets every few of them, evenly spaced, and its last; also returned: how many
/// key steps the plan has.
pub fn plan_frames(
    contacts: &crate::model::ContactSet,
    kin: &crate::plan::Kinematics,
    plan: &crate::plan::Plan,
) -> (Vec<(String, RgbImage)>, usize) {
    use crate::plan::Action;
    let keys = (0..plan.steps.len()).filter(|&k| key_step(plan, k)).count();
    let every = keys.div_ceil(MAX_FRAMES - 1).max(1);
    let mut key = 0;
    let canvas = PlanCanvas::new(contacts, kin);
    let mut at: Vec<Option<u32>> = vec![None; plan.fingers + 1];
    for c in &plan.start {
        at[c.finger] = Some(c.index);
    }
    let mut frames = vec![("start".to_string(), canvas.draw("start, theta = 0.0", &at, 0.0, None))];
    for (k, st) in plan.steps.iter().enumerate() {
        for (f, slot) in at.iter_mut().enumerate().skip(1) {
            *slot = st.contacts.iter().find(|c| c.finger == f).map(|c| c.index);
        }
        if !key_step(plan, k) {
            continue;
        }
        key += 1;
        if key % every != 0 && key != keys {
            continue;
        }
        let theta = st.theta_deg.to_radians();
        let what = match st.action {
            Action::Roll => "rolled".to_string(),
            a => format!("{a} finger {}", st.finger.unwrap_or(0)),
        };
        let title = format!("{}: {what}, theta = {:.1}", k + 1, st.theta_deg);
        let acting = if st.action == Action::Place { st.finger } else { None };
        let mut img = canvas.draw(&title, &at, theta, acting);
        if st.action == Action::Remove {
            // Show where the finger lifted off, hollow.
            if let Some(i) = st.finger.and_then(|f| lifted_from(plan, k, f)) {
                canvas.hollow_finger(&mut img, i, theta);
            }
        }
        frames.push((format!("step-{:03}", k + 1), img));
    }
    (frames, keys)
}

/// Whether step `k` gets a picture: every place and remove, and the last roll of a run.
fn key_step(plan: &crate::plan::Plan, k: usize) -> bool {
    use crate::plan::Action;
    plan.steps[k].action != Action::Roll || plan.steps.get(k + 1).is_none_or(|n| n.action != Action::Roll)
}

/// The contact finger `f` touched before step `k` (which removes it).
fn lifted_from(plan: &crate::plan::Plan, k: usize, f: usize) -> Option<u32> {
    let before = plan.steps[..k].iter().rev().find_map(|s| s.contacts.iter().find(|c| c.finger == f));
    before.or_else(|| plan.start.iter().find(|c| c.finger == f)).map(|c| c.index)
}

/// One plan picture's frame: the object about its centroid, fingers as discs, in pixels.
struct PlanCanvas<'a> {
    kin: &'a crate::plan::Kinematics,
    outline: Vec<crate::model::Vec2>,
    size: u32,
    scale: f64,
}

impl<'a> PlanCanvas<'a> {
    fn new(contacts: &crate::model::ContactSet, kin: &'a crate::plan::Kinematics) -> Self {
        let size = 420u32;
        let scale = 0.5 * (size as f64 - 40.0) / (kin.l + 3.0 * kin.radius);
        let outline = contacts.contacts.iter().map(|c| c.p - kin.origin).collect();
        PlanCanvas { kin, outline, size, scale }
    }

    fn to_px(&self, v: crate::model::Vec2) -> (f64, f64) {
        let half = self.size as f64 / 2.0;
        (half + v.x * self.scale, half + 10.0 - v.y * self.scale)
    }

    /// The object turned by `theta` with the fingers `at` (index = finger label), `acting`
    /// highlighted.
    fn draw(&self, title: &str, at: &[Option<u32>], theta: f64, acting: Option<usize>) -> RgbImage {
        let mut img = RgbImage::from_pixel(self.size, self.size, WHITE);
        let pts: Vec<(f64, f64)> = self.outline.iter().map(|p| self.to_px(crate::plan::rotate(*p, theta))).collect();
        fill_polygon(&mut img, &pts, Rgb([210, 215, 225]));
        for i in 0..pts.len() {
            line(&mut img, pts[i], pts[(i + 1) % pts.len()], BLACK);
        }
        for (f, c) in at.iter().enumerate().skip(1) {
            if let Some(i) = c {
                let (x, y) = self.to_px(self.kin.centre(*i, theta));
                let colour = if acting == Some(f) { MARK } else { MEMBER };
                disc(&mut img, x, y, self.kin.radius * self.scale, colour);
                text(&mut img, (x - 3.0).max(0.0) as u32, (y - 4.0).max(0.0) as u32, &f.to_string());
            }
        }
        text(&mut img, 6, 6, title);
        img
    }

    /// A hollow finger at contact `i`: where a removed finger was.
    fn hollow_finger(&self, img: &mut RgbImage, i: u32, theta: f64) {
        let (x, y) = self.to_px(self.kin.centre(i, theta));
        circle(img, x, y, self.kin.radius * self.scale, MARK);
    }
}

/// Tile frames into one contact sheet, four per row.
pub fn contact_sheet(frames: &[(String, RgbImage)]) -> RgbImage {
    let cols = 4.min(frames.len().max(1)) as u32;
    let rows = (frames.len() as u32).div_ceil(cols).max(1);
    let (w, h) = frames.first().map_or((1, 1), |f| (f.1.width(), f.1.height()));
    let mut sheet = RgbImage::from_pixel(cols * w, rows * h, WHITE);
    for (i, (_, img)) in frames.iter().enumerate() {
        image::imageops::replace(&mut sheet, img, ((i as u32 % cols) * w) as i64, ((i as u32 / cols) * h) as i64);
    }
    sheet
}

fn put(img: &mut RgbImage, x: i64, y: i64, c: Rgb<u8>) {
    if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
        img.put_pixel(x as u32, y as u32, c);
    }
}

fn line(img: &mut RgbImage, a: (f64, f64), b: (f64, f64), c: Rgb<u8>) {
    let steps = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
    for s in 0..=steps {
        let t = s as f64 / steps as f64;
        put(img, (a.0 + (b.0 - a.0) * t).round() as i64, (a.1 + (b.1 - a.1) * t).round() as i64, c);
    }
}

fn disc(img: &mut RgbImage, x: f64, y: f64, r: f64, c: Rgb<u8>) {
    let r = r.max(2.0);
    for dy in -(r.ceil() as i64)..=(r.ceil() as i64) {
        for dx in -(r.ceil() as i64)..=(r.ceil() as i64) {
            if ((dx * dx + dy * dy) as f64) <= r * r {
                put(img, x.round() as i64 + dx, y.round() as i64 + dy, c);
            }
        }
    }
}

fn circle(img: &mut RgbImage, x: f64, y: f64, r: f64, c: Rgb<u8>) {
    let n = (r * 8.0).ceil().max(16.0) as usize;
    for k in 0..n {
        let (a, b) = (std::f64::consts::TAU * k as f64 / n as f64, std::f64::consts::TAU * (k + 1) as f64 / n as f64);
        line(img, (x + r * a.cos(), y + r * a.sin()), (x + r * b.cos(), y + r * b.sin()), c);
    }
}

/// Even-odd scanline fill.
fn fill_polygon(img: &mut RgbImage, pts: &[(f64, f64)], c: Rgb<u8>) {
    for y in 0..img.height() {
        let yc = y as f64 + 0.5;
        let mut xs: Vec<f64> = Vec::new();
        for i in 0..pts.len() {
            let (a, b) = (pts[i], pts[(i + 1) % pts.len()]);
            if (a.1 <= yc) != (b.1 <= yc) {
                xs.push(a.0 + (yc - a.1) / (b.1 - a.1) * (b.0 - a.0));
            }
        }
        xs.sort_by(f64::total_cmp);
        for pair in xs.chunks(2) {
            if let [x0, x1] = pair {
                for x in x0.round() as i64..x1.round() as i64 {
                    put(img, x, y as i64, c);
                }
            }
        }
    }
}

/// A line plot of several series against `xs`, each scaled to its own maximum (the legend gives
/// the maxima), like the paper's count charts.
pub fn line_plot(title: &str, xlabel: &str, xs: &[f64], series: &[(String, Vec<f64>)]) -> RgbImage {
    let (w, h) = (720u32, 420u32);
    let (left, right, top, bottom) = (70.0, 20.0, 40.0, 50.0);
    let mut img = RgbImage::from_pixel(w, h, WHITE);
    let colours = [Rgb([31, 78, 160]), Rgb([200, 30, 30]), Rgb([20, 140, 60]), Rgb([120, 60, 160])];
    let (x0, x1) =
        (xs.iter().cloned().fold(f64::INFINITY, f64::min), xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max));
    let span = if x1 > x0 { x1 - x0 } else { 1.0 };
    let px = |x: f64| left + (x - x0) / span * (w as f64 - left - right);
    let py = |f: f64| h as f64 - bottom - f * (h as f64 - top - bottom);
    line(&mut img, (left, py(0.0)), (w as f64 - right, py(0.0)), BLACK);
    line(&mut img, (left, py(0.0)), (left, py(1.0)), BLACK);
    for k in 0..=4 {
        let x = x0 + span * k as f64 / 4.0;
        let label = format!("{x:.2}");
        text(&mut img, (px(x) - 4.0 * label.len() as f64).max(0.0) as u32, (py(0.0) + 8.0) as u32, &label);
        let f = k as f64 / 4.0;
        text(&mut img, 8, (py(f) - 4.0) as u32, &format!("{:.0}%", 100.0 * f));
    }
    text(&mut img, (w / 2) - 40, h - 20, xlabel);
    text(&mut img, left as u32, 12, title);
    for (s, (name, ys)) in series.iter().enumerate() {
        let c = colours[s % colours.len()];
        let max = ys.iter().cloned().fold(0.0, f64::max);
        let pts: Vec<(f64, f64)> = xs.iter().zip(ys).map(|(&x, &y)| (px(x), py(y / max.max(1.0)))).collect();
        for p in pts.windows(2) {
            line(&mut img, p[0], p[1], c);
        }
        for &(x, y) in &pts {
            disc(&mut img, x, y, 2.5, c);
        }
        let legend = format!("{name} (max {max:.0})");
        let ly = top as u32 + 14 * s as u32;
        disc(&mut img, w as f64 - 230.0, ly as f64 + 4.0, 3.0, c);
        text(&mut img, w - 220, ly, &legend);
    }
    img
}

/// A solid's sampled surface, seen orthographically from a fixed direction: one disc per
/// contact, farthest first, shaded by its normal (the far side dimmed, unreachable contacts
/// orange), the contacts of `grasp` in red with their finger spheres of `radius` outlined.
pub fn surface(
    title: &str,
    points: &[[f64; 3]],
    normals: &[[f64; 3]],
    reachable: &[bool],
    grasp: &[usize],
    radius: f64,
) -> RgbImage {
    let side = 640u32;
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let unit = |v: [f64; 3]| {
        let l = dot(v, v).sqrt();
        v.map(|x| x / l)
    };
    // Towards the viewer w; screen axes u (horizontal, ⟂ z) and v = w × u (up).
    let w = unit([1.0, -1.6, 1.1]);
    let u = unit([-w[1], w[0], 0.0]);
    let v = [w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0]];
    let light = unit([w[0] + 0.3, w[1], w[2] + 0.8]);
    let centres: Vec<[f64; 3]> =
        grasp.iter().map(|&i| std::array::from_fn(|d| points[i][d] + radius * normals[i][d])).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let extents = points.iter().map(|p| (p, 0.0)).chain(centres.iter().map(|c| (c, radius)));
    for (p, grow) in extents {
        for (d, axis) in [u, v].iter().enumerate() {
            lo[d] = lo[d].min(dot(*p, *axis) - grow);
            hi[d] = hi[d].max(dot(*p, *axis) + grow);
        }
    }
    let margin = 40.0;
    let scale = (side as f64 - 2.0 * margin) / (hi[0] - lo[0]).max(hi[1] - lo[1]).max(f64::MIN_POSITIVE);
    let at = |p: [f64; 3]| {
        let (x, y) = (dot(p, u) - (lo[0] + hi[0]) / 2.0, dot(p, v) - (lo[1] + hi[1]) / 2.0);
        (side as f64 / 2.0 + x * scale, side as f64 / 2.0 + 10.0 - y * scale)
    };
    let mut img = RgbImage::from_pixel(side, side, WHITE);
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| dot(points[a], w).total_cmp(&dot(points[b], w)));
    let spacing = ((side as f64 - 2.0 * margin) / (points.len() as f64).sqrt() / 3.0).clamp(2.0, 6.0);
    for i in order {
        let facing = dot(normals[i], w);
        let shade = if facing < 0.0 { 0.25 } else { 0.35 + 0.65 * dot(normals[i], light).max(0.0) };
        let base = if reachable[i] { [70.0, 110.0, 190.0] } else { [230.0, 140.0, 40.0] };
        let c = base.map(|b| (255.0 - (255.0 - b) * shade).round() as u8);
        let (x, y) = at(points[i]);
        disc(&mut img, x, y, if facing < 0.0 { spacing * 0.6 } else { spacing }, Rgb(c));
    }
    for (k, &i) in grasp.iter().enumerate() {
        let (x, y) = at(points[i]);
        disc(&mut img, x, y, spacing + 1.5, MARK);
        let (cx, cy) = at(centres[k]);
        circle(&mut img, cx, cy, radius * scale, MARK);
        text(&mut img, (cx + radius * scale + 4.0).max(0.0) as u32, cy.max(0.0) as u32, &format!("{}", i));
    }
    text(&mut img, 12, 12, title);
    text(&mut img, 12, side - 20, "blue: contacts (shaded by normal), orange: unreachable, red: the grasp");
    img
}
