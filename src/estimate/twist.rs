//! The twist-estimator seam: how sensed end-disk poses become a sensed twist, and the delay that
//! costs. docs/design.md ("The sensed twist is the crux") explains why this is configurable.

use super::{BackwardDifference, FitMode, RelativePose, SavitzkyGolay};
use crate::math::{Mat3, Vec3};
use crate::screw::Twist;

/// A sensed twist of end disk k relative to {B_k}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensedTwist {
    /// The instant the estimate describes, s.
    pub t_s: f64,
    /// The instant it became available (the newest sample it used), s; ≥ `t_s`.
    pub available_s: f64,
    /// Estimated end-disk position at `t_s` in {B_k}, m.
    pub p_g_in_b: Vec3,
    /// Estimated end-disk orientation at `t_s` in {B_k}.
    pub r_g_in_b: Mat3,
    /// v of the end-disk origin and ω, in {B_k}.
    pub twist: Twist,
}

/// A streaming estimator of an end disk's twist from its relative poses.
pub trait TwistEstimator: Send {
    /// Feeds one relative pose (time strictly after the previous one); returns the estimate that
    /// this sample completes, if any.
    fn push(&mut self, pose: &RelativePose) -> Option<SensedTwist>;
    /// The look-ahead it needs: `available_s − t_s` of its estimates at a sample period `dt_s`.
    /// It adds to every detection latency.
    fn delay_s(&self, dt_s: f64) -> f64;
    /// A short name for reports, e.g. `savitzky-golay(causal, order 2, 0.40 s)`.
    fn describe(&self) -> String;
}

/// Why an estimator cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EstimatorError {
    #[error("estimator window must be positive and finite, got {window_s} s")]
    BadWindow { window_s: f64 },
    #[error("polynomial order must be 1 to 4, got {order}")]
    BadOrder { order: usize },
}

/// Which estimator to build, as a user configures it.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum EstimatorConfig {
    /// The paper's plain backward difference of consecutive samples.
    Difference,
    /// A local polynomial fit on SE(3) over a window.
    SavitzkyGolay {
        window_s: f64,
        order: usize,
        mode: FitMode,
    },
}

/// Which family of estimator, without its parameters: what a scene's `estimator = ".."` and the
/// CLI's `--estimator` name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Deserialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum EstimatorKind {
    /// Local polynomial fit on SE(3) (the default).
    #[value(alias = "sg")]
    SavitzkyGolay,
    /// The paper's plain backward difference of consecutive samples.
    #[value(alias = "diff")]
    Difference,
}

/// The default Savitzky–Golay window, s (see [`EstimatorConfig::default`]).
pub const DEFAULT_WINDOW_S: f64 = 0.6;
/// The default Savitzky–Golay polynomial order.
pub const DEFAULT_ORDER: usize = 2;

impl Default for EstimatorConfig {
    /// A causal quadratic fit over 0.6 s, chosen on the simulated catalogue (docs/decisions.md,
    /// "Twist estimators"): against the first design card's 0.4 s it cuts the worst detection latency from
    /// 1.7 to 0.7 s and misses fewer contacts, for 0.02–0.06 s of median latency. Algorithm 2
    /// scores its own shorter fit (`PipelineConfig::localization_window_s`).
    fn default() -> Self {
        Self::SavitzkyGolay {
            window_s: DEFAULT_WINDOW_S,
            order: DEFAULT_ORDER,
            mode: FitMode::Causal,
        }
    }
}

impl EstimatorConfig {
    /// Its family.
    pub fn kind(&self) -> EstimatorKind {
        match self {
            Self::Difference => EstimatorKind::Difference,
            Self::SavitzkyGolay { .. } => EstimatorKind::SavitzkyGolay,
        }
    }

    pub fn build(&self) -> Result<Box<dyn TwistEstimator>, EstimatorError> {
        Ok(match *self {
            Self::Difference => Box::new(BackwardDifference::default()),
            Self::SavitzkyGolay {
                window_s,
                order,
                mode,
            } => Box::new(SavitzkyGolay::new(window_s, order, mode)?),
        })
    }
}
