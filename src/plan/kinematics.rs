//! Finger-centre kinematics and roll geometry (see the module docs of `plan`).

use crate::model::{ContactSet, Vec2};
use crate::store::Meta;

/// Geometry the planner and the validator share: finger centres, roll rotations and costs.
#[derive(Clone, Debug)]
pub struct Kinematics {
    /// q_i = p_i + r ν_i − o, the finger centre in the object frame relative to o.
    pub q: Vec<Vec2>,
    /// Outward normals.
    pub normal: Vec<Vec2>,
    /// Arc lengths.
    pub s: Vec<f64>,
    /// Perimeter.
    pub perimeter: f64,
    /// Finger radius.
    pub radius: f64,
    /// The object's rotation centre o (the area centroid), fixed in the world.
    pub origin: Vec2,
    /// Torque scale L (max |p_i − o|).
    pub l: f64,
    /// Whether a finger can touch each contact.
    pub reachable: Vec<bool>,
}

/// Rotate `v` by `theta`.
pub fn rot(v: Vec2, theta: f64) -> Vec2 {
    let (s, c) = theta.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

impl Kinematics {
    /// Kinematics of `contacts` for fingers of radius `radius`, about the contacts' own frame
    /// (area centroid and L, [`ContactSet::frame`]).
    pub fn new(contacts: &ContactSet, radius: f64) -> Self {
        let (origin, l) = contacts.frame();
        Self::with_frame(contacts, radius, origin, l)
    }

    /// Kinematics of the contact set a planar map file embeds, about the o and L stored with
    /// it; an error for a solid's file.
    pub fn of_map(meta: &Meta) -> crate::Result<Self> {
        let planar = meta.planar("the planner")?;
        Ok(Self::with_frame(&planar.contacts.to_set(), planar.params.radius, planar.origin, meta.torque_scale))
    }

    /// Kinematics about the given torque reference `origin` and scale `l`.
    pub fn with_frame(contacts: &ContactSet, radius: f64, origin: Vec2, l: f64) -> Self {
        let q = contacts.contacts.iter().map(|c| c.p + c.normal * radius - origin).collect();
        Kinematics {
            q,
            normal: contacts.contacts.iter().map(|c| c.normal).collect(),
            s: contacts.contacts.iter().map(|c| c.s).collect(),
            perimeter: contacts.perimeter,
            radius,
            origin,
            l,
            reachable: contacts.contacts.iter().map(|c| c.reachable).collect(),
        }
    }

    /// Number of contacts.
    pub fn n(&self) -> usize {
        self.q.len()
    }

    /// Contact index one sample from `i` in direction `d` (±1), cyclically.
    pub fn step(&self, i: u32, d: i32) -> u32 {
        let n = self.n() as i64;
        ((i as i64 + d as i64).rem_euclid(n)) as u32
    }

    /// Whether finger `i` rolling one sample in direction `d` alone would turn the object the
    /// usual way for `d` (by −d·(Δs/r + δφ) with Δs/r + δφ > 0). Not so only where the contour
    /// bends inwards more tightly than the finger between two samples; the planner does not
    /// take a roll with such a finger in it ([`Self::forward_roll`]).
    pub fn turns_forward(&self, i: u32, d: i32) -> bool {
        forward(self.roll_turn(i, d), d)
    }

    /// The rotation one finger at `i` rolling one sample in direction `d` would give.
    pub fn roll_turn(&self, i: u32, d: i32) -> f64 {
        let j = self.step(i, d);
        let (a, b) = (i as usize, j as usize);
        let ds = if d > 0 { self.s[b] - self.s[a] } else { self.s[a] - self.s[b] };
        let ds = ds.rem_euclid(self.perimeter);
        let (u, v) = (self.normal[a], self.normal[b]);
        let turn = (u.x * v.y - u.y * v.x).atan2(u.dot(&v)) * d as f64;
        -(d as f64) * (ds / self.radius + turn)
    }

    /// World position of a finger at contact `i` with the object turned by `theta` (o at 0).
    pub fn centre(&self, i: u32, theta: f64) -> Vec2 {
        rot(self.q[i as usize], theta)
    }

    /// Where a finger lifted from contact `i` at rotation `theta` is parked: r further out.
    pub fn lifted(&self, i: u32, theta: f64) -> Vec2 {
        self.centre(i, theta) + rot(self.normal[i as usize], theta) * self.radius
    }

    /// The initial parking place of finger `f` (0-based) of `fingers`.
    pub fn home(&self, f: usize, fingers: usize) -> Vec2 {
        let a = std::f64::consts::TAU * f as f64 / fingers as f64 + std::f64::consts::FRAC_PI_2;
        Vec2::new(a.cos(), a.sin()) * (self.l + 3.0 * self.radius)
    }

    /// A roll of all `contacts` by `d` at rotation `theta`: (mean Δθ, slip, cost, new contacts).
    pub fn roll(&self, contacts: &[u32], d: i32, theta: f64) -> (f64, f64, f64, Vec<u32>) {
        let turns: Vec<f64> = contacts.iter().map(|&i| self.roll_turn(i, d)).collect();
        self.roll_by(contacts, &turns, d, theta)
    }

    /// [`Self::roll`] as the planner takes it: `None` if a finger in it counter-turns (the
    /// fingers would disagree on the direction of rotation: not a roll without sliding), so
    /// every roll searched turns the object by the mean of turns of one sign.
    pub fn forward_roll(&self, contacts: &[u32], d: i32, theta: f64) -> Option<(f64, f64, f64, Vec<u32>)> {
        let turns: Vec<f64> = contacts.iter().map(|&i| self.roll_turn(i, d)).collect();
        turns.iter().all(|&t| forward(t, d)).then(|| self.roll_by(contacts, &turns, d, theta))
    }

    fn roll_by(&self, contacts: &[u32], turns: &[f64], d: i32, theta: f64) -> (f64, f64, f64, Vec<u32>) {
        let mean = turns.iter().sum::<f64>() / turns.len() as f64;
        let slip = turns.iter().map(|t| (t - mean).abs()).fold(0.0, f64::max);
        let next: Vec<u32> = contacts.iter().map(|&i| self.step(i, d)).collect();
        let cost = contacts
            .iter()
            .zip(&next)
            .map(|(&i, &j)| (self.centre(j, theta + mean) - self.centre(i, theta)).norm())
            .sum();
        (mean, slip, cost, next)
    }

    /// Roll moves a finger can make: both ends reachable.
    fn roll_moves(&self) -> impl Iterator<Item = (u32, i32)> + '_ {
        (0..self.n() as u32)
            .flat_map(|i| [(i, 1), (i, -1)])
            .filter(|&(i, d)| self.reachable[i as usize] && self.reachable[self.step(i, d) as usize])
    }

    /// The median turn of a roll move: the search's scale for rotation. (The smallest turn can
    /// be nearly zero where a concavity's radius nears r.)
    pub fn median_turn(&self) -> f64 {
        let mut t: Vec<f64> = self.roll_moves().map(|(i, d)| self.roll_turn(i, d).abs()).collect();
        t.sort_by(f64::total_cmp);
        t.get(t.len() / 2).map_or(2e-3, |&m| m)
    }
}

/// Whether a one-finger turn `t` of a roll in direction `d` has the usual sign, −d.
pub(super) fn forward(t: f64, d: i32) -> bool {
    -(d as f64) * t > 0.0
}
