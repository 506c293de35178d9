//! Why a pipeline cannot be built or run.

use crate::estimate::EstimatorError;
use crate::kinematics::KinematicsError;

/// Why a pipeline cannot be built or run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    #[error(transparent)]
    Estimator(#[from] EstimatorError),
    #[error("segment {segment}: {source}")]
    Kinematics {
        segment: usize,
        source: KinematicsError,
    },
    #[error("{what} overrides give {given} values for a robot of {segments} segments")]
    PerSegmentCount {
        what: &'static str,
        given: usize,
        segments: usize,
    },
    #[error(transparent)]
    Method(#[from] crate::method::MethodError),
    #[error(
        "a localization window ({window_s} s) needs a Savitzky–Golay estimator: backward \
         differences have no window (leave localization_window_s unset)"
    )]
    LocalizationWindowUnused { window_s: f64 },
    #[error("detection window Q must be finite and ≥ 0, got {q_s} s")]
    BadWindow { q_s: f64 },
    #[error("sample at t = {t_s} s has {got} segment commands, the robot has {expected} segments")]
    SampleShape {
        t_s: f64,
        got: usize,
        expected: usize,
    },
    #[error(
        "sample at t = {t_s} s has a load-cell reading of {got} tensions, the robot has \
         {expected} actuation lines"
    )]
    LoadCellShape {
        t_s: f64,
        got: usize,
        expected: usize,
    },
}
