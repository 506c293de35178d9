//! `[trajectory]`: a quintic between two configurations, a list of waypoints, or a task-space
//! path for the damped-least-squares controller; with the base joints where the robot has them.

use toml::Spanned;

use crate::dls::{DlsGains, TaskPath};
use crate::kinematics::tip_in_world;
use crate::math::{Iso3, Vec3};
use crate::robot::Robot;
use crate::sample::{BaseJoints, Psi};
use crate::synth::QuinticTrajectory;

use super::ctx::{not_applicable, Ctx};
use crate::scenario::error::ScenarioError;
use crate::scenario::model::{BasePath, Trajectory};
use crate::scenario::schema::{RawBaseJoints, RawPathOrigin, RawTrajectory, RawTrajectoryKind};
use crate::text_pos::SpannedChecks;

/// The trajectory and the base's path.
pub(super) fn trajectory(
    cx: &Ctx<'_>,
    t: &Spanned<RawTrajectory>,
    robot: &Robot,
) -> Result<(Trajectory, BasePath), ScenarioError> {
    let raw = t.get_ref();
    let n = robot.n_segments();
    let base_start = match &raw.base_start {
        Some(b) => base_joints(cx, b, "trajectory.base_start", robot)?,
        None => BaseJoints::default(),
    };
    if *raw.kind.get_ref() != RawTrajectoryKind::TaskSpace {
        let ctx = "a joint-space trajectory (it belongs to kind = \"task-space\")";
        not_applicable(cx, &raw.point, "trajectory.point", ctx)?;
        not_applicable(cx, &raw.lambda_mm2, "trajectory.lambda_mm2", ctx)?;
        not_applicable(cx, &raw.origin, "trajectory.origin", ctx)?;
        not_applicable(cx, &raw.servo_period_s, "trajectory.servo_period_s", ctx)?;
    }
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
            let base_end = match &raw.base_end {
                Some(b) => base_joints(cx, b, "trajectory.base_end", robot)?,
                None => base_start,
            };
            let base_path = if raw.base_start.is_some() || raw.base_end.is_some() {
                BasePath {
                    points: vec![(t_start_s, base_start), (t_start_s + duration_s, base_end)],
                }
            } else {
                BasePath::default()
            };
            Ok((
                Trajectory::Quintic(QuinticTrajectory {
                    psi_start,
                    psi_end,
                    t_start_s,
                    duration_s,
                }),
                base_path,
            ))
        }
        RawTrajectoryKind::Waypoints => {
            let ctx = "kind = \"waypoints\" (it belongs to kind = \"quintic\")";
            not_applicable(cx, &raw.psi_start_deg, "trajectory.psi_start_deg", ctx)?;
            not_applicable(cx, &raw.psi_end_deg, "trajectory.psi_end_deg", ctx)?;
            not_applicable(cx, &raw.t_start_s, "trajectory.t_start_s", ctx)?;
            not_applicable(cx, &raw.duration_s, "trajectory.duration_s", ctx)?;
            let ctx = "kind = \"waypoints\" (each [[trajectory.waypoint]] gives its own base)";
            not_applicable(cx, &raw.base_start, "trajectory.base_start", ctx)?;
            not_applicable(cx, &raw.base_end, "trajectory.base_end", ctx)?;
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
            let mut base_points: Vec<(f64, BaseJoints)> = Vec::with_capacity(waypoints.len());
            let any_base = waypoints.iter().any(|w| w.get_ref().base.is_some());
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
                // A waypoint without a base keeps the previous one's (the first: zero).
                let base = match &w.base {
                    Some(b) => base_joints(cx, b, &format!("{f}.base"), robot)?,
                    None => base_points
                        .last()
                        .map_or(BaseJoints::default(), |(_, b)| *b),
                };
                if any_base {
                    base_points.push((t_s, base));
                }
            }
            Ok((
                Trajectory::Waypoints { points },
                BasePath {
                    points: base_points,
                },
            ))
        }
        RawTrajectoryKind::TaskSpace => {
            let ctx = "kind = \"task-space\" (the target moves through [[trajectory.point]])";
            not_applicable(cx, &raw.psi_end_deg, "trajectory.psi_end_deg", ctx)?;
            not_applicable(cx, &raw.t_start_s, "trajectory.t_start_s", ctx)?;
            not_applicable(cx, &raw.duration_s, "trajectory.duration_s", ctx)?;
            not_applicable(cx, &raw.waypoint, "trajectory.waypoint", ctx)?;
            not_applicable(cx, &raw.base_end, "trajectory.base_end", ctx)?;
            task_space(cx, t, robot, base_start)
        }
    }
}

/// A task-space path: ψ and the base at the start, the timed points, λ and the servo cycle.
fn task_space(
    cx: &Ctx<'_>,
    t: &Spanned<RawTrajectory>,
    robot: &Robot,
    base_start: BaseJoints,
) -> Result<(Trajectory, BasePath), ScenarioError> {
    let raw = t.get_ref();
    let psi_start = match &raw.psi_start_deg {
        Some(v) => cx.psi(v, "trajectory.psi_start_deg", robot.n_segments())?,
        None => {
            return Err(cx.missing(
                t.span(),
                "trajectory.psi_start_deg",
                " for a task-space path (where the robot starts)",
            ))
        }
    };
    let n = robot.n_segments();
    if robot.sensor(n).is_none() {
        return Err(cx.err(
            raw.kind.span(),
            "trajectory.kind",
            format!(
                "a task-space path is followed on the tip sensor, and robot {} has no sensor \
                 on segment {n}'s end disk (id {n})",
                robot.name
            ),
        ));
    }
    let raw_points =
        match &raw.point {
            Some(p) if !p.get_ref().is_empty() => p.get_ref(),
            Some(p) => {
                return Err(cx.err(
                    p.span(),
                    "trajectory.point",
                    "needs at least one [[trajectory.point]]".into(),
                ))
            }
            None => return Err(cx.missing(
                t.span(),
                "trajectory.point",
                " for kind = \"task-space\" (at least one [[trajectory.point]] with t_s and p_mm)",
            )),
        };
    // `origin = "start"`: the points are offsets from the model's tip at the start.
    let origin = match raw.origin.as_ref().map(|o| *o.get_ref()) {
        Some(RawPathOrigin::Start) => {
            let offset = robot.sensor(n).map_or(Iso3::identity(), |m| m.offset);
            tip_in_world(robot, &base_start, &psi_start, &offset)
                .translation
                .vector
        }
        Some(RawPathOrigin::World) | None => Vec3::zeros(),
    };
    let mut points: Vec<(f64, Vec3)> = Vec::with_capacity(raw_points.len());
    for (i, p) in raw_points.iter().enumerate() {
        let p = p.get_ref();
        let f = format!("trajectory.point[{}]", i + 1);
        let t_s = cx.non_negative(&p.t_s, &format!("{f}.t_s"))?;
        if let Some((prev, _)) = points.last() {
            if t_s <= *prev {
                return Err(cx.err(
                    p.t_s.span(),
                    &format!("{f}.t_s"),
                    format!("point times must increase strictly: {t_s} s follows {prev} s"),
                ));
            }
        }
        let p_mm = cx.finite3(&p.p_mm, &format!("{f}.p_mm"))?;
        points.push((t_s, origin + p_mm * 1e-3));
    }
    let d = DlsGains::default();
    let gains = DlsGains {
        lambda_mm2: match &raw.lambda_mm2 {
            Some(v) => cx.positive(v, "trajectory.lambda_mm2")?,
            None => d.lambda_mm2,
        },
        servo_period_s: match &raw.servo_period_s {
            Some(v) => cx.positive(v, "trajectory.servo_period_s")?,
            None => d.servo_period_s,
        },
    };
    let base_path = BasePath {
        points: if raw.base_start.is_some() {
            vec![(0.0, base_start)]
        } else {
            Vec::new()
        },
    };
    Ok((
        Trajectory::TaskSpace(TaskPath {
            psi_start,
            base_start,
            points,
            gains,
        }),
        base_path,
    ))
}

/// `{ insertion_mm, roll_deg }` at `field`, within the robot's `[base]`.
fn base_joints(
    cx: &Ctx<'_>,
    b: &Spanned<RawBaseJoints>,
    field: &str,
    robot: &Robot,
) -> Result<BaseJoints, ScenarioError> {
    let Some(spec) = robot.base else {
        return Err(cx.err(
            b.span(),
            field,
            format!(
                "robot {} has a fixed base (no [base] table in its file): it cannot be inserted \
                 or rolled",
                robot.name
            ),
        ));
    };
    let raw = b.get_ref();
    let insertion_m = match &raw.insertion_mm {
        Some(v) => {
            let mm = cx.finite(v, &format!("{field}.insertion_mm"))?;
            let Some((lo, hi)) = spec.insertion_range_m else {
                return Err(cx.err(
                    v.span(),
                    &format!("{field}.insertion_mm"),
                    format!(
                        "robot {} has no insertion (its [base] has no insertion_mm)",
                        robot.name
                    ),
                ));
            };
            let m = mm * 1e-3;
            if !(lo..=hi).contains(&m) {
                return Err(cx.err(
                    v.span(),
                    &format!("{field}.insertion_mm"),
                    format!(
                        "must be within the robot's insertion range [{}, {}] mm, got {mm}",
                        lo * 1e3,
                        hi * 1e3
                    ),
                ));
            }
            m
        }
        None => spec.insertion_range_m.map_or(0.0, |(lo, _)| lo),
    };
    let roll_rad = match &raw.roll_deg {
        Some(v) => {
            let deg = cx.finite(v, &format!("{field}.roll_deg"))?;
            if !spec.roll {
                return Err(cx.err(
                    v.span(),
                    &format!("{field}.roll_deg"),
                    format!(
                        "robot {} does not roll (its [base] has no roll = true)",
                        robot.name
                    ),
                ));
            }
            deg.to_radians()
        }
        None => 0.0,
    };
    Ok(BaseJoints {
        insertion_m,
        roll_rad,
    })
}
