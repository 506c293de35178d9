//! The serde layer: the scene file exactly as people write it (units in the key names), with
//! the byte span of every value kept so that validation can point at it.
//!
//! Every table denies unknown keys, so a misspelt key is an error rather than a silently
//! ignored one. Choices (`kind`, `reaction`, `estimator`, ...) are closed enums, so a misspelt
//! choice is a parse error at its value. Nothing here checks ranges; see `validate.rs`.
//!
//! Keys that only some variants use (the shape keys of an obstacle, the keys of a quintic or a
//! waypoint trajectory) are all optional here, so that validation can say "`center_mm` does not
//! apply to a rod" at the key instead of serde's less helpful "unknown variant".

use std::collections::BTreeMap;
use std::path::Path;

use serde::Deserialize;
use toml::Spanned;

use super::error::{line_column, ScenarioError};
use super::model::Reaction;
use crate::estimate::{EstimatorKind, FitMode};
use crate::localize::{Aggregate, ContactAnchor};

pub(crate) type S<T> = Spanned<T>;

/// The whole file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawScenario {
    #[serde(default)]
    pub description: Option<S<String>>,
    #[serde(default)]
    pub robot: Option<S<String>>,
    #[serde(default)]
    pub duration_s: Option<S<f64>>,
    #[serde(default)]
    pub seed: Option<S<i64>>,
    #[serde(default)]
    pub trials: Option<S<i64>>,
    #[serde(default)]
    pub reaction: Option<S<Reaction>>,
    #[serde(default)]
    pub trajectory: Option<S<RawTrajectory>>,
    #[serde(default)]
    pub obstacle: Vec<S<RawObstacle>>,
    #[serde(default)]
    pub sensors: Option<S<RawSensors>>,
    #[serde(default)]
    pub pipeline: Option<S<RawPipeline>>,
    #[serde(default)]
    pub physics: Option<S<RawPhysics>>,
    #[serde(default)]
    pub controller: Option<S<RawController>>,
    #[serde(default)]
    pub measure: Option<S<RawMeasure>>,
    #[serde(default)]
    pub expect: Option<S<RawExpect>>,
}

/// `[measure]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawMeasure {
    #[serde(default)]
    pub decoupling: Option<S<bool>>,
}

/// `[trajectory]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTrajectory {
    pub kind: S<RawTrajectoryKind>,
    #[serde(default)]
    pub psi_start_deg: Option<S<Vec<S<f64>>>>,
    #[serde(default)]
    pub psi_end_deg: Option<S<Vec<S<f64>>>>,
    #[serde(default)]
    pub t_start_s: Option<S<f64>>,
    #[serde(default)]
    pub duration_s: Option<S<f64>>,
    #[serde(default)]
    pub waypoint: Option<S<Vec<S<RawWaypoint>>>>,
    #[serde(default)]
    pub base_start: Option<S<RawBaseJoints>>,
    #[serde(default)]
    pub base_end: Option<S<RawBaseJoints>>,
    #[serde(default)]
    pub point: Option<S<Vec<S<RawTaskPoint>>>>,
    #[serde(default)]
    pub origin: Option<S<RawPathOrigin>>,
    #[serde(default)]
    pub lambda_mm2: Option<S<f64>>,
    #[serde(default)]
    pub servo_period_s: Option<S<f64>>,
}

/// `{ insertion_mm = .., roll_deg = .. }`: the base joints (each 0 when left out).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBaseJoints {
    #[serde(default)]
    pub insertion_mm: Option<S<f64>>,
    #[serde(default)]
    pub roll_deg: Option<S<f64>>,
}

/// Where a task-space path's points are measured from: the world {W}, or the model's tip at
/// the start (the seed's paths start at (0, 0)).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawPathOrigin {
    World,
    Start,
}

/// One `[[trajectory.point]]` of a task-space path.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawTaskPoint {
    pub t_s: S<f64>,
    pub p_mm: S<[f64; 3]>,
}

/// `kind = "quintic" | "waypoints" | "task-space"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawTrajectoryKind {
    Quintic,
    Waypoints,
    TaskSpace,
}

/// One `[[trajectory.waypoint]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawWaypoint {
    pub t_s: S<f64>,
    pub psi_deg: S<Vec<S<f64>>>,
    #[serde(default)]
    pub base: Option<S<RawBaseJoints>>,
}

/// One `[[obstacle]]`: either `hit = { .. }` or `kind = ".."` with that shape's keys.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawObstacle {
    #[serde(default)]
    pub name: Option<S<String>>,
    #[serde(default)]
    pub hit: Option<S<RawHit>>,
    #[serde(default)]
    pub kind: Option<S<RawShapeKind>>,
    #[serde(default)]
    pub a_mm: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub b_mm: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub radius_mm: Option<S<f64>>,
    #[serde(default)]
    pub length_mm: Option<S<f64>>,
    #[serde(default)]
    pub center_mm: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub half_extents_mm: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub rotation_deg: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub point_mm: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub normal: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub path: Option<S<String>>,
    #[serde(default)]
    pub position_mm: Option<S<[f64; 3]>>,
    #[serde(default)]
    pub scale: Option<S<f64>>,
    #[serde(default)]
    pub friction: Option<S<f64>>,
    #[serde(default)]
    pub compliance: Option<S<RawCompliance>>,
}

/// `hit = { segment = 2, disk = 4, at_s = 3.0 }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawHit {
    pub segment: S<i64>,
    pub disk: S<i64>,
    pub at_s: S<f64>,
}

/// `kind = "rod" | "box" | "sphere" | "half-space" | "mesh" | "wall"` (a wall only with `hit`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawShapeKind {
    Rod,
    Box,
    Sphere,
    HalfSpace,
    Mesh,
    Wall,
}

impl RawShapeKind {
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Rod => "rod",
            Self::Box => "box",
            Self::Sphere => "sphere",
            Self::HalfSpace => "half-space",
            Self::Mesh => "mesh",
            Self::Wall => "wall",
        }
    }
}

/// `compliance = { stiffness_n_m = .., damping_n_s_m = .. }`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawCompliance {
    pub stiffness_n_m: S<f64>,
    #[serde(default)]
    pub damping_n_s_m: Option<S<f64>>,
}

/// `[sensors]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSensors {
    #[serde(default)]
    pub preset: Option<S<String>>,
    #[serde(default)]
    pub rate_hz: Option<S<f64>>,
    #[serde(default)]
    pub jitter_position_mm: Option<S<f64>>,
    #[serde(default)]
    pub jitter_rotation_deg: Option<S<f64>>,
    #[serde(default)]
    pub accuracy_position_mm: Option<S<f64>>,
    #[serde(default)]
    pub accuracy_rotation_deg: Option<S<f64>>,
    #[serde(default)]
    pub latency_s: Option<S<f64>>,
    #[serde(default)]
    pub dropout_probability: Option<S<f64>>,
    #[serde(default)]
    pub quantization_position_mm: Option<S<f64>>,
    #[serde(default)]
    pub quantization_rotation_deg: Option<S<f64>>,
    #[serde(default)]
    pub add_mounts: Option<S<Vec<S<i64>>>>,
    /// A load-cell preset's name, or `"none"`.
    #[serde(default)]
    pub load_cells: Option<S<String>>,
    /// `[[sensors.fault]]`: faults injected into the tracker's samples.
    #[serde(default)]
    pub fault: Option<S<Vec<S<RawFault>>>>,
}

/// One `[[sensors.fault]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawFault {
    pub kind: S<String>,
    #[serde(default)]
    pub sensor: Option<S<i64>>,
    #[serde(default)]
    pub start_s: Option<S<f64>>,
    #[serde(default)]
    pub duration_s: Option<S<f64>>,
    #[serde(default)]
    pub magnitude_mm: Option<S<f64>>,
    #[serde(default)]
    pub magnitude_deg: Option<S<f64>>,
}

/// `[pipeline]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPipeline {
    #[serde(default)]
    pub estimator: Option<S<EstimatorKind>>,
    #[serde(default)]
    pub window_s: Option<S<f64>>,
    #[serde(default)]
    pub order: Option<S<i64>>,
    #[serde(default)]
    pub mode: Option<S<FitMode>>,
    #[serde(default)]
    pub localization_window_s: Option<S<f64>>,
    #[serde(default)]
    pub aggregate: Option<S<Aggregate>>,
    #[serde(default)]
    pub gate_on_sensed: Option<S<bool>>,
    #[serde(default)]
    pub window_q_s: Option<S<f64>>,
    #[serde(default)]
    pub epsilon_mm: Option<S<Vec<S<f64>>>>,
    #[serde(default)]
    pub contact_anchor: Option<S<ContactAnchor>>,
}

/// `[physics]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPhysics {
    #[serde(default)]
    pub dt_s: Option<S<f64>>,
    #[serde(default)]
    pub solver_iterations: Option<S<i64>>,
    #[serde(default)]
    pub actuation_yield: Option<S<f64>>,
    /// `"off"`, `"robot"` or a Coulomb coefficient; checked in validation, so that a wrong
    /// type gets the same message as a wrong value.
    #[serde(default)]
    pub line_friction: Option<S<toml::Value>>,
    #[serde(default)]
    pub tip_payload_g: Option<S<f64>>,
}

/// `[controller]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawController {
    #[serde(default)]
    pub kind: Option<S<RawControllerKind>>,
    #[serde(default)]
    pub kp_per_s: Option<S<f64>>,
    #[serde(default)]
    pub kd: Option<S<f64>>,
    #[serde(default)]
    pub kappa: Option<S<f64>>,
    #[serde(default)]
    pub max_correction_deg: Option<S<f64>>,
}

/// `kind = "open-loop" | "tiered"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum RawControllerKind {
    OpenLoop,
    Tiered,
}

/// `[expect]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawExpect {
    #[serde(default)]
    pub detect: Option<S<Vec<S<i64>>>>,
    /// `max_latency_s = { 2 = 1.0, 3 = 0.8 }`: segment (a TOML key) → bound, s.
    #[serde(default)]
    pub max_latency_s: Option<S<BTreeMap<S<String>, S<f64>>>>,
    #[serde(default)]
    pub localization_tolerance_disks: Option<S<i64>>,
    #[serde(default)]
    pub no_false_detections: Option<S<bool>>,
    /// `[expect.method."NAME:k=v"]`: the same keys for another method, run beside the paper's.
    #[serde(default)]
    pub method: Option<S<BTreeMap<S<String>, S<RawExpect>>>>,
}

/// Parses `text` into the raw scene; TOML errors become [`ScenarioError::Parse`] with the line
/// and column of the parser's span.
pub(crate) fn parse(text: &str, path: &Path) -> Result<RawScenario, ScenarioError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e
            .span()
            .map_or((1, 1), |span| line_column(text, span.start));
        ScenarioError::Parse {
            path: path.to_path_buf(),
            line,
            column,
            message: e.message().trim_end().to_owned(),
        }
    })
}
