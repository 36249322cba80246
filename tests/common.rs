//! Helpers shared by the integration tests: random parts, whole-map generation, and an
//! independent LP oracle (microlp) for the map definitions.

use gaitmap::backend::{Backend, Reference};
use gaitmap::index::MapId;
use gaitmap::model::{shape::Shape, AdhesionModel, ContactSet, Params, Problem};
use microlp::{ComparisonOp, OptimizationDirection};
use std::collections::BTreeMap;

/// A random star-shaped part (Fourier contour, possibly non-convex) sampled at `n` points.
pub(crate) fn random_part(rng: &mut fastrand::Rng, n: usize, radius: f64) -> ContactSet {
    let r = 30.0 + 40.0 * rng.f64();
    let harmonics = 1 + rng.usize(..5);
    let mut spec = format!("fourier:{r}");
    for _ in 0..harmonics {
        let amp = 0.25 / harmonics as f64;
        spec += &format!(",{},{}", amp * (2.0 * rng.f64() - 1.0), amp * (2.0 * rng.f64() - 1.0));
    }
    Shape::parse(&spec).unwrap().sample(n, radius).unwrap()
}

/// Random physics parameters; `adhesion` and `wext` toggle those terms.
pub(crate) fn random_params(rng: &mut fastrand::Rng, adhesion: bool, wext: bool) -> Params {
    Params {
        mu: [0.05, 0.2, 0.3, 0.6, 1.0, 1.5][rng.usize(..6)] * (0.8 + 0.4 * rng.f64()),
        pull_off: if adhesion { 0.1 + 5.0 * rng.f64() } else { 0.0 },
        adhesion_model: if rng.bool() { AdhesionModel::Exact } else { AdhesionModel::Eq7 },
        wext: if wext {
            [2.0 * rng.f64() - 1.0, 2.0 * rng.f64() - 1.0, 20.0 * (2.0 * rng.f64() - 1.0)]
        } else {
            [0.0; 3]
        },
        radius: 3.0 + 4.0 * rng.f64(),
    }
}

/// Every map of `fingers` fingers, by the reference backend.
pub(crate) fn all_maps(problem: &Problem, fingers: usize) -> BTreeMap<MapId, Vec<u32>> {
    all_maps_with(&Reference, problem, fingers)
}

/// Every map of `fingers` fingers, by `backend`.
pub(crate) fn all_maps_with(backend: &dyn Backend, problem: &Problem, fingers: usize) -> BTreeMap<MapId, Vec<u32>> {
    let filler = backend.prepare(problem.into()).unwrap();
    MapId::all_for(fingers)
        .into_iter()
        .map(|id| {
            let mut words = vec![0u32; id.word_count(problem.n()).unwrap() as usize];
            filler.fill(id, 0, &mut words).unwrap();
            (id, words)
        })
        .collect()
}

/// Members of a word array.
pub(crate) fn count(words: &[u32]) -> u64 {
    words.iter().map(|w| w.count_ones() as u64).sum()
}

/// An independent oracle for the map definitions of SPEC §1: wrenches rebuilt from the raw
/// contacts, membership as an LP solved by microlp. It shares no code with gaitmap's model.
pub(crate) struct Oracle<'a> {
    contacts: &'a ContactSet,
    params: Params,
    origin: [f64; 2],
    l: f64,
}

impl<'a> Oracle<'a> {
    /// Oracle for a contact set and parameters (o = area centroid, L = max |p − o|).
    pub(crate) fn new(contacts: &'a ContactSet, params: Params) -> Self {
        let pts: Vec<[f64; 2]> = contacts.contacts.iter().map(|c| [c.p.x, c.p.y]).collect();
        let (mut a, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for i in 0..pts.len() {
            let (p, q) = (pts[i], pts[(i + 1) % pts.len()]);
            let cr = p[0] * q[1] - q[0] * p[1];
            a += cr;
            cx += (p[0] + q[0]) * cr;
            cy += (p[1] + q[1]) * cr;
        }
        let origin = [cx / (3.0 * a), cy / (3.0 * a)];
        let l =
            pts.iter().map(|p| ((p[0] - origin[0]).powi(2) + (p[1] - origin[1]).powi(2)).sqrt()).fold(0.0, f64::max);
        Oracle { contacts, params, origin, l }
    }

    fn wrench(&self, i: u32, f: [f64; 2]) -> [f64; 3] {
        let c = &self.contacts.contacts[i as usize];
        let r = [c.p.x - self.origin[0], c.p.y - self.origin[1]];
        [f[0], f[1], (r[0] * f[1] - r[1] * f[0]) / self.l]
    }

    fn push(&self, i: u32) -> [f64; 3] {
        let c = &self.contacts.contacts[i as usize];
        self.wrench(i, [-c.normal.x, -c.normal.y])
    }

    fn feasible(&self, t: &[u32]) -> bool {
        let r = self.params.radius;
        let c = |i: u32| {
            let c = &self.contacts.contacts[i as usize];
            (c.p.x + r * c.normal.x, c.p.y + r * c.normal.y, c.reachable)
        };
        t.iter().all(|&i| c(i).2)
            && (0..t.len()).all(|a| {
                (a + 1..t.len()).all(|b| {
                    let (p, q) = (c(t[a]), c(t[b]));
                    t[a] != t[b] && (p.0 - q.0).powi(2) + (p.1 - q.1).powi(2) >= 4.0 * r * r * (1.0 - 1e-12)
                })
            })
    }

    /// Is there α ≥ 0 (Σα = 1 when b = 0) with Σ α G e± = b over the contacts of `tuple`?
    fn lp(&self, tuple: &[u32], b: [f64; 3], zero: bool) -> bool {
        let mu = self.params.mu;
        let mut lp = microlp::Problem::new(OptimizationDirection::Minimize);
        let mut cols = Vec::new();
        for &i in tuple {
            let c = &self.contacts.contacts[i as usize];
            let (n, t) = ([-c.normal.x, -c.normal.y], [-c.normal.y, c.normal.x]);
            for s in [1.0, -1.0] {
                let w = self.wrench(i, [n[0] + s * mu * t[0], n[1] + s * mu * t[1]]);
                cols.push((lp.add_var(0.0, (0.0, f64::INFINITY)), w));
            }
        }
        for r in 0..3 {
            let row: Vec<_> = cols.iter().map(|(v, w)| (*v, w[r])).collect();
            lp.add_constraint(&row, ComparisonOp::Eq, if zero { 0.0 } else { b[r] });
        }
        if zero {
            let row: Vec<_> = cols.iter().map(|(v, _)| (*v, 1.0)).collect();
            lp.add_constraint(&row, ComparisonOp::Eq, 1.0);
        }
        lp.solve().is_ok()
    }

    fn target(&self, terms: &[u32]) -> ([f64; 3], f64) {
        let [fx, fy, tz] = self.params.wext;
        let f = self.params.pull_off;
        let mut b = [-fx, -fy, -tz / self.l];
        let mut scale = (fx * fx + fy * fy + (tz / self.l).powi(2)).sqrt();
        for &i in terms {
            let g = self.push(i);
            (0..3).for_each(|r| b[r] += f * g[r]);
            scale += f * (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        }
        (b, scale)
    }

    /// M_k membership.
    pub(crate) fn equilibrium(&self, tuple: &[u32]) -> bool {
        if !self.feasible(tuple) {
            return false;
        }
        let (b, scale) = self.target(tuple);
        self.lp(tuple, b, is_zero(b, scale))
    }

    /// D_k membership of (R, ρ).
    pub(crate) fn regrasp(&self, rest: &[u32], rho: u32) -> bool {
        let mut all = rest.to_vec();
        all.push(rho);
        if !self.feasible(&all) || !self.equilibrium(rest) {
            return false;
        }
        let mut terms = vec![rho];
        if self.params.adhesion_model == AdhesionModel::Exact {
            terms.extend_from_slice(rest);
        }
        let (b, scale) = self.target(&terms);
        is_zero(b, scale) || self.lp(rest, b, false)
    }
}

fn is_zero(b: [f64; 3], scale: f64) -> bool {
    scale == 0.0 || (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt() <= 1e-9 * scale
}
