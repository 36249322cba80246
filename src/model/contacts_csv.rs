//! The contact-set CSVs, with a header and `#` comments:
//! - planar (SPEC §1): `s,x,y,nx,ny[,reachable]`; `gaitmap sample` also writes an extra
//!   `kappa` (curvature) column, which readers may omit;
//! - solid (SPEC §5): `x,y,z,nx,ny,nz[,reachable]`, told apart by its `z` column.
//!
//! Decision (docs/MODEL.md): a normal whose length differs from 1 by more than 1e-6 is
//! rejected, not silently normalised — it almost always means swapped or wrong columns.

use super::solid::{SolidContact, SolidSet, Vec3};
use super::{domain, textfile, Contact, ContactSet, Object, Vec2};
use crate::{Error, Result};
use std::io::Write;
use std::path::Path;

const PLANAR: [&str; 5] = ["s", "x", "y", "nx", "ny"];
const SOLID: [&str; 6] = ["x", "y", "z", "nx", "ny", "nz"];
const PLANAR_HEADER: &str = "s,x,y,nx,ny[,reachable]";
const SOLID_HEADER: &str = "x,y,z,nx,ny,nz[,reachable]";
const NORMAL_TOL: f64 = 1e-6;
/// Largest contact-set file read (about 20 million rows).
pub const MAX_BYTES: u64 = 2 << 30;

/// Read and validate a contact set of either dimension, told apart by the header.
pub fn read_any(path: &Path) -> Result<Object> {
    if super::mesh::Mesh::names_mesh(&path.to_string_lossy()) {
        let msg = "is a mesh, not a contact set: sample it with --shape FILE --samples N".into();
        return Err(Error::Input { path: path.to_path_buf(), msg });
    }
    let text = textfile::read(path, MAX_BYTES, textfile::MAX_LINE)?;
    if Table::new(&text, path, PLANAR_HEADER)?.col("z").is_some() {
        Ok(Object::Space(parse_solid(&text, path)?))
    } else {
        Ok(Object::Plane(parse(&text, path)?))
    }
}

/// The header of a contact-set CSV, and its text for the data rows.
struct Table<'t> {
    path: &'t Path,
    text: &'t str,
    hline: usize,
    header: &'t str,
    names: Vec<String>,
}

impl<'t> Table<'t> {
    fn new(text: &'t str, path: &'t Path, expected: &str) -> Result<Table<'t>> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| {
            let t = l.trim();
            !t.is_empty() && !t.starts_with('#')
        });
        let (hline, header) = lines.next().ok_or_else(|| Error::Input {
            path: path.to_path_buf(),
            msg: format!("empty file: expected a header {expected}"),
        })?;
        let names: Vec<String> = header.split(',').map(|h| h.trim().to_ascii_lowercase()).collect();
        if let Some(twice) = names.iter().enumerate().find(|(i, n)| names[..*i].contains(n)).map(|(_, n)| n) {
            let msg = format!("header repeats column '{twice}' ('{}')", header.trim());
            return Err(Error::Parse { path: path.to_path_buf(), line: hline + 1, msg });
        }
        Ok(Table { path, text, hline: hline + 1, header, names })
    }

    /// The data rows after the header, with their 1-based line numbers.
    fn rows(&self) -> impl Iterator<Item = (usize, &'t str)> + 't {
        let t = self.text.lines().enumerate().skip(self.hline);
        t.filter(|(_, l)| !l.trim().is_empty() && !l.trim().starts_with('#')).map(|(i, l)| (i + 1, l))
    }

    fn at(&self, line: usize, msg: String) -> Error {
        Error::Parse { path: self.path.to_path_buf(), line, msg }
    }

    fn col(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// Positions of the required columns.
    fn required<const C: usize>(&self, names: [&str; C], expected: &str) -> Result<[usize; C]> {
        let mut idx = [0; C];
        for (slot, name) in idx.iter_mut().zip(names) {
            *slot = self.col(name).ok_or_else(|| {
                self.at(
                    self.hline,
                    format!("header lacks column '{name}' (expected {expected}, found '{}')", self.header.trim()),
                )
            })?;
        }
        Ok(idx)
    }

    /// The fields of row `line`, as many as the header's.
    fn fields<'r>(&self, line: usize, row: &'r str) -> Result<Vec<&'r str>> {
        let fields: Vec<&str> = row.split(',').map(str::trim).collect();
        if fields.len() != self.names.len() {
            let msg = format!("expected {} columns like the header, found {}", self.names.len(), fields.len());
            return Err(self.at(line, msg));
        }
        Ok(fields)
    }

    /// A finite number in column `c`.
    fn number(&self, line: usize, fields: &[&str], c: usize) -> Result<f64> {
        let (f, name) = (fields[c], &self.names[c]);
        let v: f64 = f.parse().map_err(|_| self.at(line, format!("column '{name}': '{f}' is not a number")))?;
        if !v.is_finite() {
            return Err(self.at(line, format!("column '{name}': '{f}' is not finite")));
        }
        Ok(v)
    }

    /// The optional `reachable` column (true when absent).
    fn reachable(&self, line: usize, fields: &[&str]) -> Result<bool> {
        match self.col("reachable").map(|c| fields[c]) {
            None | Some("1" | "true") => Ok(true),
            Some("0" | "false") => Ok(false),
            Some(f) => Err(self.at(line, format!("column 'reachable': '{f}' (expected 0 or 1)"))),
        }
    }

    /// The unit normal of a row, or why its length is not 1.
    fn unit<const D: usize>(&self, line: usize, normal: [f64; D]) -> Result<f64> {
        let len = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
        if (len - 1.0).abs() > NORMAL_TOL {
            let shown: Vec<String> = normal.iter().map(|&v| domain::show(v)).collect();
            let msg = format!(
                "normal ({}) has length {}, not 1 (give the outward unit normal)",
                shown.join(", "),
                domain::show(len)
            );
            return Err(self.at(line, msg));
        }
        Ok(len)
    }

    fn too_many(&self, line: usize, count: usize) -> Result<()> {
        if count == domain::MAX_CONTACTS {
            return Err(self.at(line, format!("more than {} contacts", domain::MAX_CONTACTS)));
        }
        Ok(())
    }
}

/// Parse planar contact-set CSV text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<ContactSet> {
    let table = Table::new(text, path, PLANAR_HEADER)?;
    let idx = table.required(PLANAR, PLANAR_HEADER)?;
    let kappa_col = table.col("kappa");
    let mut contacts: Vec<Contact> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for (lineno, line) in table.rows() {
        let fields = table.fields(lineno, line)?;
        let [s, x, y, nx, ny] = idx.map(|c| table.number(lineno, &fields, c));
        let (s, x, y, nx, ny) = (s?, x?, y?, nx?, ny?);
        let len = table.unit(lineno, [nx, ny])?;
        let reachable = table.reachable(lineno, &fields)?;
        let curvature = kappa_col.map_or(Ok(f64::NAN), |c| table.number(lineno, &fields, c))?;
        if let Some(prev) = contacts.last() {
            if s <= prev.s {
                return Err(table.at(
                    lineno,
                    format!(
                        "s = {} does not increase over the previous row's s = {} (rows must be in arc-length order)",
                        domain::show(s),
                        domain::show(prev.s)
                    ),
                ));
            }
        }
        if let Some(j) = seen.insert((x.to_bits(), y.to_bits()), contacts.len()) {
            let msg = format!("point ({}, {}) repeats contact {j}", domain::show(x), domain::show(y));
            return Err(table.at(lineno, msg));
        }
        table.too_many(lineno, contacts.len())?;
        contacts.push(Contact { s, p: Vec2::new(x, y), normal: Vec2::new(nx, ny) / len, curvature, reachable });
    }
    let input = |msg: String| Error::Input { path: path.to_path_buf(), msg };
    let (Some(first), Some(last)) = (contacts.first(), contacts.last()) else {
        return Err(input("need at least 3 contacts, found 0".into()));
    };
    let closing = (first.p - last.p).norm();
    let set = ContactSet { perimeter: last.s - first.s + closing, contacts };
    domain::frame(&set).map_err(input)?;
    if !set.perimeter.is_finite() {
        return Err(input("the contour's length overflows".into()));
    }
    Ok(set)
}

/// Parse solid contact-set CSV text (torque reference: the mean of the positions, unless the
/// caller gives one); `path` is only used in messages.
pub fn parse_solid(text: &str, path: &Path) -> Result<SolidSet> {
    let table = Table::new(text, path, SOLID_HEADER)?;
    let idx = table.required(SOLID, SOLID_HEADER)?;
    let mut contacts: Vec<SolidContact> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for (lineno, line) in table.rows() {
        let fields = table.fields(lineno, line)?;
        let [x, y, z, nx, ny, nz] = idx.map(|c| table.number(lineno, &fields, c));
        let (p, normal) = (Vec3::new(x?, y?, z?), Vec3::new(nx?, ny?, nz?));
        let len = table.unit(lineno, normal.into())?;
        if let Some(j) = seen.insert(p.map(f64::to_bits), contacts.len()) {
            let shown: Vec<String> = p.iter().map(|&v| domain::show(v)).collect();
            return Err(table.at(lineno, format!("point ({}) repeats contact {j}", shown.join(", "))));
        }
        table.too_many(lineno, contacts.len())?;
        contacts.push(SolidContact { p, normal: normal / len, reachable: table.reachable(lineno, &fields)? });
    }
    let set = SolidSet { contacts, centroid: None };
    set.frame(None).map_err(|e| Error::Input { path: path.to_path_buf(), msg: e.to_string() })?;
    Ok(set)
}

/// Write a planar contact set (with the `kappa` column) to `w`.
pub fn write(set: &ContactSet, mut w: impl Write) -> std::io::Result<()> {
    writeln!(w, "s,x,y,nx,ny,reachable,kappa")?;
    for c in &set.contacts {
        writeln!(w, "{},{},{},{},{},{},{}", c.s, c.p.x, c.p.y, c.normal.x, c.normal.y, c.reachable as u8, c.curvature)?;
    }
    Ok(())
}

/// Write a solid contact set to `w`.
pub fn write_solid(set: &SolidSet, mut w: impl Write) -> std::io::Result<()> {
    writeln!(w, "x,y,z,nx,ny,nz,reachable")?;
    for c in &set.contacts {
        let (p, n) = (c.p, c.normal);
        writeln!(w, "{},{},{},{},{},{},{}", p.x, p.y, p.z, n.x, n.y, n.z, c.reachable as u8)?;
    }
    Ok(())
}
