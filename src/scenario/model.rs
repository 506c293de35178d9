//! The scene as the rest of axode uses it: everything in SI (m, rad, s, N), validated.

use std::path::{Path, PathBuf};

use crate::estimate::EstimatorConfig;
use crate::localize::{Aggregate, ContactAnchor};
use crate::pipeline::PipelineConfig;
use crate::sample::{Psi, PsiDot};
use crate::sim::{Compliance, Obstacle, SimConfig};
use crate::synth::QuinticTrajectory;

use super::error::ScenarioError;

/// One named scenario: a robot, what it is commanded to do, what it may hit, how it is watched
/// and how the pipeline runs, and what the run must show.
///
/// Built only by [`Scenario::load`] / [`Scenario::from_toml_str`], which validate it against
/// the robot it names, so code that receives a `Scenario` may rely on every invariant
/// documented on its fields.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Scenario {
    /// The scene file's stem (`scenes/rod-seg2.toml` → `rod-seg2`).
    pub name: String,
    /// One line for people (`axode list`); never empty, never more than one line.
    pub description: String,
    /// The robot file, resolved against the scene file's directory; it exists and loads.
    pub robot_file: PathBuf,
    /// The commanded ψ(t); one ψ per robot segment.
    pub trajectory: Trajectory,
    /// Obstacles in file order; names unique.
    pub obstacles: Vec<ObstacleSpec>,
    pub sensors: SensorSpec,
    pub pipeline: PipelineSpec,
    pub physics: PhysicsSpec,
    /// What the controller does once a segment detects a contact.
    pub reaction: Reaction,
    /// Simulated time of one trial, s (> 0).
    pub duration_s: f64,
    /// Seed of trial 0 (the run loop derives the seeds of later trials from it).
    pub seed: u64,
    /// Number of trials (≥ 1).
    pub trials: usize,
    pub expect: Expect,
}

/// The commanded configuration ψ(t) of every segment.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Trajectory {
    /// Section VIII's quintic from `psi_start` to `psi_end` over `duration_s` from `t_start_s`,
    /// zero velocity and acceleration at both ends, constant outside.
    Quintic {
        psi_start: Vec<Psi>,
        psi_end: Vec<Psi>,
        /// ≥ 0, s.
        t_start_s: f64,
        /// > 0, s.
        duration_s: f64,
    },
    /// `(t_s, ψ)` pairs, times ≥ 0 and strictly increasing, at least one: a quintic blend
    /// (zero velocity and acceleration at each waypoint) between consecutive waypoints,
    /// constant before the first and after the last.
    Waypoints { points: Vec<(f64, Vec<Psi>)> },
}

impl Trajectory {
    /// ψ(t) and ψ̇(t), one entry per segment.
    pub fn at(&self, t_s: f64) -> (Vec<Psi>, Vec<PsiDot>) {
        match self {
            Self::Quintic {
                psi_start,
                psi_end,
                t_start_s,
                duration_s,
            } => QuinticTrajectory {
                psi_start: psi_start.clone(),
                psi_end: psi_end.clone(),
                t_start_s: *t_start_s,
                duration_s: *duration_s,
            }
            .at(t_s),
            Self::Waypoints { points } => {
                let hold = |psi: &Vec<Psi>| (psi.clone(), vec![PsiDot::default(); psi.len()]);
                let Some((first, last)) = points.first().zip(points.last()) else {
                    return (Vec::new(), Vec::new());
                };
                if t_s.is_nan() || t_s <= first.0 {
                    return hold(&first.1);
                }
                if t_s >= last.0 {
                    return hold(&last.1);
                }
                // The piece [t_i, t_{i+1}) that holds t: the last waypoint at or before t.
                let i = points.partition_point(|(t, _)| *t <= t_s) - 1;
                let (t0, p0) = &points[i];
                let (t1, p1) = &points[i + 1];
                QuinticTrajectory {
                    psi_start: p0.clone(),
                    psi_end: p1.clone(),
                    t_start_s: *t0,
                    duration_s: t1 - t0,
                }
                .at(t_s)
            }
        }
    }

    /// The number of segments it commands.
    pub fn n_segments(&self) -> usize {
        match self {
            Self::Quintic { psi_start, .. } => psi_start.len(),
            Self::Waypoints { points } => points.first().map_or(0, |(_, p)| p.len()),
        }
    }

    /// When the motion ends (it is constant afterwards), s.
    pub fn end_s(&self) -> f64 {
        match self {
            Self::Quintic {
                t_start_s,
                duration_s,
                ..
            } => t_start_s + duration_s,
            Self::Waypoints { points } => points.last().map_or(0.0, |(t, _)| *t),
        }
    }
}

/// One obstacle of the scene.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleSpec {
    /// An obstacle with its shape given in the world frame (mesh paths already resolved
    /// against the scene file's directory).
    Explicit(Obstacle),
    /// A rod to be placed where disk `disk` of segment `segment` will be at `at_s` on its free
    /// (contact-free) path, so that the commanded motion runs into it then. The placement is
    /// the run loop's job: it needs the kinematics of the robot.
    Hit {
        name: String,
        /// 1-based segment, ≤ n.
        segment: usize,
        /// 1-based disk of that segment, 1..=N_k (disk 0, the base, cannot be hit).
        disk: usize,
        /// ≥ 0 and ≤ the scene's duration, s.
        at_s: f64,
        /// Rod radius, m (> 0; default 3 mm).
        radius_m: f64,
        /// Rod length, m (> 0; default 60 mm).
        length_m: f64,
        /// Coulomb friction coefficient (≥ 0; default 0.5).
        friction: f64,
        compliance: Option<Compliance>,
    },
}

impl ObstacleSpec {
    /// The obstacle's name.
    pub fn name(&self) -> &str {
        match self {
            Self::Explicit(o) => &o.name,
            Self::Hit { name, .. } => name,
        }
    }
}

/// Which virtual tracker, and what of its preset to change.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SensorSpec {
    /// One of [`SENSOR_PRESETS`].
    pub preset: String,
    pub overrides: SensorOverrides,
    /// Sensor ids the scenario mounts beyond the robot file's (identity offset, the rate of the
    /// robot's own sensors): a study may track a disk the robot as built does not (DESectBot has only a tip
    /// sensor; per-segment detection needs one at every segment end).
    pub add_mounts: Vec<usize>,
}

/// The tracker presets a scene may name.
pub const SENSOR_PRESETS: [&str; 3] = ["trakstar", "aurora", "ideal"];

impl Default for SensorSpec {
    fn default() -> Self {
        Self {
            preset: "trakstar".into(),
            overrides: SensorOverrides::default(),
            add_mounts: Vec::new(),
        }
    }
}

/// Changes to a tracker preset, SI; `None` keeps the preset's value.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SensorOverrides {
    /// Sample rate, Hz (> 0).
    pub rate_hz: Option<f64>,
    /// Standard deviation of white position noise per coordinate, m (≥ 0).
    pub jitter_position_m: Option<f64>,
    /// Standard deviation of white rotation noise, rad (≥ 0).
    pub jitter_rotation_rad: Option<f64>,
    /// Static (position-dependent) position error, m (≥ 0).
    pub accuracy_position_m: Option<f64>,
    /// Static rotation error, rad (≥ 0).
    pub accuracy_rotation_rad: Option<f64>,
    /// Delay from measurement to delivery, s (≥ 0).
    pub latency_s: Option<f64>,
    /// Probability that a sample is missing, in [0, 1].
    pub dropout_probability: Option<f64>,
    /// Position quantum, m (≥ 0; 0 = none).
    pub quantization_position_m: Option<f64>,
    /// Rotation quantum, rad (≥ 0; 0 = none).
    pub quantization_rotation_rad: Option<f64>,
}

/// How the detection pipeline runs; mirrors [`PipelineConfig`].
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PipelineSpec {
    pub estimator: EstimatorConfig,
    /// Window of the fit Algorithm 2 scores, s (Savitzky–Golay only).
    pub localization_window_s: Option<f64>,
    pub aggregate: Aggregate,
    /// Also gate on the sensed ‖ω̄‖.
    pub gate_on_sensed: bool,
    /// Overrides the robot file's detection window Q, s (≥ 0).
    pub window_q_s: Option<f64>,
    /// Overrides ε_k, m (> 0), exactly one per segment.
    pub epsilon_m: Option<Vec<f64>>,
    /// Where Algorithm 2 holds the contact frame (not written when it is the paper's {B_k}).
    #[serde(skip_serializing_if = "is_base_anchor")]
    pub contact_anchor: ContactAnchor,
}

fn is_base_anchor(a: &ContactAnchor) -> bool {
    *a == ContactAnchor::Base
}

impl PipelineSpec {
    /// The pipeline's own configuration.
    pub fn to_config(&self) -> PipelineConfig {
        PipelineConfig {
            estimator: self.estimator,
            localization_window_s: self.localization_window_s,
            aggregate: self.aggregate,
            gate_on_sensed: self.gate_on_sensed,
            window_q_s: self.window_q_s,
            epsilon_m: self.epsilon_m.clone(),
            contact_anchor: self.contact_anchor,
        }
    }
}

impl From<PipelineConfig> for PipelineSpec {
    fn from(c: PipelineConfig) -> Self {
        Self {
            estimator: c.estimator,
            localization_window_s: c.localization_window_s,
            aggregate: c.aggregate,
            gate_on_sensed: c.gate_on_sensed,
            window_q_s: c.window_q_s,
            epsilon_m: c.epsilon_m,
            contact_anchor: c.contact_anchor,
        }
    }
}

impl Default for PipelineSpec {
    /// [`PipelineConfig::default`].
    fn default() -> Self {
        PipelineConfig::default().into()
    }
}

/// Overrides of the simulator's [`SimConfig`]; `None` keeps the base value.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct PhysicsSpec {
    /// Physics step, s (> 0).
    pub dt_s: Option<f64>,
    /// Solver iterations per step (≥ 1).
    pub solver_iterations: Option<usize>,
    /// Compliant actuation lines, their stiffness as a multiple of k_len (> 0); see
    /// [`SimConfig::actuation_yield`].
    pub actuation_yield: Option<f64>,
}

impl PhysicsSpec {
    /// `base` with this scene's overrides applied.
    pub fn apply(&self, base: SimConfig) -> SimConfig {
        SimConfig {
            dt_s: self.dt_s.unwrap_or(base.dt_s),
            solver_iterations: self.solver_iterations.unwrap_or(base.solver_iterations),
            actuation_yield: self.actuation_yield.or(base.actuation_yield),
            ..base
        }
    }
}

/// What the controller does once a segment detects a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Reaction {
    /// Keep following the trajectory (detection is only observed).
    #[default]
    None,
    /// Freeze the commanded ψ of the segment that detected; the others continue.
    StopSegment,
    /// Freeze the commanded ψ of every segment.
    HoldAll,
}

/// What a run must show to pass. Empty (the default) expects nothing.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct Expect {
    /// Segments (1-based, ascending, unique) that must detect a contact.
    pub detect: Vec<usize>,
    /// `(segment, bound)`: detection latency of that segment at most `bound` s; ascending by
    /// segment, each segment also in `detect`.
    pub max_latency_s: Vec<(usize, f64)>,
    /// Localization must be within this many disks of the true contact disk on every segment
    /// that detects.
    pub localization_tolerance_disks: Option<usize>,
    /// No segment may detect without (or before) a true contact.
    pub no_false_detections: bool,
}

impl Scenario {
    /// Reads, parses and validates a scene file (loading the robot it names).
    ///
    /// # Errors
    /// [`ScenarioError::Io`] if the file cannot be read, [`ScenarioError::Parse`] for TOML
    /// syntax, wrong types, unknown keys or choices, [`ScenarioError::Invalid`] for values out
    /// of range (with the dotted field, line and column), [`ScenarioError::Robot`] if the robot
    /// file exists but does not load.
    pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Scenario::from_toml_str(&text, path)
    }

    /// Parses and validates a scene from `text`. `path` names the scene: its stem is the
    /// scenario's name, relative robot and mesh paths are resolved against its directory, and
    /// it appears in error messages.
    ///
    /// # Errors
    /// As [`Scenario::load`], without `Io` for the scene file itself.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let raw = super::schema::parse(text, path)?;
        super::validate::build(raw, text, path)
    }
}

/// Name and description of every scene (`*.toml`) directly in `dir`, sorted by name.
/// Subdirectories (`scenes/robots/`, `scenes/logs/`) are not entered. Every scene is fully
/// loaded, so a broken scene fails the catalogue with its own error.
///
/// # Errors
/// [`ScenarioError::Io`] if `dir` cannot be listed, else the first scene's error in name order.
pub fn catalogue(dir: &Path) -> Result<Vec<(String, String)>, ScenarioError> {
    let io = |source| ScenarioError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut files = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io)? {
        let entry = entry.map_err(io)?;
        let path = entry.path();
        let is_toml = path.extension().is_some_and(|e| e == "toml");
        if is_toml && path.is_file() {
            files.push(path);
        }
    }
    files.sort_by(|a, b| a.file_stem().cmp(&b.file_stem()));
    files
        .iter()
        .map(|p| Scenario::load(p).map(|s| (s.name, s.description)))
        .collect()
}

/// The scene file a user means: `name_or_path` itself if it ends in `.toml` or contains a path
/// separator, else `scenes_dir/<name>.toml`.
pub fn resolve(name_or_path: &str, scenes_dir: &Path) -> PathBuf {
    let is_path = name_or_path.ends_with(".toml")
        || name_or_path.contains('/')
        || name_or_path.contains(std::path::MAIN_SEPARATOR);
    if is_path {
        PathBuf::from(name_or_path)
    } else {
        scenes_dir.join(format!("{name_or_path}.toml"))
    }
}
