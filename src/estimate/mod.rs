//! Sensed relative poses of each end disk (eqs 23–24) and the estimators of their twist.

mod difference;
mod fit_window;
mod power_sums;
mod relative;
mod replay;
mod savitzky_golay;
mod savitzky_golay_refit;
mod twist;

pub use difference::BackwardDifference;
pub use fit_window::{FitMode, FitWindow};
pub use power_sums::{FitAt, PowerSums, CHANNELS};
pub use relative::{disk_pose_from_sensor, relative_pose, RelativePose};
pub use replay::{forget_before, TwistReplay};
pub use savitzky_golay::{SavitzkyGolay, REBUILD_WINDOWS};
pub use savitzky_golay_refit::SavitzkyGolayRefit;
pub use twist::{
    EstimatorConfig, EstimatorError, EstimatorKind, SensedTwist, TwistEstimator, DEFAULT_ORDER,
    DEFAULT_WINDOW_S,
};
