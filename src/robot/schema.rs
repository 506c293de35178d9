//! The serde layer: the robot file exactly as people write it (units in the key names), with the
//! byte span of every value kept so that validation can point at it.
//!
//! Every table denies unknown keys, so a misspelt key is an error rather than a silently
//! ignored one. Nothing here checks values; see `validate.rs`.

use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::error::{line_column, RobotError};
use super::model::{ActuatorKind, Drive, Routing, Skeleton};

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawRobot {
    pub name: Spanned<String>,
    #[serde(default)]
    pub description: Option<String>,
    /// Optional here so that a file without `[[segment]]` gets the validation message "at least
    /// one segment" rather than a bare "missing field".
    #[serde(default)]
    pub segment: Option<Spanned<Vec<Spanned<RawSegment>>>>,
    #[serde(default)]
    pub sensor: Vec<Spanned<RawSensor>>,
    #[serde(default)]
    pub base: Option<Spanned<RawBase>>,
    #[serde(default)]
    pub guard: Option<RawGuard>,
}

/// `[guard]`: what the sensor guard needs to know of the robot's shape.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGuard {
    #[serde(default)]
    pub creep_bound_mm: Option<Spanned<f64>>,
}

/// `[base]`: the base's actuated joints.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBase {
    #[serde(default)]
    pub insertion_mm: Option<Spanned<[f64; 2]>>,
    #[serde(default)]
    pub roll: Option<Spanned<bool>>,
}

/// One `[[segment]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSegment {
    pub length_mm: Spanned<f64>,
    pub disks: Spanned<i64>,
    pub disk_height_mm: Spanned<f64>,
    pub disk_radius_mm: Spanned<f64>,
    pub bending_stiffness_n_m2: Spanned<f64>,
    #[serde(default)]
    pub gap_limit_deg: Option<Spanned<f64>>,
    #[serde(default)]
    pub skeleton: Option<Spanned<Skeleton>>,
    pub actuation: RawActuation,
    pub detection: RawDetection,
}

/// `[segment.actuation]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawActuation {
    pub kind: Spanned<ActuatorKind>,
    pub count: Spanned<i64>,
    pub pitch_radius_mm: Spanned<f64>,
    pub phase_deg: Spanned<f64>,
    pub routing: Spanned<Routing>,
    pub drive: Spanned<Drive>,
    #[serde(default)]
    pub line_friction: Option<Spanned<f64>>,
    #[serde(default)]
    pub line_viscous_n_s_m: Option<Spanned<f64>>,
    #[serde(default)]
    pub max_tension_n: Option<Spanned<f64>>,
}

/// `[segment.detection]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawDetection {
    pub epsilon_mm: Spanned<f64>,
    pub zeta_rad_s: Spanned<f64>,
    pub window_s: Spanned<f64>,
}

/// One `[[sensor]]` table.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensor {
    pub id: Spanned<i64>,
    #[serde(default)]
    pub offset_mm: Option<Spanned<[f64; 3]>>,
    #[serde(default)]
    pub rotation_deg: Option<Spanned<[f64; 3]>>,
    #[serde(default)]
    pub rate_hz: Option<Spanned<f64>>,
}

/// Parses `text` into the raw description; TOML errors become [`RobotError::Parse`] with the
/// line and column of the parser's span.
pub(crate) fn parse(text: &str, path: &Path) -> Result<RawRobot, RobotError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e
            .span()
            .map_or((1, 1), |span| line_column(text, span.start));
        RobotError::Parse {
            path: path.to_path_buf(),
            line,
            column,
            message: e.message().trim_end().to_owned(),
        }
    })
}
