//! Reachability: a finger disc touching contact i must not cut the object, so contacts in
//! concavities tighter than the finger are unreachable (SPEC §1).

use super::{ContactSet, Vec2};
use rstar::primitives::Line;
use rstar::{PointDistance, RTree};

/// Relative slack on the disc-to-contour distance. Contours are polygons (or dense polygonal
/// outlines of smooth curves); near a slightly reflex vertex a disc dips into the next edge by
/// a few thousandths of r, which is discretisation, not a concavity. A disc must cut the
/// object by more than 0.1% of r to make a contact unreachable.
const REACH_SLACK: f64 = 1e-3;

/// Set `reachable` on every contact: the disc of radius `r` centred at c_i = p_i + r ν_i
/// stays at distance ≥ r from the closed `outline`.
pub fn mark_reachable(set: &mut ContactSet, outline: &[Vec2], r: f64) {
    let n = outline.len();
    let segments: Vec<Line<[f64; 2]>> = (0..n)
        .map(|i| Line::new([outline[i].x, outline[i].y], [outline[(i + 1) % n].x, outline[(i + 1) % n].y]))
        .collect();
    let tree = RTree::bulk_load(segments);
    for c in &mut set.contacts {
        let centre = c.finger_centre(r);
        let q = [centre.x, centre.y];
        let d2 = tree.nearest_neighbor(&q).map_or(f64::INFINITY, |s| s.distance_2(&q));
        c.reachable = d2.sqrt() >= r * (1.0 - REACH_SLACK);
    }
}
