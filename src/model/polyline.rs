//! Closed polygons from files: CSV `x,y` rows or an SVG path (parsed and flattened with
//! `roxmltree` and `kurbo`), checked to be simple and oriented counter-clockwise.

use super::{domain, textfile, Contact, Vec2};
use crate::{Error, Result};
use rstar::primitives::{GeomWithData, Line};
use rstar::{RTree, AABB};
use std::path::Path;

/// Largest polygon file read.
const MAX_BYTES: u64 = 256 << 20;

/// A simple closed polygon, counter-clockwise, without the closing duplicate vertex.
#[derive(Clone, Debug)]
pub struct Polygon {
    /// The vertices.
    pub vertices: Vec<Vec2>,
}

impl Polygon {
    /// Validate and orient `vertices` read from `path`.
    pub fn new(mut vertices: Vec<Vec2>, path: &Path) -> Result<Polygon> {
        let input = |msg: String| Error::Input { path: path.to_path_buf(), msg };
        if vertices.len() > 1 && vertices.first() == vertices.last() {
            vertices.pop();
        }
        vertices.dedup();
        if vertices.len() < 3 {
            return Err(input(format!(
                "a closed polygon needs at least 3 distinct vertices, found {}",
                vertices.len()
            )));
        }
        if let Some(i) =
            vertices.iter().position(|v| !(v.x.abs() <= domain::MAX_COORD && v.y.abs() <= domain::MAX_COORD))
        {
            return Err(input(format!(
                "vertex {} at ({}, {}) is outside |x|, |y| ≤ {}",
                i + 1,
                domain::show(vertices[i].x),
                domain::show(vertices[i].y),
                domain::show(domain::MAX_COORD)
            )));
        }
        if let Some((a, b)) = self_intersection(&vertices) {
            return Err(input(format!(
                "the polygon intersects itself (edges starting at vertices {} and {})",
                a + 1,
                b + 1
            )));
        }
        let extent = vertices.iter().map(|v| (v - vertices[0]).norm()).fold(0.0, f64::max);
        if extent.is_nan() || extent < domain::EXTENT.0 {
            return Err(input(format!(
                "the polygon's extent {} is below {}; rescale the units",
                domain::show(extent),
                domain::show(domain::EXTENT.0)
            )));
        }
        let area = domain::signed_area(&vertices);
        if area.abs() < domain::MIN_AREA * extent * extent {
            return Err(input("the polygon encloses no area (collinear or repeated vertices)".into()));
        }
        if area < 0.0 {
            vertices.reverse();
            // Keep vertex 0 as the start point after reversing.
            vertices.rotate_right(1);
        }
        Ok(Polygon { vertices })
    }

    /// Read `x,y` rows (an optional `x,y` header, `#` comments).
    pub fn from_csv(path: &Path) -> Result<Polygon> {
        let text = textfile::read(path, MAX_BYTES, textfile::MAX_LINE)?;
        let mut pts = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let err = |msg: String| Error::Parse { path: path.to_path_buf(), line: i + 1, msg };
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            if pts.is_empty() && fields.first().is_some_and(|f| f.eq_ignore_ascii_case("x")) {
                continue; // header
            }
            if fields.len() != 2 {
                return Err(err(format!("expected 2 columns x,y, found {}", fields.len())));
            }
            let num = |f: &str| -> Result<f64> {
                let v: f64 = f.parse().map_err(|_| err(format!("'{f}' is not a number")))?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(err(format!("'{f}' is not finite")))
                }
            };
            pts.push(Vec2::new(num(fields[0])?, num(fields[1])?));
        }
        Polygon::new(pts, path)
    }

    /// Read the one `<path>` of an SVG file and flatten its curves. SVG's y axis points
    /// down; it is flipped so the part looks as drawn. Units are taken as the model's units.
    /// The path must be closed (end with `Z`, or return to its start).
    pub fn from_svg(path: &Path) -> Result<Polygon> {
        let input = |msg: String| Error::Input { path: path.to_path_buf(), msg };
        let text = textfile::read(path, MAX_BYTES, MAX_BYTES as usize)?;
        let doc = roxmltree::Document::parse(&text).map_err(|e| input(format!("not valid SVG/XML: {e}")))?;
        let paths: Vec<_> =
            doc.descendants().filter(|n| n.has_tag_name("path") && n.attribute("d").is_some()).collect();
        let node = match paths[..] {
            [] => return Err(input("no <path d=\"...\"> element found".into())),
            [one] => one,
            _ => {
                return Err(input(format!(
                    "{} <path> elements found; the part must be one path (delete or merge the others)",
                    paths.len()
                )))
            }
        };
        // Anything that would move or scale the path is refused rather than half-applied: the
        // transform attribute, a CSS transform, and nested <svg> viewports.
        let transformed = node.ancestors().any(|a| {
            a.attribute("transform").is_some()
                || a.attribute("style").is_some_and(|s| s.contains("transform"))
                || (a.has_tag_name("svg")
                    && a.parent_element().is_some()
                    && ["x", "y", "viewBox", "width", "height"].iter().any(|k| a.attribute(*k).is_some()))
        });
        if transformed {
            return Err(input(
                "transforms (attribute, CSS or nested <svg> viewports) are not supported; apply them to the path first"
                    .into(),
            ));
        }
        let d = node.attribute("d").unwrap_or_default();
        // Arc radii and coordinates past the input domain make the flattening itself unreliable.
        if let Some((_, text)) = path_numbers(d).find(|(v, _)| v.abs() > domain::MAX_COORD) {
            return Err(input(format!(
                "the path data holds {text}, beyond ±{} (coordinates and arc radii)",
                domain::show(domain::MAX_COORD)
            )));
        }
        let bez = kurbo::BezPath::from_svg(d).map_err(|e| input(format!("bad path data: {e}")))?;
        let bbox = kurbo::Shape::bounding_box(&bez);
        let tol = 1e-4 * bbox.width().max(bbox.height()).max(f64::MIN_POSITIVE);
        let mut pts = Vec::new();
        let mut subpaths = 0;
        kurbo::flatten(&bez, tol, |el| match el {
            kurbo::PathEl::MoveTo(p) => {
                subpaths += 1;
                pts.push(Vec2::new(p.x, -p.y));
            }
            kurbo::PathEl::LineTo(p) => pts.push(Vec2::new(p.x, -p.y)),
            _ => {}
        });
        if subpaths != 1 {
            return Err(input(format!("the path must be one closed contour, found {subpaths} subpaths")));
        }
        let closed = matches!(bez.elements().last(), Some(kurbo::PathEl::ClosePath)) || pts.first() == pts.last();
        if !closed {
            return Err(input("the path is open; close it with Z (a part's contour is a closed curve)".into()));
        }
        Polygon::new(pts, path)
    }

    /// Perimeter of the polygon.
    pub fn perimeter(&self) -> f64 {
        self.edges().map(|(a, b)| (b - a).norm()).sum()
    }

    fn edges(&self) -> impl Iterator<Item = (Vec2, Vec2)> + '_ {
        let v = &self.vertices;
        (0..v.len()).map(move |i| (v[i], v[(i + 1) % v.len()]))
    }

    /// `n` contacts uniform in arc length from vertex 0; normals are the edge normals (the
    /// mean of both at a vertex); curvature is estimated from neighbouring normals.
    pub fn sample(&self, n: usize) -> (Vec<Contact>, f64) {
        let perimeter = self.perimeter();
        let edges: Vec<(Vec2, Vec2)> = self.edges().collect();
        let normal_of = |e: usize| {
            let (a, b) = edges[e];
            let t = (b - a).normalize();
            Vec2::new(t.y, -t.x)
        };
        let mut contacts = Vec::with_capacity(n);
        let (mut e, mut start) = (0, 0.0);
        for i in 0..n {
            let s = perimeter * i as f64 / n as f64;
            while e + 1 < edges.len() && start + (edges[e].1 - edges[e].0).norm() <= s {
                start += (edges[e].1 - edges[e].0).norm();
                e += 1;
            }
            let (a, b) = edges[e];
            let len = (b - a).norm();
            let u = ((s - start) / len).clamp(0.0, 1.0);
            let at_vertex = (s - start).abs() <= 1e-12 * perimeter;
            let normal = if at_vertex {
                (normal_of(e) + normal_of((e + edges.len() - 1) % edges.len())).normalize()
            } else {
                normal_of(e)
            };
            contacts.push(Contact { s, p: a + (b - a) * u, normal, curvature: f64::NAN, reachable: true });
        }
        let ds = perimeter / n as f64;
        for i in 0..n {
            let prev = contacts[(i + n - 1) % n].normal;
            let next = contacts[(i + 1) % n].normal;
            let turn = (prev.x * next.y - prev.y * next.x).atan2(prev.dot(&next));
            contacts[i].curvature = turn / (2.0 * ds);
        }
        (contacts, perimeter)
    }
}

/// The numbers of SVG path data (commands, commas and spaces separate them; a sign or a
/// second decimal point starts a new one, as the SVG grammar allows).
fn path_numbers(d: &str) -> impl Iterator<Item = (f64, String)> {
    let mut numbers = Vec::new();
    let mut current = String::new();
    let mut flush = |current: &mut String| {
        if let Ok(v) = current.parse::<f64>() {
            numbers.push((v, std::mem::take(current)));
        }
        current.clear();
    };
    for c in d.chars() {
        let last = current.chars().last();
        let starts_new = match c {
            '+' | '-' => last.is_some_and(|l| l != 'e' && l != 'E'),
            '.' => current.contains('.') && !current.contains(['e', 'E']),
            _ => false,
        };
        if starts_new {
            flush(&mut current);
        }
        if c.is_ascii_digit() || matches!(c, '.' | '+' | '-') || (matches!(c, 'e' | 'E') && !current.is_empty()) {
            current.push(c);
        } else {
            flush(&mut current);
        }
    }
    flush(&mut current);
    numbers.into_iter()
}

/// First pair of non-adjacent edges that touch or cross, by R-tree candidate search.
fn self_intersection(v: &[Vec2]) -> Option<(usize, usize)> {
    let n = v.len();
    let seg = |i: usize| (v[i], v[(i + 1) % n]);
    let lines = (0..n).map(|i| {
        let (a, b) = seg(i);
        GeomWithData::new(Line::new([a.x, a.y], [b.x, b.y]), i)
    });
    let tree = RTree::bulk_load(lines.collect());
    for i in 0..n {
        let (a, b) = seg(i);
        let env = AABB::from_corners([a.x.min(b.x), a.y.min(b.y)], [a.x.max(b.x), a.y.max(b.y)]);
        for other in tree.locate_in_envelope_intersecting(&env) {
            let j = other.data;
            if j <= i || j == (i + 1) % n || (j + 1) % n == i {
                continue;
            }
            let (c, d) = seg(j);
            if segments_touch(a, b, c, d) {
                return Some((i, j));
            }
        }
    }
    None
}

fn orient(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

fn segments_touch(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    let on = |p: Vec2, q: Vec2, r: Vec2, o: f64| {
        o == 0.0 && r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    on(a, b, c, o1) || on(a, b, d, o2) || on(c, d, a, o3) || on(c, d, b, o4)
}

#[cfg(test)]
mod tests {
    #[test]
    fn path_numbers_follow_the_svg_grammar() {
        let got: Vec<f64> = super::path_numbers("M1.5.5L-2-3e-2,4E+1 10a1 1 0 0 1 .5 .5z").map(|(v, _)| v).collect();
        assert_eq!(got, [1.5, 0.5, -2.0, -0.03, 40.0, 10.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.5, 0.5]);
    }
}
