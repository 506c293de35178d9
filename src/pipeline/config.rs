//! How the pipeline is run, beyond what the robot file fixes.

use super::{GuardConfig, PipelineError};
use crate::estimate::EstimatorConfig;
use crate::localize::{Aggregate, ContactAnchor};
use crate::robot::Robot;

/// How the pipeline is run, beyond what the robot file fixes.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PipelineConfig {
    /// The twist estimator Algorithm 1 (detection) watches.
    pub estimator: EstimatorConfig,
    /// The window of the Savitzky–Golay fit whose twists Algorithm 2 scores, s; `None`, or a
    /// backward-difference estimator, scores the detection estimator's own. A fit reaches back
    /// its whole window, so near the contact a long one mixes in the motion before it; detection
    /// wants the long window's steadier μ, localization the short one's (docs/decisions.md).
    pub localization_window_s: Option<f64>,
    pub aggregate: Aggregate,
    /// Also require the sensed ‖ω̄‖ > ζ_k to enable detection.
    pub gate_on_sensed: bool,
    /// Overrides the robot file's detection window Q for every segment, s.
    pub window_q_s: Option<f64>,
    /// Overrides ε_k per segment (index k − 1), m.
    pub epsilon_m: Option<Vec<f64>>,
    /// Overrides ζ_k per segment (index k − 1), rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zeta_rad_s: Option<Vec<f64>>,
    /// Where Algorithm 2's candidates hold the contact frame: {B_k} (the paper) or {B_1}.
    pub contact_anchor: ContactAnchor,
    /// The sensor guard's bounds in front of every method (a run sets the tracker's jitter).
    #[serde(skip)]
    pub guard: GuardConfig,
}

/// The default window of the twists Algorithm 2 scores, s (see
/// [`PipelineConfig::localization_window_s`]).
pub const DEFAULT_LOCALIZATION_WINDOW_S: f64 = 0.4;

impl PipelineConfig {
    /// The default configuration on `estimator`: with a Savitzky–Golay fit, Algorithm 2 scores
    /// its own [`DEFAULT_LOCALIZATION_WINDOW_S`] fit; with backward differences (no window), the
    /// detector's.
    pub fn with_estimator(estimator: EstimatorConfig) -> Self {
        let localization_window_s = match estimator {
            EstimatorConfig::SavitzkyGolay { .. } => Some(DEFAULT_LOCALIZATION_WINDOW_S),
            EstimatorConfig::Difference => None,
        };
        Self {
            estimator,
            localization_window_s,
            ..Self::default()
        }
    }

    /// Checks it against `robot`: one override per segment, a valid window Q, no option that
    /// would do nothing.
    pub fn check(&self, robot: &Robot) -> Result<(), PipelineError> {
        let n = robot.n_segments();
        for (given, what) in [(&self.epsilon_m, "epsilon"), (&self.zeta_rad_s, "zeta")] {
            if let Some(v) = given {
                if v.len() != n {
                    return Err(PipelineError::PerSegmentCount {
                        what,
                        given: v.len(),
                        segments: n,
                    });
                }
            }
        }
        if let Some(q_s) = self.window_q_s {
            if !(q_s.is_finite() && q_s >= 0.0) {
                return Err(PipelineError::BadWindow { q_s });
            }
        }
        // An option that would do nothing is refused rather than written into the results.
        if let (EstimatorConfig::Difference, Some(window_s)) =
            (self.estimator, self.localization_window_s)
        {
            return Err(PipelineError::LocalizationWindowUnused { window_s });
        }
        Ok(())
    }

    /// The estimator whose twists Algorithm 2 scores.
    pub fn localization_estimator(&self) -> EstimatorConfig {
        match (self.estimator, self.localization_window_s) {
            (EstimatorConfig::SavitzkyGolay { order, mode, .. }, Some(window_s)) => {
                EstimatorConfig::SavitzkyGolay {
                    window_s,
                    order,
                    mode,
                }
            }
            (estimator, _) => estimator,
        }
    }
}

impl Default for PipelineConfig {
    fn default() -> Self {
        Self {
            estimator: EstimatorConfig::default(),
            localization_window_s: Some(DEFAULT_LOCALIZATION_WINDOW_S),
            aggregate: Aggregate::Mean,
            gate_on_sensed: false,
            window_q_s: None,
            epsilon_m: None,
            zeta_rad_s: None,
            contact_anchor: ContactAnchor::Base,
            guard: GuardConfig::default(),
        }
    }
}
