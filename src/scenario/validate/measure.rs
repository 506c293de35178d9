//! `[measure]`: what a run measures of the robot itself besides contacts.

use super::ctx::Ctx;
use crate::scenario::decoupling::decoupling_steps;
use crate::scenario::error::ScenarioError;
use crate::scenario::model::{Measure, Trajectory};
use crate::scenario::schema::RawMeasure;
use crate::text_pos::SpannedChecks;

pub(super) fn measure(
    cx: &Ctx<'_>,
    raw: &RawMeasure,
    trajectory: &Trajectory,
) -> Result<Measure, ScenarioError> {
    let Some(flag) = raw.decoupling.as_ref().filter(|f| *f.get_ref()) else {
        return Ok(Measure::default());
    };
    let field = "measure.decoupling";
    let Trajectory::Waypoints { points } = trajectory else {
        return Err(cx.err(
            flag.span(),
            field,
            "needs a trajectory of kind = \"waypoints\" (the test's steps are its holds)".into(),
        ));
    };
    let steps = decoupling_steps(points);
    if steps.is_empty() {
        return Err(cx.err(
            flag.span(),
            field,
            "the waypoints hold no step of a decoupling test: a step is two consecutive \
             waypoints with the same ψ in which exactly one segment is bent and every other \
             straight (θ_L = 90°)"
                .into(),
        ));
    }
    Ok(Measure {
        decoupling: Some(steps),
    })
}
