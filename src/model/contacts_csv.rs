//! The contact-set CSV of SPEC §1: `s,x,y,nx,ny[,reachable]` with a header, `#` comments.
//! `gaitmap sample` also writes an extra `kappa` (curvature) column, which readers may omit.
//!
//! Decision (docs/MODEL.md): a normal whose length differs from 1 by more than 1e-6 is
//! rejected, not silently normalised — it almost always means swapped or wrong columns.

use super::{domain, textfile, Contact, ContactSet, Vec2};
use crate::{Error, Result};
use std::io::Write;
use std::path::Path;

const REQUIRED: [&str; 5] = ["s", "x", "y", "nx", "ny"];
const NORMAL_TOL: f64 = 1e-6;
/// Largest contact-set file read (about 20 million rows).
pub const MAX_BYTES: u64 = 2 << 30;

/// Read and validate a contact set.
pub fn read(path: &Path) -> Result<ContactSet> {
    parse(&textfile::read(path, MAX_BYTES, textfile::MAX_LINE)?, path)
}

/// Parse contact-set CSV text; `path` is only used in messages.
pub fn parse(text: &str, path: &Path) -> Result<ContactSet> {
    let at = |line: usize, msg: String| Error::Parse { path: path.to_path_buf(), line, msg };
    let mut lines = text.lines().enumerate().filter(|(_, l)| {
        let t = l.trim();
        !t.is_empty() && !t.starts_with('#')
    });
    let (hline, header) = lines.next().ok_or_else(|| Error::Input {
        path: path.to_path_buf(),
        msg: "empty file: expected a header s,x,y,nx,ny[,reachable]".into(),
    })?;
    let names: Vec<String> = header.split(',').map(|h| h.trim().to_ascii_lowercase()).collect();
    let col = |name: &str| names.iter().position(|n| n == name);
    let mut idx = [0usize; 5];
    for (slot, name) in idx.iter_mut().zip(REQUIRED) {
        *slot = col(name).ok_or_else(|| {
            at(
                hline + 1,
                format!("header lacks column '{name}' (expected s,x,y,nx,ny[,reachable], found '{}')", header.trim()),
            )
        })?;
    }
    let reach_col = col("reachable");
    let kappa_col = col("kappa");
    let mut contacts: Vec<Contact> = Vec::new();
    let mut seen = std::collections::HashMap::new();
    for (i, line) in lines {
        let lineno = i + 1;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != names.len() {
            return Err(at(
                lineno,
                format!("expected {} columns like the header, found {}", names.len(), fields.len()),
            ));
        }
        let num = |c: usize| -> Result<f64> {
            let f = fields[c];
            let v: f64 = f.parse().map_err(|_| at(lineno, format!("column '{}': '{f}' is not a number", names[c])))?;
            if !v.is_finite() {
                return Err(at(lineno, format!("column '{}': '{f}' is not finite", names[c])));
            }
            Ok(v)
        };
        let [s, x, y, nx, ny] = idx.map(num);
        let (s, x, y, nx, ny) = (s?, x?, y?, nx?, ny?);
        let len = (nx * nx + ny * ny).sqrt();
        if (len - 1.0).abs() > NORMAL_TOL {
            return Err(at(
                lineno,
                format!(
                    "normal ({}, {}) has length {}, not 1 (give the outward unit normal)",
                    domain::show(nx),
                    domain::show(ny),
                    domain::show(len)
                ),
            ));
        }
        let reachable = match reach_col {
            None => true,
            Some(c) => match fields[c] {
                "1" | "true" => true,
                "0" | "false" => false,
                f => return Err(at(lineno, format!("column 'reachable': '{f}' (expected 0 or 1)"))),
            },
        };
        let curvature = kappa_col.map_or(Ok(f64::NAN), num)?;
        if let Some(prev) = contacts.last() {
            if s <= prev.s {
                return Err(at(
                    lineno,
                    format!(
                        "s = {} does not increase over the previous row's s = {} (rows must be in arc-length order)",
                        domain::show(s),
                        domain::show(prev.s)
                    ),
                ));
            }
        }
        let p = Vec2::new(x, y);
        if let Some(j) = seen.insert((x.to_bits(), y.to_bits()), contacts.len()) {
            return Err(at(lineno, format!("point ({}, {}) repeats contact {j}", domain::show(x), domain::show(y))));
        }
        if contacts.len() == domain::MAX_CONTACTS {
            return Err(at(lineno, format!("more than {} contacts", domain::MAX_CONTACTS)));
        }
        contacts.push(Contact { s, p, normal: Vec2::new(nx, ny) / len, curvature, reachable });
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

/// Write a contact set (with the `kappa` column) to `w`.
pub fn write(set: &ContactSet, mut w: impl Write) -> std::io::Result<()> {
    writeln!(w, "s,x,y,nx,ny,reachable,kappa")?;
    for c in &set.contacts {
        writeln!(w, "{},{},{},{},{},{},{}", c.s, c.p.x, c.p.y, c.normal.x, c.normal.y, c.reachable as u8, c.curvature)?;
    }
    Ok(())
}
