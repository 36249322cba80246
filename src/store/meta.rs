//! Map-file metadata: everything needed to interpret (and reproduce) the maps.

use crate::model::{Contact, ContactSet, Params, Vec2};
use serde::{Deserialize, Serialize};

/// The contact set, column-wise, as embedded in a map file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ContactColumns {
    /// Arc lengths.
    pub s: Vec<f64>,
    /// x coordinates.
    pub x: Vec<f64>,
    /// y coordinates.
    pub y: Vec<f64>,
    /// Outward normal x components.
    pub nx: Vec<f64>,
    /// Outward normal y components.
    pub ny: Vec<f64>,
    /// 1 where a finger can touch.
    pub reachable: Vec<u8>,
    /// Curvature (null where unknown).
    pub kappa: Vec<Option<f64>>,
    /// Perimeter of the contour.
    pub perimeter: f64,
}

impl From<&ContactSet> for ContactColumns {
    fn from(set: &ContactSet) -> Self {
        let col = |f: fn(&Contact) -> f64| set.contacts.iter().map(f).collect();
        ContactColumns {
            s: col(|c| c.s),
            x: col(|c| c.p.x),
            y: col(|c| c.p.y),
            nx: col(|c| c.normal.x),
            ny: col(|c| c.normal.y),
            reachable: set.contacts.iter().map(|c| c.reachable as u8).collect(),
            kappa: set.contacts.iter().map(|c| c.curvature.is_finite().then_some(c.curvature)).collect(),
            perimeter: set.perimeter,
        }
    }
}

impl ContactColumns {
    /// Rebuild the contact set.
    pub fn to_set(&self) -> ContactSet {
        let contacts = (0..self.s.len())
            .map(|i| Contact {
                s: self.s[i],
                p: Vec2::new(self.x[i], self.y[i]),
                normal: Vec2::new(self.nx[i], self.ny[i]),
                curvature: self.kappa[i].unwrap_or(f64::NAN),
                reachable: self.reachable[i] != 0,
            })
            .collect();
        ContactSet { contacts, perimeter: self.perimeter }
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// Whether all columns have the same length.
    pub fn consistent(&self) -> bool {
        let n = self.s.len();
        [self.x.len(), self.y.len(), self.nx.len(), self.ny.len(), self.reachable.len(), self.kappa.len()]
            .iter()
            .all(|&l| l == n)
    }
}

/// The metadata block of a map file. Nothing here depends on the backend, thread count or
/// time, so the same input gives a byte-identical file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Meta {
    /// gaitmap version that wrote the file.
    pub tool_version: String,
    /// Number of contacts N.
    pub n: usize,
    /// Number of fingers K (maps M_1..M_K, D_2..D_K).
    pub fingers: usize,
    /// Physics parameters (µ, f_po, model, w_ext, finger radius).
    pub params: Params,
    /// Torque reference point o (area centroid).
    pub origin: [f64; 2],
    /// Torque scale L.
    pub torque_scale: f64,
    /// xxh3-64 of the contact data, hex.
    pub contacts_hash: String,
    /// The shape spec the contacts were sampled from, when known.
    pub shape: Option<String>,
    /// The embedded contact set.
    pub contacts: ContactColumns,
}
