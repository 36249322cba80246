//! Triangle meshes as solids (SPEC §5): read from `.obj` (tobj) or `.stl` (stl_io), checked to
//! be a closed, consistently oriented surface, and sampled into contacts close to uniform by
//! area with blue noise; a contact is reachable when a finger sphere touching it does not cut
//! the surface (a distance query on parry's BVH).
//!
//! Sampling, deterministic: 8N candidates stratified by area (candidate k sits at the area
//! quantile (k + ½)/8N, placed inside its triangle by a golden-ratio sequence), then weighted
//! sample elimination (Yuksel 2015) removes the most crowded candidate until N remain. Normals
//! are the faces' own.

use super::domain;
use super::solid::{SolidContact, SolidSet, Vec3};
use crate::{Error, Result};
use ordered_float::OrderedFloat;
use parry3d_f64::query::PointQuery;
use priority_queue::PriorityQueue;
use std::collections::HashMap;
use std::path::Path;

/// Largest mesh file read.
pub const MAX_BYTES: u64 = 1 << 30;
/// Most contacts sampled on a mesh (the candidates take about 256 MB).
pub const MAX_SAMPLES: usize = 1 << 20;
/// Candidates per contact for sample elimination.
const CANDIDATES: usize = 8;
/// A finger sphere may cut a tessellated surface by this fraction of r: the depth a concave
/// crease between two faces of a fine mesh causes, not a real obstacle.
pub const CUT_TOL: f64 = 1e-3;

/// A closed, outward-oriented triangle mesh.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Vertex positions.
    pub vertices: Vec<Vec3>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    /// Whether `spec` names a mesh file.
    pub fn names_mesh(spec: &str) -> bool {
        let lower = spec.to_ascii_lowercase();
        lower.ends_with(".obj") || lower.ends_with(".stl")
    }

    /// Read `path` (`.obj` or `.stl`) and check it ([`Mesh::new`]).
    pub fn read(path: &Path) -> Result<Mesh> {
        let input = |msg: String| Error::Input { path: path.to_path_buf(), msg };
        let kind = std::fs::metadata(path).map_err(|e| Error::io(path, e))?;
        if !kind.is_file() {
            return Err(input("is not a regular file".into()));
        }
        if kind.len() > MAX_BYTES {
            return Err(input(format!("is larger than {} (the most a mesh may be)", indicatif::HumanBytes(MAX_BYTES))));
        }
        let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
        let lower = path.to_string_lossy().to_ascii_lowercase();
        let (vertices, triangles) = if lower.ends_with(".stl") {
            let mesh = stl_io::read_stl(&mut std::io::Cursor::new(&bytes))
                .map_err(|e| input(format!("not a readable STL file (truncated, or not STL): {e}")))?;
            let v = mesh.vertices.iter().map(|v| Vec3::new(v.0[0].into(), v.0[1].into(), v.0[2].into())).collect();
            let t = mesh.faces.iter().map(|f| f.vertices.map(|i| i as u32)).collect();
            // stl_io welds on f32 bits, which keeps −0 and +0 apart.
            weld(v, t)
        } else {
            let options =
                tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
            let (models, _) = tobj::load_obj_buf(&mut std::io::Cursor::new(&bytes), &options, |_| {
                Err(tobj::LoadError::OpenFileFailed)
            })
            .map_err(|e| input(format!("not a readable OBJ file: {e}")))?;
            let (mut v, mut t) = (Vec::new(), Vec::new());
            for m in &models {
                let base = v.len() as u32;
                v.extend(m.mesh.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])));
                t.extend(m.mesh.indices.chunks_exact(3).map(|i| [base + i[0], base + i[1], base + i[2]]));
            }
            weld(v, t)
        };
        Mesh::new(vertices, triangles).map_err(input)
    }

    /// A mesh from its parts, or why it is no solid's surface: every coordinate finite and
    /// within the input domain, every index valid, at least 4 triangles, and closed — every
    /// edge shared by exactly two triangles that run it in opposite directions — with a volume.
    /// A mesh oriented inside out is turned the right way.
    pub fn new(vertices: Vec<Vec3>, mut triangles: Vec<[u32; 3]>) -> std::result::Result<Mesh, String> {
        if let Some((i, v)) =
            vertices.iter().enumerate().find(|(_, v)| v.iter().any(|x| x.is_nan() || x.abs() > domain::MAX_COORD))
        {
            return Err(format!(
                "vertex {i} ({}, {}, {}) is not finite or outside |x|, |y|, |z| ≤ {}",
                domain::show(v.x),
                domain::show(v.y),
                domain::show(v.z),
                domain::show(domain::MAX_COORD)
            ));
        }
        if let Some(t) = triangles.iter().position(|t| t.iter().any(|&i| i as usize >= vertices.len())) {
            return Err(format!("triangle {t} names a vertex the mesh lacks ({} vertices)", vertices.len()));
        }
        if triangles.len() < 4 {
            return Err(format!("has {} triangles; a closed surface has at least 4", triangles.len()));
        }
        let mut edges: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * triangles.len());
        for (t, tri) in triangles.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (tri[e], tri[(e + 1) % 3]);
                if a == b || edges.insert((a, b), t).is_some() {
                    return Err(format!(
                        "triangle {t} runs edge ({a}, {b}) the same way as another triangle, or twice: the \
                         surface is not consistently oriented, or not a manifold"
                    ));
                }
            }
        }
        if let Some((&(a, b), &t)) = edges.iter().filter(|(&(a, b), _)| !edges.contains_key(&(b, a))).min() {
            return Err(format!("edge ({a}, {b}) of triangle {t} has no neighbour: the surface is not closed"));
        }
        let mut mesh = Mesh { vertices, triangles: std::mem::take(&mut triangles) };
        let volume = mesh.volume_and_centroid().0;
        let extent = mesh.vertices.iter().map(|v| (v - mesh.vertices[0]).norm()).fold(0.0, f64::max);
        if volume.is_nan() || volume.abs() <= 1e-12 * extent.powi(3) {
            return Err(format!(
                "encloses no volume ({} for an extent of {})",
                domain::show(volume),
                domain::show(extent)
            ));
        }
        if volume < 0.0 {
            mesh.triangles.iter_mut().for_each(|t| t.swap(1, 2));
        }
        Ok(mesh)
    }

    /// Signed volume and volume centroid, summed over tetrahedra from vertex 0 so that a mesh far
    /// from the coordinate origin keeps its precision.
    fn volume_and_centroid(&self) -> (f64, Vec3) {
        let base = self.vertices[0];
        let (mut v6, mut c) = (0.0, Vec3::zeros());
        for t in &self.triangles {
            let [a, b, d] = t.map(|i| self.vertices[i as usize] - base);
            let w = a.dot(&b.cross(&d));
            v6 += w;
            c += (a + b + d) * w;
        }
        (v6 / 6.0, base + c / (4.0 * v6))
    }

    /// The volume centroid, the torque reference point of its maps.
    pub fn centroid(&self) -> Vec3 {
        self.volume_and_centroid().1
    }

    fn corners(&self, t: usize) -> [Vec3; 3] {
        self.triangles[t].map(|i| self.vertices[i as usize])
    }

    /// `n` contacts close to uniform by area, with face normals, reachable by a finger sphere of
    /// `radius`; and the volume centroid.
    pub fn sample(&self, n: usize, radius: f64) -> Result<SolidSet> {
        if !(4..=MAX_SAMPLES).contains(&n) {
            let most = MAX_SAMPLES;
            return Err(Error::param("--samples", format!("{n} (a mesh takes 4..={most} contacts)")));
        }
        let o = self.centroid();
        domain::check_radius(radius, self.vertices.iter().map(|v| (v - o).norm()).fold(0.0, f64::max))?;
        let areas: Vec<f64> = (0..self.triangles.len())
            .map(|t| {
                let [a, b, c] = self.corners(t);
                (b - a).cross(&(c - a)).norm() / 2.0
            })
            .collect();
        let total: f64 = areas.iter().sum();
        let candidates = self.candidates(&areas, total, CANDIDATES * n);
        let kept = eliminate(&candidates, n, total);
        let trimesh = self.trimesh()?;
        let contacts = kept
            .into_iter()
            .map(|k| {
                let (p, t) = candidates[k];
                let [a, b, c] = self.corners(t);
                let normal = (b - a).cross(&(c - a)).normalize();
                let centre = parry3d_f64::math::Point::from(p + normal * radius);
                let reachable = trimesh.distance_to_local_point(&centre, false) >= radius * (1.0 - CUT_TOL);
                SolidContact { p, normal, reachable }
            })
            .collect();
        Ok(SolidSet { contacts, centroid: Some(o) })
    }

    /// `m` points stratified by area: point k at the area quantile (k + ½)/m, with the triangle's
    /// share of it as one coordinate and a golden-ratio sequence as the other; and its triangle.
    fn candidates(&self, areas: &[f64], total: f64, m: usize) -> Vec<(Vec3, usize)> {
        let golden = (5f64.sqrt() - 1.0) / 2.0;
        let (mut t, mut below) = (0, 0.0);
        let mut out = Vec::with_capacity(m);
        for k in 0..m {
            let target = (k as f64 + 0.5) / m as f64 * total;
            while t + 1 < areas.len() && below + areas[t] < target {
                below += areas[t];
                t += 1;
            }
            let u = if areas[t] > 0.0 { ((target - below) / areas[t]).clamp(0.0, 1.0) } else { 0.5 };
            let v = (k as f64 * golden).fract();
            let [a, b, c] = self.corners(t);
            let s = u.sqrt();
            out.push((a * (1.0 - s) + b * (s * (1.0 - v)) + c * (s * v), t));
        }
        out
    }

    fn trimesh(&self) -> Result<parry3d_f64::shape::TriMesh> {
        let points = self.vertices.iter().map(|v| parry3d_f64::math::Point::from(*v)).collect();
        parry3d_f64::shape::TriMesh::new(points, self.triangles.clone())
            .map_err(|e| Error::param("--shape", format!("the mesh cannot be indexed for distance queries: {e:?}")))
    }
}

/// Vertices at exactly the same position made one, −0 and +0 alike (OBJ groups and objects
/// each index their own copies of shared corners).
fn weld(vertices: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut first: HashMap<[u64; 3], u32> = HashMap::with_capacity(vertices.len());
    let mut kept = Vec::with_capacity(vertices.len());
    let index: Vec<u32> = vertices
        .iter()
        .map(|v| {
            *first.entry([v.x, v.y, v.z].map(|c| (c + 0.0).to_bits())).or_insert_with(|| {
                kept.push(*v);
                kept.len() as u32 - 1
            })
        })
        .collect();
    let triangles =
        triangles.into_iter().map(|t| t.map(|i| index.get(i as usize).copied().unwrap_or(u32::MAX))).collect();
    (kept, triangles)
}

/// Weighted sample elimination: drop the most crowded of `points` (ties: the lower index) until
/// `n` remain, crowding being Σ (1 − d/2r)⁸ over neighbours within 2r, where r is the radius of
/// `n` disks packed on the area `total`; returns the survivors in index order.
fn eliminate(points: &[(Vec3, usize)], n: usize, total: f64) -> Vec<usize> {
    let reach = 2.0 * (total / (2.0 * 3f64.sqrt() * n as f64)).sqrt();
    let cell = |p: &Vec3| p.map(|x| (x / reach).floor() as i64);
    let mut grid: rustc_hash::FxHashMap<_, Vec<usize>> = Default::default();
    for (i, (p, _)) in points.iter().enumerate() {
        grid.entry(cell(p)).or_default().push(i);
    }
    let near = |i: usize| {
        let c = cell(&points[i].0);
        let mut out = Vec::new();
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = nalgebra::Vector3::new(c.x + dx, c.y + dy, c.z + dz);
                    for &j in grid.get(&key).into_iter().flatten() {
                        let d = (points[j].0 - points[i].0).norm();
                        if j != i && d < reach {
                            out.push((j, (1.0 - d / reach).powi(8)));
                        }
                    }
                }
            }
        }
        out
    };
    // Neighbours are found again when needed: stored, they would take ~60 entries a candidate.
    let mut weight: Vec<f64> = (0..points.len()).map(|i| near(i).iter().map(|e| e.1).sum()).collect();
    let key = |w: f64, i: usize| (OrderedFloat(w), std::cmp::Reverse(i));
    let mut heap: PriorityQueue<usize, _> = weight.iter().enumerate().map(|(i, &w)| (i, key(w, i))).collect();
    while heap.len() > n {
        let (i, _) = heap.pop().expect("more left than n");
        for (j, c) in near(i) {
            // The survivors are the heap: a removed neighbour's weight is never read again.
            weight[j] -= c;
            heap.change_priority(&j, key(weight[j], j));
        }
    }
    let mut kept: Vec<usize> = heap.into_iter().map(|(i, _)| i).collect();
    kept.sort_unstable();
    kept
}
