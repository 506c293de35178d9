//! Free-motion statistics of the SMD μ_k, learned from calibration runs and stored beside the
//! robots (`scenes/calibration/*.toml`): what a sequential test needs to normalise μ_k, which in
//! free motion grows as ‖ω‖ falls (the sensed axis is less certain when the segment moves less).
//! A method reads them from the file; it never learns them from the trial it scores.

use serde::{Deserialize, Serialize};

/// μ_k in free motion per bin of the model's ‖ω‖, for one robot and one twist estimator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmdCalibration {
    /// The robot file's `name`.
    pub robot: String,
    /// The causal Savitzky–Golay window the statistics were measured with, s (order 2).
    pub window_s: f64,
    /// Where the statistics come from (scene, seeds, tracker), for people.
    pub source: String,
    pub segments: Vec<SegmentStats>,
}

/// One segment's free-motion μ_k: bin i holds ‖ω‖ in [edges[i], edges[i + 1]) (the last is open
/// above).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentStats {
    pub segment: usize,
    pub omega_edges_rad_s: Vec<f64>,
    pub mean_m: Vec<f64>,
    pub std_m: Vec<f64>,
    pub samples: Vec<usize>,
}

impl SegmentStats {
    /// (mean, standard deviation) of free-motion μ at ‖ω‖ = `omega_rad_s`.
    pub fn at(&self, omega_rad_s: f64) -> (f64, f64) {
        let i = self
            .omega_edges_rad_s
            .partition_point(|e| *e <= omega_rad_s)
            .saturating_sub(1)
            .min(self.mean_m.len().saturating_sub(1));
        (self.mean_m[i], self.std_m[i])
    }
}

/// The calibrations built into axode (`scenes/calibration/`).
static EMBEDDED: &[&str] = &[include_str!(
    "../../scenes/calibration/bajo2012-smd-0.3s.toml"
)];

impl SmdCalibration {
    /// The built-in calibration of robot `name` for a `window_s` fit, if there is one.
    pub fn embedded(robot: &str, window_s: f64) -> Option<Self> {
        EMBEDDED
            .iter()
            .filter_map(|text| toml::from_str::<SmdCalibration>(text).ok())
            .find(|c| c.robot == robot && (c.window_s - window_s).abs() < 1e-9)
    }

    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a calibration is plain data")
    }
}
