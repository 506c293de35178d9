//! Checks the raw scene against its robot and the rules a runnable scene obeys, and converts it
//! to SI.
//!
//! Rules are checked in a fixed order (the top-level keys, then `[trajectory]`, the
//! `[[obstacle]]` tables, `[sensors]`, `[pipeline]`, `[physics]`, `[expect]`) and the first
//! broken one is reported, pointing at the value that breaks it, or at the enclosing table
//! when a required key is missing (at line 1, column 1 for a missing top-level key). Messages
//! quote the value in the file's own units.

use std::collections::BTreeSet;
use std::ops::Range;
use std::path::Path;

use toml::Spanned;

use crate::text_pos::SpannedChecks;

use crate::estimate::{EstimatorConfig, EstimatorKind, FitMode, DEFAULT_ORDER, DEFAULT_WINDOW_S};
use crate::math::{Iso3, Vec3};
use crate::pipeline::PipelineConfig;
use crate::robot::{Robot, SensorMount};
use crate::sample::Psi;
use crate::sensors::TrackerPreset;
use crate::sim::{Compliance, Obstacle, ObstacleShape};
use crate::synth::QuinticTrajectory;

use super::error::{line_column, ScenarioError};
use super::model::{
    Expect, ObstacleSpec, PhysicsSpec, Reaction, Scenario, SensorOverrides, SensorSpec, Trajectory,
    DEFAULT_SENSOR_PRESET,
};
use super::schema::{
    RawCompliance, RawExpect, RawObstacle, RawPhysics, RawPipeline, RawScenario, RawSensors,
    RawShapeKind, RawTrajectory, RawTrajectoryKind,
};

const MM: f64 = 1e-3;

/// Default radius of a rod (hit or explicit), mm: the paper's carbon-fibre tube.
const DEFAULT_ROD_RADIUS_MM: f64 = 3.0;
/// Default length of a hit rod, mm: long enough to cross the robot's whole workspace width.
const DEFAULT_HIT_LENGTH_MM: f64 = 60.0;
/// Default Coulomb friction of an obstacle.
const DEFAULT_FRICTION: f64 = 0.5;
/// Default mesh scale: mesh files are in millimetres.
const DEFAULT_MESH_SCALE: f64 = 1e-3;
/// Largest rotation-vector angle accepted, degrees: one full turn (as for sensor mounts).
const MAX_ROTATION_DEG: f64 = 360.0;

/// Builds [`ScenarioError::Invalid`] values for one file.
struct Ctx<'a> {
    text: &'a str,
    path: &'a Path,
}

impl SpannedChecks for Ctx<'_> {
    type Error = ScenarioError;

    fn err(&self, span: Range<usize>, field: &str, message: String) -> ScenarioError {
        let (line, column) = line_column(self.text, span.start);
        ScenarioError::Invalid {
            path: self.path.to_path_buf(),
            line,
            column,
            field: field.to_owned(),
            message,
        }
    }
}

impl Ctx<'_> {
    fn missing(&self, span: Range<usize>, field: &str, why: &str) -> ScenarioError {
        self.err(span, field, format!("is required{why}"))
    }

    /// A rotation vector in degrees → rad, its angle at most one turn.
    fn rotation(&self, v: &Spanned<[f64; 3]>, field: &str) -> Result<Vec3, ScenarioError> {
        let r = self.finite3(v, field)?;
        let angle = r.norm();
        if angle > MAX_ROTATION_DEG {
            return Err(self.err(
                v.span(),
                field,
                format!(
                    "the rotation vector's angle must be at most {MAX_ROTATION_DEG}°, got {angle}°"
                ),
            ));
        }
        Ok(r.map(f64::to_radians))
    }

    /// An integer in `lo..=hi`; `what` describes the range for the message.
    fn int_in(
        &self,
        v: &Spanned<i64>,
        field: &str,
        lo: usize,
        hi: usize,
        what: &str,
    ) -> Result<usize, ScenarioError> {
        let x = *v.get_ref();
        match usize::try_from(x) {
            Ok(u) if (lo..=hi).contains(&u) => Ok(u),
            _ => Err(self.err(v.span(), field, format!("must be {what}, got {x}"))),
        }
    }

    /// `x ≥ lo` as a usize.
    fn int_at_least(
        &self,
        v: &Spanned<i64>,
        field: &str,
        lo: usize,
    ) -> Result<usize, ScenarioError> {
        self.int_in(v, field, lo, usize::MAX, &format!("at least {lo}"))
    }

    /// ψ from `[θ_L1, δ1, θ_L2, δ2, …]` in degrees, exactly two numbers per segment.
    fn psi(
        &self,
        v: &Spanned<Vec<Spanned<f64>>>,
        field: &str,
        n_segments: usize,
    ) -> Result<Vec<Psi>, ScenarioError> {
        let values = v.get_ref();
        if values.len() != 2 * n_segments {
            return Err(self.err(
                v.span(),
                field,
                format!(
                    "needs 2 × {n_segments} = {} numbers (θ_L, δ of each segment of the robot, \
                     degrees), got {}",
                    2 * n_segments,
                    values.len()
                ),
            ));
        }
        let mut deg = Vec::with_capacity(values.len());
        for (i, x) in values.iter().enumerate() {
            deg.push(self.finite(x, &format!("{field}[{}]", i + 1))?);
        }
        Ok(Psi::from_deg_pairs(&deg))
    }
}

/// A key given where it does not apply.
fn not_applicable<T>(
    cx: &Ctx<'_>,
    v: &Option<Spanned<T>>,
    field: &str,
    context: &str,
) -> Result<(), ScenarioError> {
    match v {
        Some(v) => Err(cx.err(v.span(), field, format!("does not apply to {context}"))),
        None => Ok(()),
    }
}

/// Validates `raw` (parsed from `text`, the scene file `path`) and converts it to SI.
/// Where a scene's robot file is read from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Files {
    Disk,
    /// The catalogue compiled into the binary ([`super::catalogue::EMBEDDED`]).
    Embedded,
}

pub(crate) fn build(
    raw: RawScenario,
    text: &str,
    path: &Path,
    files: Files,
) -> Result<Scenario, ScenarioError> {
    let cx = Ctx { text, path };
    let base_dir = path.parent().unwrap_or(Path::new(""));
    let name = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();

    // description
    let description = match &raw.description {
        None => return Err(cx.missing(0..0, "description", " (one line for `axode list`)")),
        Some(d) => {
            let s = d.get_ref();
            if s.trim().is_empty() {
                return Err(cx.err(
                    d.span(),
                    "description",
                    "must not be empty (it is the scene's line in `axode list`)".into(),
                ));
            }
            if s.contains(['\n', '\r']) {
                return Err(cx.err(
                    d.span(),
                    "description",
                    "must be one line (it is the scene's line in `axode list`)".into(),
                ));
            }
            s.trim().to_owned()
        }
    };

    // robot
    let Some(robot_key) = &raw.robot else {
        return Err(cx.missing(
            0..0,
            "robot",
            " (the robot file, relative to the scene file)",
        ));
    };
    let robot_file = base_dir.join(robot_key.get_ref());
    let embedded = match files {
        Files::Disk => None,
        Files::Embedded => super::catalogue::embedded_file(&robot_file),
    };
    let found = match files {
        Files::Disk => robot_file.is_file(),
        Files::Embedded => embedded.is_some(),
    };
    if !found {
        return Err(cx.err(
            robot_key.span(),
            "robot",
            format!(
                "no robot file {} (the path is relative to the scene file's directory)",
                robot_file.display()
            ),
        ));
    }
    let robot = match embedded {
        Some(text) => Robot::from_toml_str(text, &robot_file),
        None => Robot::load(&robot_file),
    }
    .map_err(|source| ScenarioError::Robot {
        path: path.to_path_buf(),
        source,
    })?;
    let n = robot.n_segments();

    // duration, seed, trials, reaction
    let duration_s = match &raw.duration_s {
        Some(d) => cx.positive(d, "duration_s")?,
        None => return Err(cx.missing(0..0, "duration_s", " (simulated time of one trial, s)")),
    };
    let seed = match &raw.seed {
        Some(s) => cx.int_in(s, "seed", 0, usize::MAX, "zero or positive")? as u64,
        None => 0,
    };
    let trials = match &raw.trials {
        Some(t) => cx.int_at_least(t, "trials", 1)?,
        None => 1,
    };
    let reaction = raw
        .reaction
        .as_ref()
        .map_or(Reaction::None, |r| *r.get_ref());

    let trajectory = match &raw.trajectory {
        Some(t) => trajectory(&cx, t, n)?,
        None => {
            return Err(cx.missing(
                0..0,
                "trajectory",
                " (a [trajectory] table with kind = \"quintic\" or \"waypoints\")",
            ))
        }
    };

    let mut obstacles: Vec<ObstacleSpec> = Vec::with_capacity(raw.obstacle.len());
    for (i, o) in raw.obstacle.iter().enumerate() {
        let spec = obstacle(&cx, o, i + 1, &robot, duration_s, base_dir, &obstacles)?;
        obstacles.push(spec);
    }

    let sensors = match &raw.sensors {
        Some(s) => sensors(&cx, s.get_ref(), &robot)?,
        None => SensorSpec::resolve(
            DEFAULT_SENSOR_PRESET,
            SensorOverrides::default(),
            Vec::new(),
            &robot,
        )
        .expect("the default preset is built in"),
    };
    let robot = with_mounts(robot, &sensors.add_mounts);
    let pipeline = match &raw.pipeline {
        Some(p) => pipeline(&cx, p.get_ref(), n)?,
        None => PipelineConfig::default(),
    };
    let physics = match &raw.physics {
        Some(p) => physics(&cx, p.get_ref())?,
        None => PhysicsSpec::default(),
    };
    let expect = match &raw.expect {
        Some(e) => expect(&cx, e.get_ref(), n)?,
        None => Expect::default(),
    };

    Ok(Scenario {
        name,
        description,
        robot_file,
        robot,
        trajectory,
        obstacles,
        sensors,
        pipeline,
        physics,
        reaction,
        duration_s,
        seed,
        trials,
        expect,
    })
}

/// The explicit obstacle written as the inline table `table` of a scene's `[[obstacle]]` keys
/// (`kind = "rod", a_mm = [0, 10, 40], b_mm = [0, -10, 40]`), the `index`-th of `earlier.len() + 1`,
/// checked and defaulted exactly as in a scene (mesh paths against the current directory).
/// Errors name `origin` with the column inside `table`.
pub(crate) fn inline_obstacle(
    table: &str,
    origin: &Path,
    robot: &Robot,
    earlier: &[ObstacleSpec],
) -> Result<Obstacle, ScenarioError> {
    const OPEN: &str = "obstacle = [{ ";
    let text = format!("{OPEN}{table} }}]");
    let in_table = |e: ScenarioError| match e {
        ScenarioError::Parse {
            path,
            line,
            column,
            message,
        } => ScenarioError::Parse {
            path,
            line,
            column: column.saturating_sub(OPEN.len()).max(1),
            message,
        },
        ScenarioError::Invalid {
            path,
            line,
            column,
            field,
            message,
        } => ScenarioError::Invalid {
            path,
            line,
            column: column.saturating_sub(OPEN.len()).max(1),
            field,
            message,
        },
        other => other,
    };
    let raw = super::schema::parse(&text, origin).map_err(in_table)?;
    let cx = Ctx {
        text: &text,
        path: origin,
    };
    let o = raw.obstacle.first().expect("the text holds one table");
    if let Some(hit) = &o.get_ref().hit {
        return Err(in_table(
            cx.err(
                hit.span(),
                "obstacle[1].hit",
                "a hit rod is placed on a scene's trajectory; give an explicit kind = \"rod\" here"
                    .into(),
            ),
        ));
    }
    let i = earlier.len() + 1;
    match obstacle(&cx, o, i, robot, f64::INFINITY, Path::new(""), earlier).map_err(in_table)? {
        ObstacleSpec::Explicit(obstacle) => Ok(obstacle),
        ObstacleSpec::Hit { .. } => unreachable!("hit tables are refused above"),
    }
}

fn trajectory(
    cx: &Ctx<'_>,
    t: &Spanned<RawTrajectory>,
    n: usize,
) -> Result<Trajectory, ScenarioError> {
    let raw = t.get_ref();
    match *raw.kind.get_ref() {
        RawTrajectoryKind::Quintic => {
            let ctx = "kind = \"quintic\" (waypoints belong to kind = \"waypoints\")";
            not_applicable(cx, &raw.waypoint, "trajectory.waypoint", ctx)?;
            let psi_start = match &raw.psi_start_deg {
                Some(v) => cx.psi(v, "trajectory.psi_start_deg", n)?,
                None => {
                    return Err(cx.missing(t.span(), "trajectory.psi_start_deg", " for a quintic"))
                }
            };
            let psi_end = match &raw.psi_end_deg {
                Some(v) => cx.psi(v, "trajectory.psi_end_deg", n)?,
                None => {
                    return Err(cx.missing(t.span(), "trajectory.psi_end_deg", " for a quintic"))
                }
            };
            let t_start_s = match &raw.t_start_s {
                Some(v) => cx.non_negative(v, "trajectory.t_start_s")?,
                None => 0.0,
            };
            let duration_s = match &raw.duration_s {
                Some(v) => cx.positive(v, "trajectory.duration_s")?,
                None => {
                    return Err(cx.missing(t.span(), "trajectory.duration_s", " for a quintic"))
                }
            };
            Ok(Trajectory::Quintic(QuinticTrajectory {
                psi_start,
                psi_end,
                t_start_s,
                duration_s,
            }))
        }
        RawTrajectoryKind::Waypoints => {
            let ctx = "kind = \"waypoints\" (it belongs to kind = \"quintic\")";
            not_applicable(cx, &raw.psi_start_deg, "trajectory.psi_start_deg", ctx)?;
            not_applicable(cx, &raw.psi_end_deg, "trajectory.psi_end_deg", ctx)?;
            not_applicable(cx, &raw.t_start_s, "trajectory.t_start_s", ctx)?;
            not_applicable(cx, &raw.duration_s, "trajectory.duration_s", ctx)?;
            let waypoints = match &raw.waypoint {
                Some(w) if !w.get_ref().is_empty() => w.get_ref(),
                Some(w) => {
                    return Err(cx.err(
                        w.span(),
                        "trajectory.waypoint",
                        "needs at least one [[trajectory.waypoint]]".into(),
                    ))
                }
                None => {
                    return Err(cx.missing(
                        t.span(),
                        "trajectory.waypoint",
                        " for kind = \"waypoints\" (at least one [[trajectory.waypoint]])",
                    ))
                }
            };
            let mut points: Vec<(f64, Vec<Psi>)> = Vec::with_capacity(waypoints.len());
            for (i, w) in waypoints.iter().enumerate() {
                let w = w.get_ref();
                let f = format!("trajectory.waypoint[{}]", i + 1);
                let t_s = cx.non_negative(&w.t_s, &format!("{f}.t_s"))?;
                if let Some((prev, _)) = points.last() {
                    if t_s <= *prev {
                        return Err(cx.err(
                            w.t_s.span(),
                            &format!("{f}.t_s"),
                            format!(
                                "waypoint times must increase strictly: {t_s} s follows {prev} s"
                            ),
                        ));
                    }
                }
                let psi = cx.psi(&w.psi_deg, &format!("{f}.psi_deg"), n)?;
                points.push((t_s, psi));
            }
            Ok(Trajectory::Waypoints { points })
        }
    }
}

fn compliance(cx: &Ctx<'_>, c: &RawCompliance, f: &str) -> Result<Compliance, ScenarioError> {
    Ok(Compliance {
        stiffness_n_m: cx.positive(&c.stiffness_n_m, &format!("{f}.stiffness_n_m"))?,
        damping_n_s_m: match &c.damping_n_s_m {
            Some(d) => cx.non_negative(d, &format!("{f}.damping_n_s_m"))?,
            None => 0.0,
        },
    })
}

/// The `i`-th `[[obstacle]]` (1-based); `earlier` are the obstacles already accepted.
fn obstacle(
    cx: &Ctx<'_>,
    o: &Spanned<RawObstacle>,
    i: usize,
    robot: &Robot,
    duration_s: f64,
    base_dir: &Path,
    earlier: &[ObstacleSpec],
) -> Result<ObstacleSpec, ScenarioError> {
    let raw = o.get_ref();
    let f = |key: &str| format!("obstacle[{i}].{key}");

    let name = match &raw.name {
        Some(nm) => {
            let s = nm.get_ref().trim();
            if s.is_empty() {
                return Err(cx.err(nm.span(), &f("name"), "must not be empty".into()));
            }
            if let Some(j) = earlier.iter().position(|e| e.name() == s) {
                return Err(cx.err(
                    nm.span(),
                    &f("name"),
                    format!("the name {s:?} is already used by obstacle[{}]", j + 1),
                ));
            }
            s.to_owned()
        }
        None => format!("obstacle-{i}"),
    };

    let friction = match &raw.friction {
        Some(v) => cx.non_negative(v, &f("friction"))?,
        None => DEFAULT_FRICTION,
    };
    let compliance = match &raw.compliance {
        Some(c) => Some(compliance(cx, c.get_ref(), &f("compliance"))?),
        None => None,
    };

    // Which of the shape keys a variant may carry.
    let check_keys = |allowed: &[&str], context: &str| -> Result<(), ScenarioError> {
        let keys: [(&str, Option<Range<usize>>); 11] = [
            ("a_mm", raw.a_mm.as_ref().map(Spanned::span)),
            ("b_mm", raw.b_mm.as_ref().map(Spanned::span)),
            ("radius_mm", raw.radius_mm.as_ref().map(Spanned::span)),
            ("length_mm", raw.length_mm.as_ref().map(Spanned::span)),
            ("center_mm", raw.center_mm.as_ref().map(Spanned::span)),
            (
                "half_extents_mm",
                raw.half_extents_mm.as_ref().map(Spanned::span),
            ),
            ("rotation_deg", raw.rotation_deg.as_ref().map(Spanned::span)),
            ("point_mm", raw.point_mm.as_ref().map(Spanned::span)),
            ("normal", raw.normal.as_ref().map(Spanned::span)),
            ("path", raw.path.as_ref().map(Spanned::span)),
            ("position_mm", raw.position_mm.as_ref().map(Spanned::span)),
        ];
        let scale = ("scale", raw.scale.as_ref().map(Spanned::span));
        for (key, span) in keys.into_iter().chain([scale]) {
            if let Some(span) = span {
                if !allowed.contains(&key) {
                    return Err(cx.err(span, &f(key), format!("does not apply to {context}")));
                }
            }
        }
        Ok(())
    };

    match (&raw.hit, &raw.kind) {
        (Some(_), Some(k)) => Err(cx.err(
            k.span(),
            &f("kind"),
            "give either hit = { .. } (a rod placed on the robot's path) or kind = \"..\" \
             (an explicit shape), not both"
                .into(),
        )),
        (None, None) => Err(cx.err(
            o.span(),
            &format!("obstacle[{i}]"),
            "needs either hit = { segment, disk, at_s } or kind = \"rod\" | \"box\" | \
             \"sphere\" | \"half-space\" | \"mesh\""
                .into(),
        )),
        (Some(hit), None) => {
            check_keys(&["radius_mm", "length_mm"], "a hit rod (hit = { .. })")?;
            let h = hit.get_ref();
            let n = robot.n_segments();
            let segment = cx.int_in(
                &h.segment,
                &f("hit.segment"),
                1,
                n,
                &format!("a segment of the robot, 1 to {n}"),
            )?;
            let disks = robot.segments[segment - 1].disks;
            let disk = cx.int_in(
                &h.disk,
                &f("hit.disk"),
                1,
                disks,
                &format!("a disk of segment {segment}, 1 to {disks} (0 is its base)"),
            )?;
            let at_s = cx.non_negative(&h.at_s, &f("hit.at_s"))?;
            if at_s > duration_s {
                return Err(cx.err(
                    h.at_s.span(),
                    &f("hit.at_s"),
                    format!("must be within the scene's duration_s = {duration_s} s, got {at_s}"),
                ));
            }
            let radius_mm = match &raw.radius_mm {
                Some(v) => cx.positive(v, &f("radius_mm"))?,
                None => DEFAULT_ROD_RADIUS_MM,
            };
            let length_mm = match &raw.length_mm {
                Some(v) => cx.positive(v, &f("length_mm"))?,
                None => DEFAULT_HIT_LENGTH_MM,
            };
            Ok(ObstacleSpec::Hit {
                name,
                segment,
                disk,
                at_s,
                radius_m: radius_mm * MM,
                length_m: length_mm * MM,
                friction,
                compliance,
            })
        }
        (None, Some(kind)) => {
            let kind_name = kind.get_ref().as_str();
            let context = format!("kind = \"{kind_name}\"");
            let span = o.span();
            let need3 = |v: &Option<Spanned<[f64; 3]>>, key: &str| match v {
                Some(v) => cx.finite3(v, &f(key)),
                None => Err(cx.missing(span.clone(), &f(key), &format!(" for {context}"))),
            };
            let rotation = |v: &Option<Spanned<[f64; 3]>>| match v {
                Some(v) => cx.rotation(v, &f("rotation_deg")),
                None => Ok(Vec3::zeros()),
            };
            let shape = match *kind.get_ref() {
                RawShapeKind::Rod => {
                    check_keys(&["a_mm", "b_mm", "radius_mm"], &context)?;
                    let a = need3(&raw.a_mm, "a_mm")?;
                    let b = need3(&raw.b_mm, "b_mm")?;
                    if a == b {
                        let span = raw.b_mm.as_ref().map_or(span.clone(), Spanned::span);
                        return Err(cx.err(
                            span,
                            &f("b_mm"),
                            format!(
                                "a rod needs two distinct ends, both are {:?}",
                                [a.x, a.y, a.z]
                            ),
                        ));
                    }
                    let radius_mm = match &raw.radius_mm {
                        Some(v) => cx.positive(v, &f("radius_mm"))?,
                        None => DEFAULT_ROD_RADIUS_MM,
                    };
                    ObstacleShape::Rod {
                        a_m: a * MM,
                        b_m: b * MM,
                        radius_m: radius_mm * MM,
                    }
                }
                RawShapeKind::Box => {
                    check_keys(&["center_mm", "half_extents_mm", "rotation_deg"], &context)?;
                    let center = need3(&raw.center_mm, "center_mm")?;
                    let half = need3(&raw.half_extents_mm, "half_extents_mm")?;
                    if let Some(h) = &raw.half_extents_mm {
                        if !half.iter().all(|&x| x > 0.0) {
                            return Err(cx.err(
                                h.span(),
                                &f("half_extents_mm"),
                                format!("must be three positive numbers, got {:?}", h.get_ref()),
                            ));
                        }
                    }
                    ObstacleShape::Box {
                        center_m: center * MM,
                        half_extents_m: half * MM,
                        rotation_rad: rotation(&raw.rotation_deg)?,
                    }
                }
                RawShapeKind::Sphere => {
                    check_keys(&["center_mm", "radius_mm"], &context)?;
                    let center = need3(&raw.center_mm, "center_mm")?;
                    let radius_mm = match &raw.radius_mm {
                        Some(v) => cx.positive(v, &f("radius_mm"))?,
                        None => {
                            return Err(cx.missing(
                                span,
                                &f("radius_mm"),
                                &format!(" for {context}"),
                            ))
                        }
                    };
                    ObstacleShape::Sphere {
                        center_m: center * MM,
                        radius_m: radius_mm * MM,
                    }
                }
                RawShapeKind::HalfSpace => {
                    check_keys(&["point_mm", "normal"], &context)?;
                    let point = need3(&raw.point_mm, "point_mm")?;
                    let normal = need3(&raw.normal, "normal")?;
                    let len = normal.norm();
                    if !(len > 0.0 && len.is_finite()) {
                        let span = raw.normal.as_ref().map_or(span.clone(), Spanned::span);
                        return Err(cx.err(
                            span,
                            &f("normal"),
                            "must be a non-zero vector (the outward normal)".into(),
                        ));
                    }
                    ObstacleShape::HalfSpace {
                        point_m: point * MM,
                        normal: normal / len,
                    }
                }
                RawShapeKind::Mesh => {
                    check_keys(&["path", "position_mm", "rotation_deg", "scale"], &context)?;
                    let Some(p) = &raw.path else {
                        return Err(cx.missing(
                            span,
                            &f("path"),
                            &format!(" for {context} (an .obj or .stl file)"),
                        ));
                    };
                    let mesh = base_dir.join(p.get_ref());
                    let ext = mesh
                        .extension()
                        .and_then(|e| e.to_str())
                        .map(str::to_ascii_lowercase);
                    if !matches!(ext.as_deref(), Some("obj" | "stl")) {
                        return Err(cx.err(
                            p.span(),
                            &f("path"),
                            format!("must be an .obj or .stl file, got {:?}", p.get_ref()),
                        ));
                    }
                    if !mesh.is_file() {
                        return Err(cx.err(
                            p.span(),
                            &f("path"),
                            format!(
                                "no mesh file {} (the path is relative to the scene file's \
                                 directory)",
                                mesh.display()
                            ),
                        ));
                    }
                    let position = match &raw.position_mm {
                        Some(v) => cx.finite3(v, &f("position_mm"))?,
                        None => Vec3::zeros(),
                    };
                    let scale = match &raw.scale {
                        Some(v) => cx.positive(v, &f("scale"))?,
                        None => DEFAULT_MESH_SCALE,
                    };
                    ObstacleShape::Mesh {
                        path: mesh,
                        position_m: position * MM,
                        rotation_rad: rotation(&raw.rotation_deg)?,
                        scale,
                    }
                }
            };
            Ok(ObstacleSpec::Explicit(Obstacle {
                name,
                shape,
                friction,
                compliance,
            }))
        }
    }
}

fn sensors(cx: &Ctx<'_>, raw: &RawSensors, robot: &Robot) -> Result<SensorSpec, ScenarioError> {
    let n = robot.n_segments();
    let preset = raw
        .preset
        .as_ref()
        .map_or(DEFAULT_SENSOR_PRESET, |p| p.get_ref().as_str());
    type Check<'c> = &'c dyn Fn(&Spanned<f64>, &str) -> Result<f64, ScenarioError>;
    let opt = |v: &Option<Spanned<f64>>, key: &str, check: Check<'_>, scale: f64| {
        v.as_ref()
            .map(|v| check(v, &format!("sensors.{key}")).map(|x| x * scale))
            .transpose()
    };
    let pos = |v: &Spanned<f64>, f: &str| cx.positive(v, f);
    let nonneg = |v: &Spanned<f64>, f: &str| cx.non_negative(v, f);
    let prob = |v: &Spanned<f64>, f: &str| cx.probability(v, f);
    let deg = 1f64.to_radians();
    let overrides = SensorOverrides {
        rate_hz: opt(&raw.rate_hz, "rate_hz", &pos, 1.0)?,
        jitter_position_m: opt(&raw.jitter_position_mm, "jitter_position_mm", &nonneg, MM)?,
        jitter_rotation_rad: opt(
            &raw.jitter_rotation_deg,
            "jitter_rotation_deg",
            &nonneg,
            deg,
        )?,
        accuracy_position_m: opt(
            &raw.accuracy_position_mm,
            "accuracy_position_mm",
            &nonneg,
            MM,
        )?,
        accuracy_rotation_rad: opt(
            &raw.accuracy_rotation_deg,
            "accuracy_rotation_deg",
            &nonneg,
            deg,
        )?,
        latency_s: opt(&raw.latency_s, "latency_s", &nonneg, 1.0)?,
        dropout_probability: opt(&raw.dropout_probability, "dropout_probability", &prob, 1.0)?,
        quantization_position_m: opt(
            &raw.quantization_position_mm,
            "quantization_position_mm",
            &nonneg,
            MM,
        )?,
        quantization_rotation_rad: opt(
            &raw.quantization_rotation_deg,
            "quantization_rotation_deg",
            &nonneg,
            deg,
        )?,
    };
    let mut add_mounts = Vec::new();
    if let Some(list) = &raw.add_mounts {
        for (i, id) in list.get_ref().iter().enumerate() {
            let v = *id.get_ref();
            let field = format!("sensors.add_mounts[{}]", i + 1);
            if v < 0 || v as usize > n {
                return Err(cx.err(
                    id.span(),
                    &field,
                    format!(
                        "sensor id {v} out of range: 0 (base) to {n} (end disk of segment {n})"
                    ),
                ));
            }
            if robot.sensor(v as usize).is_some() || add_mounts.contains(&(v as usize)) {
                return Err(cx.err(
                    id.span(),
                    &field,
                    format!("sensor id {v} is already mounted (by the robot file or this list)"),
                ));
            }
            add_mounts.push(v as usize);
        }
    }
    SensorSpec::resolve(preset, overrides, add_mounts, robot).ok_or_else(|| {
        let span = raw.preset.as_ref().map_or(0..0, |p| p.span());
        cx.err(
            span,
            "sensors.preset",
            format!(
                "unknown preset {preset:?}: expected one of {:?}",
                TrackerPreset::names()
            ),
        )
    })
}

/// `robot` with the sensors a scene adds: identity offsets, sampled with the robot's own sensors
/// (one tracker, one clock).
fn with_mounts(mut robot: Robot, add_mounts: &[usize]) -> Robot {
    let rate_hz = robot.sensor_rate_hz();
    for &id in add_mounts {
        robot.sensors.push(SensorMount {
            id,
            offset: Iso3::identity(),
            rate_hz,
        });
    }
    robot
}

fn pipeline(cx: &Ctx<'_>, raw: &RawPipeline, n: usize) -> Result<PipelineConfig, ScenarioError> {
    let defaults = PipelineConfig::default();
    let estimator = match raw.estimator.as_ref().map(|e| *e.get_ref()) {
        Some(EstimatorKind::Difference) => {
            let ctx = "estimator = \"difference\" (it belongs to \"savitzky-golay\")";
            not_applicable(cx, &raw.window_s, "pipeline.window_s", ctx)?;
            not_applicable(cx, &raw.order, "pipeline.order", ctx)?;
            not_applicable(cx, &raw.mode, "pipeline.mode", ctx)?;
            not_applicable(
                cx,
                &raw.localization_window_s,
                "pipeline.localization_window_s",
                ctx,
            )?;
            EstimatorConfig::Difference
        }
        None | Some(EstimatorKind::SavitzkyGolay) => {
            let (dw, dord, dmode) = match EstimatorConfig::default() {
                EstimatorConfig::SavitzkyGolay {
                    window_s,
                    order,
                    mode,
                } => (window_s, order, mode),
                EstimatorConfig::Difference => (DEFAULT_WINDOW_S, DEFAULT_ORDER, FitMode::Causal),
            };
            let window_s = match &raw.window_s {
                Some(v) => cx.positive(v, "pipeline.window_s")?,
                None => dw,
            };
            let order = match &raw.order {
                Some(v) => cx.int_in(v, "pipeline.order", 1, 4, "a polynomial order 1 to 4")?,
                None => dord,
            };
            let mode = raw.mode.as_ref().map_or(dmode, |m| *m.get_ref());
            EstimatorConfig::SavitzkyGolay {
                window_s,
                order,
                mode,
            }
        }
    };
    let localization_window_s = match (&raw.localization_window_s, estimator) {
        (_, EstimatorConfig::Difference) => None,
        (Some(v), _) => Some(cx.positive(v, "pipeline.localization_window_s")?),
        (None, _) => defaults.localization_window_s,
    };
    let aggregate = raw
        .aggregate
        .as_ref()
        .map_or(defaults.aggregate, |a| *a.get_ref());
    let gate_on_sensed = raw
        .gate_on_sensed
        .as_ref()
        .map_or(defaults.gate_on_sensed, |g| *g.get_ref());
    let window_q_s = match &raw.window_q_s {
        Some(v) => Some(cx.non_negative(v, "pipeline.window_q_s")?),
        None => defaults.window_q_s,
    };
    let epsilon_m = match &raw.epsilon_mm {
        Some(v) => {
            let values = v.get_ref();
            if values.len() != n {
                return Err(cx.err(
                    v.span(),
                    "pipeline.epsilon_mm",
                    format!(
                        "needs one threshold per segment of the robot ({n}), got {}",
                        values.len()
                    ),
                ));
            }
            let mut eps = Vec::with_capacity(n);
            for (k, x) in values.iter().enumerate() {
                eps.push(cx.positive(x, &format!("pipeline.epsilon_mm[{}]", k + 1))? * MM);
            }
            Some(eps)
        }
        None => defaults.epsilon_m,
    };
    let contact_anchor = raw
        .contact_anchor
        .as_ref()
        .map_or(defaults.contact_anchor, |a| *a.get_ref());
    Ok(PipelineConfig {
        estimator,
        localization_window_s,
        aggregate,
        gate_on_sensed,
        window_q_s,
        epsilon_m,
        contact_anchor,
    })
}

fn physics(cx: &Ctx<'_>, raw: &RawPhysics) -> Result<PhysicsSpec, ScenarioError> {
    Ok(PhysicsSpec {
        dt_s: match &raw.dt_s {
            Some(v) => Some(cx.positive(v, "physics.dt_s")?),
            None => None,
        },
        solver_iterations: match &raw.solver_iterations {
            Some(v) => Some(cx.int_at_least(v, "physics.solver_iterations", 1)?),
            None => None,
        },
        actuation_yield: match &raw.actuation_yield {
            Some(v) => Some(cx.positive(v, "physics.actuation_yield")?),
            None => None,
        },
    })
}

fn expect(cx: &Ctx<'_>, raw: &RawExpect, n: usize) -> Result<Expect, ScenarioError> {
    let range = format!("a segment of the robot, 1 to {n}");
    let mut detect = BTreeSet::new();
    if let Some(d) = &raw.detect {
        for (i, k) in d.get_ref().iter().enumerate() {
            let field = format!("expect.detect[{}]", i + 1);
            let seg = cx.int_in(k, &field, 1, n, &range)?;
            if !detect.insert(seg) {
                return Err(cx.err(k.span(), &field, format!("segment {seg} is listed twice")));
            }
        }
    }

    let mut max_latency_s = Vec::new();
    if let Some(m) = &raw.max_latency_s {
        // In file order, so that the first broken entry is the one reported.
        let mut entries: Vec<_> = m.get_ref().iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        for (key, bound) in entries {
            let field = format!("expect.max_latency_s.{}", key.get_ref());
            let seg = match key.get_ref().trim().parse::<usize>() {
                Ok(s) if (1..=n).contains(&s) => s,
                _ => {
                    return Err(cx.err(
                        key.span(),
                        &field,
                        format!("the key must be {range}, got {:?}", key.get_ref()),
                    ))
                }
            };
            if max_latency_s.iter().any(|&(s, _)| s == seg) {
                return Err(cx.err(
                    key.span(),
                    &field,
                    format!("segment {seg} has two latency bounds"),
                ));
            }
            let b = cx.positive(bound, &field)?;
            if !detect.contains(&seg) {
                return Err(cx.err(
                    key.span(),
                    &field,
                    format!(
                        "a latency bound on segment {seg} needs segment {seg} in expect.detect"
                    ),
                ));
            }
            max_latency_s.push((seg, b));
        }
        max_latency_s.sort_by_key(|&(s, _)| s);
    }

    let localization_tolerance_disks = match &raw.localization_tolerance_disks {
        Some(v) => Some(cx.int_at_least(v, "expect.localization_tolerance_disks", 0)?),
        None => None,
    };
    let no_false_detections = raw
        .no_false_detections
        .as_ref()
        .is_some_and(|b| *b.get_ref());

    Ok(Expect {
        detect: detect.into_iter().collect(),
        max_latency_s,
        localization_tolerance_disks,
        no_false_detections,
    })
}
