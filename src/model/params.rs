//! Physics parameters of one map run, validated once at the edge.

use super::domain::show;
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Which pull-off balance the re-grasping map D_k uses (SPEC §1).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum AdhesionModel {
    /// The remaining fingers also stick: b_D = −w_ext + f_po·G_ρ n_ρ + f_po·Σ_R G_i n_i.
    #[default]
    Exact,
    /// The paper's Eq. 7 literally: b_D = −w_ext + f_po·G_ρ n_ρ (remaining fingers only push).
    Eq7,
}

impl std::str::FromStr for AdhesionModel {
    type Err = Error;

    fn from_str(s: &str) -> Result<Self> {
        match s {
            "exact" => Ok(AdhesionModel::Exact),
            "eq7" => Ok(AdhesionModel::Eq7),
            _ => Err(Error::param("--adhesion-model", format!("'{s}' (expected exact or eq7)"))),
        }
    }
}

/// Friction, adhesion, external wrench and finger size.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Coulomb friction coefficient µ ≥ 0.
    pub mu: f64,
    /// Pull-off (adhesion) force f_po ≥ 0 (`--adhesion`).
    #[serde(rename = "adhesion")]
    pub pull_off: f64,
    /// D_k balance model.
    pub adhesion_model: AdhesionModel,
    /// External wrench (F_x, F_y, T_z) acting at the centroid, T_z in force × length.
    pub wext: [f64; 3],
    /// Finger disc radius r > 0.
    pub radius: f64,
}

impl Params {
    /// Check every value; the message names the command-line flag.
    pub fn validate(&self) -> Result<()> {
        check_values(self.mu, self.pull_off, self.radius, &self.wext)
    }

    /// True when b = 0 for every tuple: no adhesion and no external wrench.
    pub fn unloaded(&self) -> bool {
        self.pull_off == 0.0 && self.wext == [0.0; 3]
    }

    /// True when every feasible tuple holds: with f_po > 0 and w_ext = 0 the contact forces
    /// c_i = f_po·n_i (nonzero, each on its cone's axis) balance b_M = f_po·Σ G_i n_i exactly
    /// (SPEC §1), whether b_M is zero or not, so no test is needed (docs/MODEL.md).
    pub fn witnessed(&self) -> bool {
        self.pull_off > 0.0 && self.wext == [0.0; 3]
    }
}

/// µ and f_po finite and ≥ 0, r finite and > 0, w_ext finite: the checks of both dimensions.
pub(crate) fn check_values(mu: f64, pull_off: f64, radius: f64, wext: &[f64]) -> Result<()> {
    finite_nonneg("--mu", mu)?;
    finite_nonneg("--adhesion", pull_off)?;
    super::domain::finite_positive("--radius", radius)?;
    if wext.iter().any(|v| !v.is_finite()) {
        return Err(Error::param("--wext", "components must be finite numbers"));
    }
    Ok(())
}

fn finite_nonneg(name: &str, v: f64) -> Result<()> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(Error::param(name, format!("{} (must be a finite number ≥ 0)", show(v))))
    }
}
