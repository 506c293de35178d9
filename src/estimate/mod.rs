//! Sensed relative poses of each end disk (eqs 23–24) and the estimators of their twist.

mod difference;
mod relative;
mod savitzky_golay;
mod twist;

pub use difference::BackwardDifference;
pub use relative::{disk_pose_from_sensor, relative_pose, RelativePose};
pub use savitzky_golay::{FitMode, SavitzkyGolay};
pub use twist::{
    EstimatorConfig, EstimatorError, EstimatorKind, SensedTwist, TwistEstimator, DEFAULT_ORDER,
    DEFAULT_WINDOW_S,
};
