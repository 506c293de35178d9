//! Per-segment detection and localization over a stream of samples (simulated or replayed).
//!
//! For each segment k whose base (sensor k−1, or the world origin when no base sensor is
//! mounted) and end disk (sensor k) are tracked, every sample with both poses gives a relative
//! pose (eqs 23–24), the segment's twist estimator turns those into sensed twists, and the
//! segment's detector (Algorithm 1) watches them. When it detects, Algorithm 2 runs over the
//! detection window. Dropouts are skipped.

mod config;
mod creep;
mod decimated;
mod error;
mod guard;
mod paper_detector;
mod paper_localizer;
mod poses;
mod reading;
mod record_log;
mod smd_stage;
mod streaming;

pub use config::{PipelineConfig, DEFAULT_LOCALIZATION_WINDOW_S};
pub use decimated::Decimated;
pub use error::PipelineError;
pub use guard::{
    GuardConfig, SensorFault, SensorGuard, SPIKE_RETURN_S, STALE_MOVE_M, STALE_TURN_RAD,
};
pub use paper_detector::PaperDetector;
pub use paper_localizer::PaperLocalizer;
pub use poses::{nearest_instant, CommandHistory, SegmentSensors};
pub use reading::{read_detection_order, Affected, Reading};
pub use record_log::{RecordLog, KEPT_RECORDS, NO_RECORDS};
pub use smd_stage::SmdStage;
pub use streaming::{Pipeline, PipelineEvent, SegmentOutcome, SmdRecord};
