//! `[trajectory]`: a quintic between two configurations or a list of waypoints.

use toml::Spanned;

use crate::sample::Psi;
use crate::synth::QuinticTrajectory;

use super::ctx::{not_applicable, Ctx};
use crate::scenario::error::ScenarioError;
use crate::scenario::model::Trajectory;
use crate::scenario::schema::{RawTrajectory, RawTrajectoryKind};
use crate::text_pos::SpannedChecks;

pub(super) fn trajectory(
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
