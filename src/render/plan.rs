//! Plan pictures like the paper's Figs. 9–16: the object in its rotated pose with the fingers
//! as discs, one picture per key step and a contact sheet of them; the finger-centre trails of
//! the whole plan; and an animated GIF of the object turning, one frame per step with the rolls
//! interpolated.

use super::figure::{legend, palette, text, title, Area, Drawn, Figure, HPos, Swatch, VPos};
use crate::model::{ContactSet, Vec2};
use crate::plan::{rotate, Action, FingerContact, Kinematics, Plan};
use crate::Result;
use plotters::prelude::*;
use std::io::Write;

/// Most key-step pictures (a longer plan gets every few of its key steps, evenly spaced).
const MAX_FRAMES: usize = 200;

/// Most animation frames: rolls are interpolated while the plan is short, and sampled (every
/// few rolls, and the last of every run) when it is long.
const MAX_ANIMATION_FRAMES: usize = 480;

/// How long a roll lasts in the animation, ms.
const ROLL_MS: f64 = 160.0;

/// How long a place or remove is held, ms.
const HOLD_MS: f64 = 700.0;

/// The longest the rolls, and the places and removes, of a plan last in the animation, ms: a
/// long plan is sped up to fit.
const FILM_MS: f64 = 30_000.0;

/// The shortest a frame is shown, ms (viewers play shorter GIF delays slower, not faster).
const MIN_FRAME_MS: f64 = 20.0;

/// Most key steps on the contact sheet (evenly spaced), so that it stays one picture.
const SHEET_TILES: usize = 40;

/// Side of one picture, pixels.
const FRAME: u32 = 480;

/// How a finger is drawn.
#[derive(Clone, Copy, PartialEq)]
enum Look {
    Touching,
    /// Just placed: ringed.
    Placed,
    /// Just lifted off: hollow, where it touched.
    Lifted,
}

/// A finger in one picture: its label, centre in the object frame, and look.
#[derive(Clone, Copy)]
struct Finger {
    label: usize,
    q: Vec2,
    look: Look,
}

/// One picture of the plan.
struct Pose {
    title: String,
    theta: f64,
    fingers: Vec<Finger>,
}

/// The plan's pictures.
pub struct PlanPictures<'a> {
    kin: &'a Kinematics,
    plan: &'a Plan,
    /// Contact positions relative to the rotation centre: the object's outline.
    outline: Vec<Vec2>,
    /// The contact of every finger (index = label) before step 0 and after every step.
    at: Vec<Vec<Option<u32>>>,
}

impl<'a> PlanPictures<'a> {
    /// Pictures of `plan` over the object `contacts` with the planner's kinematics.
    pub fn new(contacts: &ContactSet, kin: &'a Kinematics, plan: &'a Plan) -> Self {
        let outline = contacts.contacts.iter().map(|c| c.p - kin.origin).collect();
        let by_finger = |touching: &[FingerContact]| {
            let mut at = vec![None; plan.fingers + 1];
            for c in touching {
                at[c.finger] = Some(c.index);
            }
            at
        };
        let at = std::iter::once(&plan.start[..]).chain(plan.steps.iter().map(|s| &s.contacts[..])).map(by_finger);
        PlanPictures { kin, plan, outline, at: at.collect() }
    }

    /// The rotation after `k` steps, radians.
    fn theta(&self, k: usize) -> f64 {
        if k == 0 {
            0.0
        } else {
            self.plan.steps[k - 1].theta_deg.to_radians()
        }
    }

    /// The fingers in contact after `k` steps; the one step `k` placed is ringed, the one it
    /// lifted is drawn hollow where it touched.
    fn fingers(&self, k: usize) -> Vec<Finger> {
        let step = k.checked_sub(1).map(|s| &self.plan.steps[s]);
        let mut out: Vec<Finger> = (1..=self.plan.fingers)
            .filter_map(|f| {
                let look = match step {
                    Some(st) if st.action == Action::Place && st.finger == Some(f) => Look::Placed,
                    _ => Look::Touching,
                };
                self.at[k][f].map(|i| Finger { label: f, q: self.kin.q[i as usize], look })
            })
            .collect();
        if let Some(st) = step.filter(|st| st.action == Action::Remove) {
            if let Some((f, i)) = st.finger.and_then(|f| self.at[k - 1][f].map(|i| (f, i))) {
                out.push(Finger { label: f, q: self.kin.q[i as usize], look: Look::Lifted });
            }
        }
        out
    }

    fn pose(&self, k: usize) -> Pose {
        let what = match k.checked_sub(1).map(|s| &self.plan.steps[s]) {
            None => "start".to_string(),
            Some(st) if st.action == Action::Roll => format!("step {k}: rolled"),
            Some(st) => format!("step {k}: {} finger {}", st.action, st.finger.unwrap_or(0)),
        };
        let theta = self.theta(k);
        Pose { title: format!("{what}, θ = {:.1}°", theta.to_degrees()), theta, fingers: self.fingers(k) }
    }

    /// Whether the state after `k` steps gets a picture: the start, every place and remove,
    /// and the end of every run of rolls.
    fn key(&self, k: usize) -> bool {
        let steps = &self.plan.steps;
        k == 0 || steps[k - 1].action != Action::Roll || steps.get(k).is_none_or(|n| n.action != Action::Roll)
    }

    /// The key steps drawn (at most [`MAX_FRAMES`], evenly spaced, with the last), as file
    /// stems and states; and how many key steps the plan has.
    pub fn key_steps(&self) -> (Vec<(String, usize)>, usize) {
        let keys: Vec<usize> = (0..=self.plan.steps.len()).filter(|&k| self.key(k)).collect();
        let shown = evenly(&keys, MAX_FRAMES);
        // Padded to the plan's length, so that the files sort in step order.
        let digits = self.plan.steps.len().to_string().len().max(3);
        let named = shown
            .into_iter()
            .map(|k| (if k == 0 { "start".into() } else { format!("step-{k:0digits$}") }, k))
            .collect();
        (named, keys.len())
    }

    /// The picture of the state after `k` steps.
    pub fn frame(&self, k: usize) -> Result<Figure> {
        let pose = self.pose(k);
        Figure::draw(FRAME, FRAME, |root| self.draw(root, &pose))
    }

    /// The key steps `ks` (at most [`SHEET_TILES`] of them, evenly spaced) tiled four to a row.
    pub fn sheet(&self, ks: &[usize]) -> Result<Figure> {
        let ks = evenly(ks, SHEET_TILES);
        let cols = ks.len().clamp(1, 4);
        let rows = ks.len().div_ceil(cols).max(1);
        // Long plans get smaller tiles, so that the sheet stays a picture one can open.
        let side = if ks.len() > 16 { FRAME * 2 / 3 } else { FRAME };
        Figure::draw(side * cols as u32, side * rows as u32, |root| {
            for (area, &k) in root.split_evenly((rows, cols)).iter().zip(&ks) {
                self.draw(area, &self.pose(k))?;
            }
            Ok(())
        })
    }

    /// Pixel position of `v` (object frame, relative to o) turned by `theta`, in an area of
    /// side `size`; and the pixels per unit length.
    fn mapping(&self, size: u32) -> impl Fn(Vec2, f64) -> (i32, i32) + '_ {
        let scale = self.scale(size);
        let half = size as f64 / 2.0;
        move |v, theta| {
            let w = rotate(v, theta);
            ((half + w.x * scale).round() as i32, (half + 12.0 - w.y * scale).round() as i32)
        }
    }

    fn scale(&self, size: u32) -> f64 {
        0.5 * (size as f64 - 48.0) / (self.kin.l + 3.0 * self.kin.radius)
    }

    fn draw(&self, area: &Area<'_>, pose: &Pose) -> Drawn {
        let size = area.dim_in_pixel().0;
        let px = self.mapping(size);
        let outline: Vec<(i32, i32)> = self.outline.iter().map(|&p| px(p, pose.theta)).collect();
        area.draw(&Polygon::new(outline.clone(), palette::OBJECT.filled()))?;
        area.draw(&PathElement::new(closed(&outline), BLACK.stroke_width(1)))?;
        // The origin of the arc length, as the paper marks it: shows the turn.
        area.draw(&Circle::new(outline[0], 4, palette::VERMILLION.filled()))?;
        let r = (self.kin.radius * self.scale(size)).max(3.0);
        for f in &pose.fingers {
            self.finger(area, px(f.q, pose.theta), r, f)?;
        }
        area.draw(&Text::new(pose.title.clone(), (8, 6), text(15.0, HPos::Left, VPos::Top)))?;
        area.draw(&Rectangle::new([(0, 0), (size as i32 - 1, size as i32 - 1)], RGBColor(200, 200, 200)))
    }

    fn finger(&self, area: &Area<'_>, at: (i32, i32), r: f64, f: &Finger) -> Drawn {
        let colour = palette::series(f.label - 1);
        let ri = r.round() as i32;
        if f.look == Look::Lifted {
            return area.draw(&Circle::new(at, ri, colour.stroke_width(2)));
        }
        area.draw(&Circle::new(at, ri, colour.filled()))?;
        area.draw(&Circle::new(at, ri, BLACK.stroke_width(1)))?;
        if f.look == Look::Placed {
            area.draw(&Circle::new(at, ri + 4, palette::VERMILLION.stroke_width(3)))?;
        }
        let size = (1.3 * r).clamp(9.0, 16.0);
        let style = text(size, HPos::Center, VPos::Center);
        area.draw(&Text::new(f.label.to_string(), at, style))
    }

    /// The paths of the finger centres over the whole plan, over the start pose (outlined)
    /// and the end pose (filled) of the object; rings where a finger is placed, crosses where
    /// it lifts off.
    pub fn trails(&self) -> Result<Figure> {
        let steps = self.plan.steps.len();
        let touches = |f: usize| self.at.iter().any(|at| at[f].is_some());
        let does = |a: Action| self.plan.steps.iter().any(|s| s.action == a);
        let mut entries: Vec<(Swatch, String)> = (1..=self.plan.fingers)
            .filter(|&f| touches(f))
            .map(|f| (Swatch::Line(palette::series(f - 1), None), format!("finger {f}")))
            .collect();
        if does(Action::Place) {
            entries.push((Swatch::Ring(BLACK), "placed".into()));
        }
        if does(Action::Remove) {
            entries.push((Swatch::Cross(BLACK), "lifted".into()));
        }
        entries.push((Swatch::Line(BLACK, None), "start pose".into()));
        entries.push((Swatch::Fill(palette::OBJECT), "end pose".into()));
        let side = 640;
        let t = &self.plan.totals;
        let heading = format!(
            "{:.1}° in {}: {}, {}, cost {:.1}",
            self.plan.achieved_deg,
            plural(steps, "step"),
            plural(t.rolls, "roll"),
            plural(t.regrasps, "re-grasp"),
            t.cost
        );
        Figure::draw(side + 170, side + 40, |root| {
            title(root, &heading)?;
            let (plot, side_area) = root.margin(40, 0, 0, 0).split_horizontally(side);
            let px = self.mapping(side);
            let end = self.theta(steps);
            let shape = |theta| self.outline.iter().map(|&p| px(p, theta)).collect::<Vec<_>>();
            plot.draw(&Polygon::new(shape(end), palette::OBJECT.filled()))?;
            plot.draw(&PathElement::new(closed(&shape(end)), RGBColor(120, 120, 120).stroke_width(1)))?;
            plot.draw(&PathElement::new(closed(&shape(0.0)), BLACK.stroke_width(1)))?;
            for f in 1..=self.plan.fingers {
                self.trail(&plot, f, &px)?;
            }
            legend(&side_area.margin(16, 0, 8, 0), &entries)
        })
    }

    /// Finger `f`'s path, one polyline per stay in contact, rolls followed along their arcs.
    fn trail(&self, area: &Area<'_>, f: usize, px: &impl Fn(Vec2, f64) -> (i32, i32)) -> Drawn {
        let colour = palette::series(f - 1);
        let mut path: Vec<(i32, i32)> = Vec::new();
        for k in 0..self.at.len() {
            let Some(i) = self.at[k][f] else {
                continue;
            };
            let q = self.kin.q[i as usize];
            match k.checked_sub(1).and_then(|p| self.at[p][f]) {
                // A step that moved it (not another finger's place or remove), along its arc.
                Some(j) if j != i || self.theta(k - 1) != self.theta(k) => {
                    path.extend((1..=6).map(|s| {
                        let (q, theta) = self.rolling(k, j, i, s as f64 / 6.0);
                        px(q, theta)
                    }));
                }
                Some(_) => {}
                None => {
                    if k > 0 {
                        area.draw(&Circle::new(px(q, self.theta(k)), 6, BLACK.stroke_width(2)))?;
                    }
                    path = vec![px(q, self.theta(k))];
                }
            }
            let leaves = self.at.get(k + 1).is_none_or(|next| next[f].is_none());
            if leaves {
                // A stay without a roll is a point: its ring and cross show it.
                if path.len() > 1 {
                    area.draw(&PathElement::new(std::mem::take(&mut path), colour.stroke_width(2)))?;
                }
                if k + 1 < self.at.len() {
                    let (x, y) = px(q, self.theta(k));
                    area.draw(&Cross::new((x, y), 6, BLACK.stroke_width(2)))?;
                }
            }
        }
        Ok(())
    }

    /// Write the animated GIF to `out`, calling `check` between frames (to stop on a signal);
    /// returns the number of frames.
    pub fn animation(&self, out: impl Write, check: &dyn Fn() -> Result<()>) -> Result<usize> {
        use image::codecs::gif::{GifEncoder, Repeat};
        use image::{Delay, Frame};
        let mut gif = GifEncoder::new_with_speed(out, 20);
        gif.set_repeat(Repeat::Infinite).map_err(super::figure::failed)?;
        let mut frames = 0;
        for (pose, ms) in self.animation_poses() {
            check()?;
            let img = Figure::draw(FRAME, FRAME, |root| self.draw(root, &pose))?.rgba(1.0)?;
            gif.encode_frame(Frame::from_parts(img, 0, 0, Delay::from_numer_denom_ms(ms, 1)))
                .map_err(super::figure::failed)?;
            frames += 1;
        }
        Ok(frames)
    }

    /// The animation's poses and how long each is shown, ms. A roll lasts [`ROLL_MS`] and a
    /// place or remove is held [`HOLD_MS`], both less in a long plan so that each kind lasts at
    /// most [`FILM_MS`]; the start and the end are held 1.2 and 1.5 s. Rolls are interpolated
    /// (up to three poses between two contacts) while the frames fit [`MAX_ANIMATION_FRAMES`];
    /// beyond, a frame stands for several rolls, and beyond that only key steps are shown,
    /// evenly spaced.
    fn animation_poses(&self) -> Vec<(Pose, u32)> {
        let steps = &self.plan.steps;
        let rolls = steps.iter().filter(|s| s.action == Action::Roll).count();
        let keys: Vec<usize> = (1..=steps.len()).filter(|&k| self.key(k)).collect();
        let per_roll = (FILM_MS / rolls.max(1) as f64).min(ROLL_MS);
        let budget = MAX_ANIMATION_FRAMES - 1;
        let hold = (FILM_MS / keys.len().min(budget).max(1) as f64).clamp(MIN_FRAME_MS, HOLD_MS);
        let frame = |v: f64| v.max(MIN_FRAME_MS).round() as u32;
        // The end is held longer than any step.
        let ms = |k: usize, v: f64| if k == steps.len() { 1500 } else { frame(v) };
        let mut out = vec![(self.pose(0), 1200)];
        if keys.len() > budget {
            out.extend(evenly(&keys, budget).into_iter().map(|k| (self.pose(k), ms(k, hold))));
            return out;
        }
        let others = steps.len() - rolls;
        // Poses per roll (the last is the rolled state itself), each shown MIN_FRAME_MS at least.
        let fit = budget.saturating_sub(others) / rolls.max(1);
        let sub = fit.min(4).min((per_roll / MIN_FRAME_MS) as usize).max(1);
        // Every roll shown, or one frame every `stride` rolls and every key step.
        let free = budget - keys.len();
        let stride = match free {
            _ if others + rolls <= budget => 1,
            0 => usize::MAX,
            _ => rolls.div_ceil(free).max(2),
        };
        let (mut roll, mut pending) = (0, 0);
        for k in 1..=steps.len() {
            if steps[k - 1].action != Action::Roll {
                out.push((self.pose(k), ms(k, hold)));
                continue;
            }
            roll += 1;
            pending += 1;
            if stride > 1 && roll % stride != 0 && !self.key(k) {
                continue;
            }
            let sub = if stride > 1 { 1 } else { sub };
            let each = per_roll * pending as f64 / sub as f64;
            for s in 1..sub {
                out.push((self.between(k, s as f64 / sub as f64), frame(each)));
            }
            out.push((self.pose(k), ms(k, each)));
            pending = 0;
        }
        out
    }

    /// Part way (`t` in 0..1) through step `k`, a finger rolling from contact `from` to `to`:
    /// its centre in the object frame and the object's rotation, both interpolated linearly.
    fn rolling(&self, k: usize, from: u32, to: u32, t: f64) -> (Vec2, f64) {
        let (qa, qb) = (self.kin.q[from as usize], self.kin.q[to as usize]);
        (qa + (qb - qa) * t, self.turning(k, t))
    }

    /// The object's rotation part way (`t` in 0..1) through step `k`.
    fn turning(&self, k: usize, t: f64) -> f64 {
        let (t0, t1) = (self.theta(k - 1), self.theta(k));
        t0 + (t1 - t0) * t
    }

    /// Part way (`t` in 0..1) through roll step `k`: θ and every rolling finger interpolated.
    fn between(&self, k: usize, t: f64) -> Pose {
        let theta = self.turning(k, t);
        let fingers = (1..=self.plan.fingers)
            .filter_map(|f| {
                let q = self.rolling(k, self.at[k - 1][f]?, self.at[k][f]?, t).0;
                Some(Finger { label: f, q, look: Look::Touching })
            })
            .collect();
        Pose { title: format!("step {k}: rolling, θ = {:.1}°", theta.to_degrees()), theta, fingers }
    }
}

/// "1 roll", "2 rolls".
fn plural(n: usize, what: &str) -> String {
    format!("{n} {what}{}", if n == 1 { "" } else { "s" })
}

/// At most `most` of `items`, evenly spaced, with the first and the last.
fn evenly(items: &[usize], most: usize) -> Vec<usize> {
    if items.len() <= most {
        return items.to_vec();
    }
    (0..most).map(|i| items[i * (items.len() - 1) / (most - 1)]).collect()
}

fn closed(pts: &[(i32, i32)]) -> Vec<(i32, i32)> {
    pts.iter().copied().chain(pts.first().copied()).collect()
}
