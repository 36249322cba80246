//! Per-contact wrench records: everything a backend needs to decide a tuple, computed once.

use super::{ContactSet, Params, Vec2, Wrench};

/// The wrench data of one contact (SPEC §1, "Forces and wrenches").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactRecord {
    /// Unit friction-cone edge wrenches G_i e_i± / |G_i e_i±|, e_i± = n_i ± µ t_i.
    pub edges: [Wrench; 2],
    /// Push wrench G_i n_i of the inward unit normal (not normalised): the pull-off
    /// contribution of this finger is f_po times it.
    pub push: Wrench,
    /// |G_i n_i|, by [`norm3`], for the scale of the zero-target test.
    pub push_norm: f64,
    /// Finger centre c_i = p_i + r ν_i.
    pub centre: Vec2,
    /// Whether a finger can touch here at all.
    pub reachable: bool,
}

/// Euclidean norm with a fixed operation order, so that fast backends can reproduce the
/// reference's zero-target test bit for bit.
#[inline]
pub fn norm3(v: &Wrench) -> f64 {
    (v.x * v.x + v.y * v.y + v.z * v.z).sqrt()
}

/// A contact set turned into wrench records for one set of parameters.
#[derive(Clone, Debug)]
pub struct Problem {
    /// The parameters the records were built for.
    pub params: Params,
    /// One record per contact, in contact order.
    pub records: Vec<ContactRecord>,
    /// w_ext in wrench coordinates, (F_x, F_y, T_z / L).
    pub wext: Wrench,
    /// |w_ext| in wrench coordinates, by [`norm3`].
    pub wext_norm: f64,
    /// Area centroid o, the torque reference point.
    pub origin: Vec2,
    /// L = max |p_i − o|, which only scales torque.
    pub torque_scale: f64,
}

impl Problem {
    /// Build the records with o = area centroid and L = max |p_i − o| (SPEC §1).
    pub fn new(contacts: &ContactSet, params: Params) -> Self {
        let (origin, l) = contacts.frame();
        Self::with_frame(contacts, params, origin, l)
    }

    /// Build the records for an explicit torque reference `origin` and scale `l` (tests use
    /// this to check that answers do not depend on them when w_ext = 0).
    pub fn with_frame(contacts: &ContactSet, params: Params, origin: Vec2, l: f64) -> Self {
        let wrench = |p: Vec2, f: Vec2| {
            let r = p - origin;
            Wrench::new(f.x, f.y, (r.x * f.y - r.y * f.x) / l)
        };
        let records = contacts
            .contacts
            .iter()
            .map(|c| {
                let n = -c.normal;
                let t = c.tangent();
                let edge = |sign: f64| wrench(c.p, n + t * (sign * params.mu)).normalize();
                let push = wrench(c.p, n);
                ContactRecord {
                    edges: [edge(1.0), edge(-1.0)],
                    push,
                    push_norm: norm3(&push),
                    centre: c.finger_centre(params.radius),
                    reachable: c.reachable,
                }
            })
            .collect();
        let [fx, fy, tz] = params.wext;
        let wext = Wrench::new(fx, fy, tz / l);
        Problem { params, records, wext, wext_norm: norm3(&wext), origin, torque_scale: l }
    }

    /// Number of contacts N.
    pub fn n(&self) -> usize {
        self.records.len()
    }

    /// Whether contacts i and j can be touched together: distinct, both reachable, and the
    /// finger discs do not overlap (|c_i − c_j| ≥ 2r, with a relative slack of 1e-12 so that
    /// tangent discs count as apart).
    #[inline]
    pub fn compatible(&self, i: u32, j: u32) -> bool {
        if i == j {
            return false;
        }
        let (a, b) = (&self.records[i as usize], &self.records[j as usize]);
        a.reachable
            && b.reachable
            && super::decide::fingers_apart((a.centre - b.centre).norm_squared(), self.params.radius)
    }
}
