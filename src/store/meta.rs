//! Map-file metadata: everything needed to interpret (and reproduce) the maps.

use crate::model::solid::{SolidContact, SolidSet, Vec3};
use crate::model::{Contact, ContactSet, Object, Params, Physics, Vec2};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// The planar contact set, column-wise, as embedded in a map file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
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

/// The solid contact set, column-wise, as embedded in a map file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SolidColumns {
    /// x coordinates.
    pub x: Vec<f64>,
    /// y coordinates.
    pub y: Vec<f64>,
    /// z coordinates.
    pub z: Vec<f64>,
    /// Outward normal components.
    pub nx: Vec<f64>,
    /// Outward normal components.
    pub ny: Vec<f64>,
    /// Outward normal components.
    pub nz: Vec<f64>,
    /// 1 where a finger can touch.
    pub reachable: Vec<u8>,
    /// The volume centroid, where the contacts came from a solid that has one.
    pub centroid: Option<[f64; 3]>,
}

impl From<&SolidSet> for SolidColumns {
    fn from(set: &SolidSet) -> Self {
        let col = |f: fn(&SolidContact) -> f64| set.contacts.iter().map(f).collect();
        SolidColumns {
            x: col(|c| c.p.x),
            y: col(|c| c.p.y),
            z: col(|c| c.p.z),
            nx: col(|c| c.normal.x),
            ny: col(|c| c.normal.y),
            nz: col(|c| c.normal.z),
            reachable: set.contacts.iter().map(|c| c.reachable as u8).collect(),
            centroid: set.centroid.map(Into::into),
        }
    }
}

impl SolidColumns {
    /// Rebuild the contact set.
    pub fn to_set(&self) -> SolidSet {
        let contacts = (0..self.x.len())
            .map(|i| SolidContact {
                p: Vec3::new(self.x[i], self.y[i], self.z[i]),
                normal: Vec3::new(self.nx[i], self.ny[i], self.nz[i]),
                reachable: self.reachable[i] != 0,
            })
            .collect();
        SolidSet { contacts, centroid: self.centroid.map(Vec3::from) }
    }

    fn consistent(&self) -> bool {
        let n = self.x.len();
        [self.y.len(), self.z.len(), self.nx.len(), self.ny.len(), self.nz.len(), self.reachable.len()]
            .iter()
            .all(|&l| l == n)
    }
}

/// The embedded contacts of either dimension (told apart by their columns).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Columns {
    /// A planar part's.
    Plane(ContactColumns),
    /// A solid's.
    Space(SolidColumns),
}

impl From<&Object> for Columns {
    fn from(object: &Object) -> Self {
        match object {
            Object::Plane(s) => Columns::Plane(s.into()),
            Object::Space(s) => Columns::Space(s.into()),
        }
    }
}

impl Columns {
    /// Rebuild the contacts.
    pub fn to_object(&self) -> Object {
        match self {
            Columns::Plane(c) => Object::Plane(c.to_set()),
            Columns::Space(c) => Object::Space(c.to_set()),
        }
    }

    /// Number of contacts.
    pub fn len(&self) -> usize {
        match self {
            Columns::Plane(c) => c.len(),
            Columns::Space(c) => c.x.len(),
        }
    }

    /// True when empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether all columns have the same length.
    pub fn consistent(&self) -> bool {
        match self {
            Columns::Plane(c) => c.consistent(),
            Columns::Space(c) => c.consistent(),
        }
    }

    /// Which contacts a finger can touch.
    pub fn reachable(&self) -> Vec<bool> {
        let r = match self {
            Columns::Plane(c) => &c.reachable,
            Columns::Space(c) => &c.reachable,
        };
        r.iter().map(|&r| r != 0).collect()
    }
}

/// The metadata block of a map file. Nothing here depends on the backend, thread count or
/// time, so the same input gives a byte-identical file. Planar files read and write exactly
/// as before solids existed (tests/frozen.rs).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Meta {
    /// gaitmap version that wrote the file.
    pub tool_version: String,
    /// Number of contacts N.
    pub n: usize,
    /// Number of fingers K (maps M_1..M_K, D_2..D_K).
    pub fingers: usize,
    /// Physics parameters (µ, f_po, model, w_ext, finger radius; m for solids).
    pub params: Physics,
    /// Torque reference point o: the planar area centroid; for solids the volume centroid,
    /// `--origin` or the mean contact.
    pub origin: Vec<f64>,
    /// Torque scale L.
    pub torque_scale: f64,
    /// xxh3-64 of the contact data, hex.
    pub contacts_hash: String,
    /// The shape spec the contacts were sampled from, when known.
    pub shape: Option<String>,
    /// The embedded contact set.
    pub contacts: Columns,
    /// Which shard of the request a part file holds (`generate --shard`); absent in a whole
    /// file, so whole files are byte-identical to those written before shards existed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Part>,
}

/// What a part file records of its shard.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// This shard, 0..count.
    pub index: usize,
    /// Number of shards the request was cut into.
    pub count: usize,
    /// [`Meta::request_hash`] of the whole file: the parts of one request share it.
    pub request: String,
}

/// What the planar tools (the planner, slices over arc length) read from a planar file.
pub struct Planar<'m> {
    /// The physics.
    pub params: Params,
    /// The contacts.
    pub contacts: &'m ContactColumns,
    /// The area centroid o.
    pub origin: Vec2,
}

impl Meta {
    /// xxh3-64 (hex) of the whole file's metadata: the contacts, every parameter, the shape
    /// and the tool version, so that parts of different requests or versions never merge.
    pub fn request_hash(&self) -> String {
        let whole = Meta { shard: None, ..self.clone() };
        let json = serde_json::to_vec(&whole).expect("metadata serialises");
        format!("{:016x}", xxhash_rust::xxh3::xxh3_64(&json))
    }

    /// The planar part of a planar file, or an error saying that `what` needs one.
    pub fn planar(&self, what: &str) -> Result<Planar<'_>> {
        match (&self.params, &self.contacts, self.origin.as_slice()) {
            (Physics::Plane(params), Columns::Plane(contacts), &[x, y]) => {
                Ok(Planar { params: *params, contacts, origin: Vec2::new(x, y) })
            }
            _ => Err(Error::param("map file", format!("{what} works on planar maps only; this file is of a solid"))),
        }
    }
}
