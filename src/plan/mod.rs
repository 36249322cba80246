//! The finger-gait planner of SPEC §4: A* over grasps and object rotation, with rolling,
//! placing and removing fingers, searching the maps lazily (one O(k) rank lookup a test).
//!
//! Kinematics (quasi-static, rolling without sliding, paper Section 3.2): the object turns
//! about its centroid o, fixed in the world; finger f touching contact i at object rotation θ
//! has its centre at c_f = o + R(θ)·(p_i + r ν_i − o). A roll moves every contacting finger one
//! sample along the contour in the same direction d = ±1; finger f alone would turn the object
//! by Δθ_f = −d·(Δs_f / r + δφ_f), where Δs_f is the arc travelled and δφ_f = d·∠(ν_i, ν_{i+d})
//! is how much the normal turns along it in the direction of travel. The object turns by the
//! mean of the Δθ_f; the largest deviation from the mean is reported as slip.
//!
//! Costs are distances travelled by finger centres: a roll costs Σ_f |c_f after − c_f before|;
//! a removal lifts the finger by r along its normal (cost r) and parks it there; a placement
//! costs the straight distance from the parked position to the new finger centre. Fingers start
//! parked on a circle of radius L + 3r around o.

mod bound;
mod kinematics;
mod search;
mod source;
mod validate;

pub use kinematics::{rot as rotate, Kinematics};
pub use search::{plan, Objective, PlanRequest, SearchProgress, DEFAULT_MAX_MEMORY, MAX_ROTATE_DEG, PROGRESS_EVERY};
pub use source::{FileMaps, MapSource, OnDemandMaps, DENSE_PAIRS_N};
pub use validate::validate;

use serde::{Deserialize, Serialize};

/// Bytes of a hash table of `capacity` entries of `entry` bytes (buckets at load ≤ 7/8, one
/// control byte each), for the search's memory budget.
fn table_bytes(capacity: usize, entry: usize) -> usize {
    capacity * 8 / 7 * (entry + 1)
}

/// What a step does; serialised as "roll", "place" or "remove".
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Action {
    /// Every contacting finger moves one sample the same way.
    Roll,
    /// A free finger touches a contact.
    Place,
    /// A finger lifts off.
    Remove,
}

impl std::fmt::Display for Action {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // `pad` so that width and alignment flags apply.
        f.pad(match self {
            Action::Roll => "roll",
            Action::Place => "place",
            Action::Remove => "remove",
        })
    }
}

/// Degrees for messages: at most 6 significant digits, never "-0" (`--rotate 1e-300` must not
/// print 300 digits).
pub fn format_deg(deg: f64) -> String {
    if deg == 0.0 || !deg.is_finite() {
        return format!("{}", if deg == 0.0 { 0.0 } else { deg });
    }
    let magnitude = deg.abs().log10().floor();
    if (-4.0..6.0).contains(&magnitude) {
        let decimals = (5.0 - magnitude).max(0.0) as usize;
        let s = format!("{deg:.decimals$}");
        let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.') } else { &s };
        s.to_string()
    } else {
        let s = format!("{deg:.5e}");
        let (mantissa, exp) = s.split_once('e').expect("{:e} has an exponent");
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        format!("{mantissa}e{exp}")
    }
}

/// A rotation reached, for messages: [`format_deg`] of it rounded towards zero, so that the
/// figure shown can itself be planned.
pub fn format_reached_deg(deg: f64) -> String {
    format_deg(deg * (1.0 - 5e-6))
}

/// A finger in contact: its label (1-based) and contact index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FingerContact {
    /// Finger label, 1..=F.
    pub finger: usize,
    /// Contact index.
    pub index: u32,
}

/// One action of a plan.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Step {
    /// What the step does.
    pub action: Action,
    /// The acting finger (place and remove).
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub finger: Option<usize>,
    /// Every finger in contact after the step.
    pub contacts: Vec<FingerContact>,
    /// Object rotation after the step, degrees.
    pub theta_deg: f64,
    /// Distance travelled by the finger centres in this step.
    pub cost: f64,
    /// Worst per-finger rotation mismatch of a roll, degrees.
    #[serde(skip_serializing_if = "Option::is_none", default)]
    pub slip_deg: Option<f64>,
}

/// Plan totals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Totals {
    /// Number of remove actions.
    pub regrasps: usize,
    /// Number of roll steps.
    pub rolls: usize,
    /// Sum of the step costs.
    pub cost: f64,
}

/// A plan, in the JSON shape of `gaitmap plan --json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Plan {
    /// Number of contacts.
    pub n: usize,
    /// Number of fingers F.
    pub fingers: usize,
    /// Requested rotation, degrees.
    pub rotate_deg: f64,
    /// Rotation reached, degrees.
    pub achieved_deg: f64,
    /// The initial grasp.
    pub start: Vec<FingerContact>,
    /// The actions.
    pub steps: Vec<Step>,
    /// Totals.
    pub totals: Totals,
    /// Search statistics (expansions, states, seconds, memory_bytes); not part of the plan proper.
    #[serde(default)]
    pub search: serde_json::Value,
}
