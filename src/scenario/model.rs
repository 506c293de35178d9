//! The scene as the rest of axode uses it: everything in SI (m, rad, s, N), validated.

use std::path::{Path, PathBuf};

use crate::control::ControllerConfig;
use crate::dls::TaskPath;
use crate::pipeline::PipelineConfig;
use crate::robot::Robot;
use crate::sample::{BaseJoints, BaseRates, Psi, PsiDot};
use crate::sensors::{FaultSpec, LoadCellPreset, TrackerPreset};
use crate::sim::{Compliance, LineFriction, Obstacle, SimConfig};
use crate::synth::{quintic_blend, quintic_profile, QuinticTrajectory};

use super::error::ScenarioError;

/// One named scenario: a robot, what it is commanded to do, what it may hit, how it is watched
/// and how the pipeline runs, and what the run must show.
///
/// Built only by [`Scenario::load`] / [`Scenario::from_toml_str`], which validate it against
/// the robot it names, so code that receives a `Scenario` may rely on every invariant
/// documented on its fields.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// The scene file's stem (`scenes/rod-seg2.toml` → `rod-seg2`).
    pub name: String,
    /// One line for people (`axode list`); never empty, never more than one line.
    pub description: String,
    /// The robot file, resolved against the scene file's directory; it exists and loads.
    pub robot_file: PathBuf,
    /// The robot as the run builds it: the robot file with the scene's added sensor mounts
    /// (`[sensors] add_mounts`).
    pub robot: Robot,
    /// The commanded ψ(t); one ψ per robot segment.
    pub trajectory: Trajectory,
    /// The commanded base joints d(t), φ(t) of a joint-space trajectory (`base_start`,
    /// `base_end`, a waypoint's `base`); empty for a fixed base. A task-space trajectory's
    /// base starts at its `base_start` and is then the controller's.
    pub base_path: BasePath,
    /// Obstacles in file order; names unique.
    pub obstacles: Vec<ObstacleSpec>,
    pub sensors: SensorSpec,
    pub pipeline: PipelineConfig,
    pub physics: PhysicsSpec,
    /// How the desired ψ_d becomes the actuation unit's command (`[controller]`; default open
    /// loop).
    pub controller: ControllerConfig,
    /// What the controller does once a segment detects a contact.
    pub reaction: Reaction,
    /// Simulated time of one trial, s (> 0).
    pub duration_s: f64,
    /// Seed of trial 0 (the run loop derives the seeds of later trials from it).
    pub seed: u64,
    /// Number of trials (≥ 1).
    pub trials: usize,
    /// What the run measures of the robot itself besides contacts (`[measure]`).
    pub measure: Measure,
    pub expect: Expect,
}

/// What a run measures of the robot itself besides contacts (`[measure]`); nothing by default.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct Measure {
    /// The steps of a decoupling test (`decoupling = true`), derived from the waypoints
    /// ([`super::decoupling_steps`]); never empty when set.
    pub decoupling: Option<Vec<super::DecouplingStep>>,
}

/// The commanded configuration ψ(t) of every segment.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Trajectory {
    /// Section VIII's quintic from `psi_start` to `psi_end` over `duration_s` (> 0 s) from
    /// `t_start_s` (≥ 0 s), zero velocity and acceleration at both ends, constant outside.
    Quintic(QuinticTrajectory),
    /// `(t_s, ψ)` pairs, times ≥ 0 and strictly increasing, at least one: a quintic blend
    /// (zero velocity and acceleration at each waypoint) between consecutive waypoints,
    /// constant before the first and after the last.
    Waypoints { points: Vec<(f64, Vec<Psi>)> },
    /// Seed 001's closed-loop task-space control: the tip target moves along a path and the
    /// damped-least-squares controller ([`crate::dls`]) commands ψ. As a joint-space
    /// trajectory it is ψ held at its start (what the pre-roll reaches).
    TaskSpace(TaskPath),
}

/// The base joints over time: `(t_s, joints)` waypoints (times strictly increasing) joined by
/// quintic blends, constant outside; empty: at zero (a fixed base).
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct BasePath {
    pub points: Vec<(f64, BaseJoints)>,
}

impl BasePath {
    /// d, φ and their rates at `t_s`.
    pub fn at(&self, t_s: f64) -> (BaseJoints, BaseRates) {
        let (Some(first), Some(last)) = (self.points.first(), self.points.last()) else {
            return (BaseJoints::default(), BaseRates::default());
        };
        if t_s.is_nan() || t_s <= first.0 {
            return (first.1, BaseRates::default());
        }
        if t_s >= last.0 {
            return (last.1, BaseRates::default());
        }
        let i = self.points.partition_point(|(t, _)| *t <= t_s) - 1;
        let ((t0, a), (t1, b)) = (self.points[i], self.points[i + 1]);
        let (s, s_dot) = quintic_profile(t0, t1 - t0, t_s);
        (
            BaseJoints {
                insertion_m: a.insertion_m + s * (b.insertion_m - a.insertion_m),
                roll_rad: a.roll_rad + s * (b.roll_rad - a.roll_rad),
            },
            BaseRates {
                insertion_m_s: s_dot * (b.insertion_m - a.insertion_m),
                roll_rad_s: s_dot * (b.roll_rad - a.roll_rad),
            },
        )
    }

    /// Whether the base ever moves.
    pub fn moves(&self) -> bool {
        self.points.windows(2).any(|w| w[0].1 != w[1].1)
    }
}

impl Trajectory {
    /// ψ(t) and ψ̇(t), one entry per segment.
    pub fn at(&self, t_s: f64) -> (Vec<Psi>, Vec<PsiDot>) {
        match self {
            Self::Quintic(q) => q.at(t_s),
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
                quintic_blend(p0, p1, *t0, t1 - t0, t_s)
            }
            Self::TaskSpace(path) => (
                path.psi_start.clone(),
                vec![PsiDot::default(); path.psi_start.len()],
            ),
        }
    }

    /// The number of segments it commands.
    pub fn n_segments(&self) -> usize {
        match self {
            Self::Quintic(q) => q.psi_start.len(),
            Self::Waypoints { points } => points.first().map_or(0, |(_, p)| p.len()),
            Self::TaskSpace(path) => path.psi_start.len(),
        }
    }

    /// When the motion ends (it is constant afterwards), s.
    pub fn end_s(&self) -> f64 {
        match self {
            Self::Quintic(q) => q.t_start_s + q.duration_s,
            Self::Waypoints { points } => points.last().map_or(0.0, |(t, _)| *t),
            Self::TaskSpace(path) => path.end_s(),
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
    /// A rod or a wall to be placed where disk `disk` of segment `segment` will be at `at_s` on
    /// its free (contact-free) path, so that the commanded motion runs into it then. The
    /// placement is the run loop's job: it needs the kinematics of the robot.
    Hit {
        name: String,
        /// 1-based segment, ≤ n.
        segment: usize,
        /// 1-based disk of that segment, 1..=N_k (disk 0, the base, cannot be hit).
        disk: usize,
        /// ≥ 0 and ≤ the scene's duration, s.
        at_s: f64,
        shape: HitShape,
        /// Coulomb friction coefficient (≥ 0; default 0.5).
        friction: f64,
        compliance: Option<Compliance>,
    },
}

/// What a hit obstacle is.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum HitShape {
    /// A rod across the disk's motion in the disk's plane (`hit = { .. }`).
    Rod {
        /// Radius, m (> 0; default 3 mm).
        radius_m: f64,
        /// Length, m (> 0; default 60 mm).
        length_m: f64,
    },
    /// A square plate facing the disk's motion, its face where the disk's rim leads
    /// (`kind = "wall"` with `hit = { .. }`): Kastner's workbench, struck head-on.
    Wall {
        /// Side of the square face, m (> 0; default 80 mm).
        side_m: f64,
        /// Thickness, m (10 mm: a stiff plate; the face is what is touched).
        thickness_m: f64,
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
#[derive(Debug, Clone, PartialEq)]
pub struct SensorSpec {
    /// The preset's name as [`TrackerPreset::names`] spells it.
    pub preset: String,
    pub overrides: SensorOverrides,
    /// Sensor ids the scenario mounts beyond the robot file's (identity offset, the rate of the
    /// robot's own sensors): a study may track a disk the robot as built does not (DESectBot has
    /// only a tip sensor; per-segment detection needs one at every segment end). The scenario's
    /// [`Scenario::robot`] already carries them.
    pub add_mounts: Vec<usize>,
    /// The tracker the run uses: the preset, at the rate the robot's mounts name (a mount's rate
    /// wins over the preset's), with the overrides on top (a scene's own `rate_hz` wins over
    /// both).
    pub tracker: TrackerPreset,
    /// The in-line load cells on every actuation line (`[sensors] load_cells`), `None` for
    /// `"none"`. Methods that do not read tensions are unaffected by them: their generators are
    /// their own.
    pub load_cells: Option<LoadCellPreset>,
    /// Faults injected into the tracker's samples (`[[sensors.fault]]`), in the scene's order.
    pub faults: Vec<FaultSpec>,
}

impl SensorSpec {
    /// The sensors of a scene: preset `name` (ASCII case ignored) on `robot`, whose mounts may
    /// fix the rate, with `overrides` applied; `None` for an unknown preset name.
    pub fn resolve(
        name: &str,
        overrides: SensorOverrides,
        add_mounts: Vec<usize>,
        robot: &Robot,
    ) -> Option<Self> {
        let (preset, mut tracker) = TrackerPreset::named(name)?;
        if let Some(rate_hz) = robot.sensor_rate_hz() {
            tracker.rate_hz = rate_hz;
        }
        overrides.apply_to(&mut tracker);
        Some(Self {
            preset: preset.to_owned(),
            overrides,
            add_mounts,
            tracker,
            load_cells: LoadCellPreset::named(DEFAULT_LOAD_CELL_PRESET),
            faults: Vec::new(),
        })
    }
}

/// The load cells a scene gets when it names none: every line of every robot has one, so that
/// any scene can score a tension-based method (`load_cells = "none"` takes them off).
pub const DEFAULT_LOAD_CELL_PRESET: &str = "futek-lsb200";

/// The preset a scene gets when it names none.
pub const DEFAULT_SENSOR_PRESET: &str = "trakstar";

/// Longest simulated time of one trial, s: 24 h, a day's soak of free motion. Nothing honest asks
/// more, and a typo such as `1e308` would otherwise run until the machine gives out.
pub const MAX_DURATION_S: f64 = 86_400.0;

/// The most trials one `axode run` may ask for: it keeps every trial's records until it writes
/// them (about 0.4 MB each); `axode sweep` streams each trial to its journal and takes more.
pub const MAX_TRIALS: usize = 1000;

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

impl SensorOverrides {
    /// Writes every value that is set into `preset`.
    pub fn apply_to(&self, preset: &mut TrackerPreset) {
        let set = |slot: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *slot = v;
            }
        };
        set(&mut preset.rate_hz, self.rate_hz);
        set(&mut preset.jitter_position_m, self.jitter_position_m);
        set(&mut preset.jitter_rotation_rad, self.jitter_rotation_rad);
        set(&mut preset.accuracy_position_m, self.accuracy_position_m);
        set(
            &mut preset.accuracy_rotation_rad,
            self.accuracy_rotation_rad,
        );
        set(&mut preset.latency_s, self.latency_s);
        set(&mut preset.dropout_probability, self.dropout_probability);
        set(
            &mut preset.quantization_position_m,
            self.quantization_position_m,
        );
        set(
            &mut preset.quantization_rotation_rad,
            self.quantization_rotation_rad,
        );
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
    /// Friction of the actuation lines; see [`SimConfig::line_friction`].
    pub line_friction: Option<LineFriction>,
    /// A payload on the last disk, kg (≥ 0); see [`SimConfig::tip_payload_kg`].
    pub tip_payload_kg: Option<f64>,
}

impl PhysicsSpec {
    /// `base` with this scene's overrides applied.
    pub fn apply(&self, base: SimConfig) -> SimConfig {
        SimConfig {
            dt_s: self.dt_s.unwrap_or(base.dt_s),
            solver_iterations: self.solver_iterations.unwrap_or(base.solver_iterations),
            actuation_yield: self.actuation_yield.or(base.actuation_yield),
            line_friction: self.line_friction.unwrap_or(base.line_friction),
            tip_payload_kg: self.tip_payload_kg.unwrap_or(base.tip_payload_kg),
            ..base
        }
    }
}

/// What the controller does once a segment detects a contact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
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
    /// What other methods must show, each run beside the paper's on the same samples by
    /// `axode check` (`[expect.method."NAME"]`); in file order.
    pub methods: Vec<MethodExpect>,
}

/// What one method must show (`[expect.method."LABEL"]`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct MethodExpect {
    /// The method's canonical label (it parses: checked when the scene was loaded).
    pub label: String,
    /// Its expectations (without further methods).
    pub expect: Expect,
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
        super::validate::build(raw, text, path, super::validate::Files::Disk)
    }

    /// [`Scenario::from_toml_str`] for a scene of the embedded catalogue: its robot is read from
    /// the embedded files too.
    pub(crate) fn from_embedded_str(text: &str, path: &Path) -> Result<Scenario, ScenarioError> {
        let raw = super::schema::parse(text, path)?;
        super::validate::build(raw, text, path, super::validate::Files::Embedded)
    }
}

/// The explicit obstacles `tables` describe, each an inline table of a scene's `[[obstacle]]`
/// keys (`kind = "rod", a_mm = [0, 10, 40], b_mm = [0, -10, 40]`), with a scene's names
/// (`"half-space"`, ...) and defaults (friction 0.5, a rod's radius 3 mm); what `axode shape
/// --obstacle` takes. Mesh paths are relative to the current directory.
///
/// # Errors
/// [`ScenarioError::Parse`] or [`ScenarioError::Invalid`] naming `--obstacle N` and the column
/// inside the table; `hit = { .. }` (it needs a trajectory) is refused.
pub fn inline_obstacles(tables: &[String], robot: &Robot) -> Result<Vec<Obstacle>, ScenarioError> {
    let mut specs = Vec::with_capacity(tables.len());
    for (i, table) in tables.iter().enumerate() {
        let origin = PathBuf::from(format!("--obstacle {}", i + 1));
        let o = super::validate::inline_obstacle(table, &origin, robot, &specs)?;
        specs.push(ObstacleSpec::Explicit(o));
    }
    Ok(specs
        .into_iter()
        .filter_map(|s| match s {
            ObstacleSpec::Explicit(o) => Some(o),
            ObstacleSpec::Hit { .. } => None,
        })
        .collect())
}
