//! The layout a recording opens with: the 3-D world on the left, one μ_k/ε_k plot per segment
//! and the event log on the right; in the 3-D view the robot, the obstacles and the contacts
//! show the present (Rerun's default, the latest value at the time cursor) and each segment's
//! axodes the last detection window Q_k, so the ruled surface being swept now stands beside the
//! robot instead of a whole run of lines covering it.
//!
//! The SDK's [`Blueprint`] lays out containers and views, but its per-entity overrides are
//! visualizer overrides: it cannot give one entity a visible time range (the viewer reads that
//! from `VisibleTimeRanges` logged at the entity's override path, where the Python SDK logs it).
//! So [`send`] lets the SDK write its blueprint messages into memory, logs the time ranges into
//! the same blueprint store, and sends both to the recording before the activation command.

use super::layout::{self, EVENTS, WORLD};
use super::style::TIMELINE;
use super::RerunError;
use crate::robot::Robot;
use ::rerun::blueprint::{
    Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView, TextLogView,
    TimeSeriesView, Vertical,
};
use ::rerun::external::re_log_types::{BlueprintActivationCommand, EntityPath};
use ::rerun::external::re_sdk_types::blueprint::archetypes::{ViewContents, VisibleTimeRanges};
use ::rerun::external::re_sdk_types::blueprint::components::VisibleTimeRange;
use ::rerun::external::re_sdk_types::datatypes::{self, TimeInt, TimeRangeBoundary};
use ::rerun::external::uuid::Uuid;
use ::rerun::log::LogMsg;
use ::rerun::{RecordingStream, RecordingStreamBuilder, StoreKind};

fn err(e: impl std::fmt::Display) -> RerunError {
    RerunError::log(e)
}

/// The time range showing the last `window_s` up to the time cursor on `sim_time`.
pub fn recent(window_s: f64) -> VisibleTimeRange {
    let ns = (window_s * 1e9).round() as i64;
    VisibleTimeRange(datatypes::VisibleTimeRange {
        timeline: TIMELINE.into(),
        range: datatypes::TimeRange {
            start: TimeRangeBoundary::CursorRelative(TimeInt(-ns)),
            end: TimeRangeBoundary::AT_CURSOR,
        },
    })
}

/// Which entities of the 3-D view show a time range rather than the present: both axodes of
/// every segment k, over its detection window Q_k (the robot file's; a `--q-s` override
/// is not seen by an observer, and the range only has to be about a window).
pub fn recent_entities(robot: &Robot) -> Vec<(String, f64)> {
    robot
        .segments
        .iter()
        .enumerate()
        .flat_map(|(i, seg)| {
            let q_s = seg.detection.window_s;
            ["expected", "sensed"].map(|which| (layout::axode_path(i + 1, which), q_s))
        })
        .collect()
}

/// Sends the layout of the module docs to `rec` and makes it active.
pub fn send(rec: &RecordingStream, robot: &Robot) -> Result<(), RerunError> {
    let n = robot.n_segments();
    let mut right: Vec<ContainerLike> = (1..=n)
        .map(|k| {
            TimeSeriesView::new(format!("segment {k}: μ_{k} vs ε_{k} [m]"))
                .with_origin(layout::smd_path(k))
                .with_contents(["+ $origin/**", "- $origin/gated"])
                .into()
        })
        .collect();
    right.push(
        TextLogView::new("events")
            .with_origin(EVENTS)
            .with_contents(["+ $origin/**", "- $origin/windows"])
            .into(),
    );
    let world: ContainerLike = Spatial3DView::new("world").with_origin(WORLD).into();
    let world_id = view_id(&world)?;
    let root = Horizontal::new([world, Vertical::new(right).into()]).with_column_shares([0.6, 0.4]);
    let mut msgs = sdk_messages(rec, &Blueprint::new(root))?;
    let activation = msgs
        .iter()
        .find_map(|m| match m {
            LogMsg::BlueprintActivationCommand(cmd) => Some(cmd.clone()),
            _ => None,
        })
        .ok_or_else(|| err("the SDK's blueprint has no activation command"))?;
    msgs.retain(|m| {
        m.store_id() == &activation.blueprint_id
            && !matches!(m, LogMsg::BlueprintActivationCommand(_))
    });
    msgs.extend(time_range_messages(
        &activation,
        world_id,
        &recent_entities(robot),
    )?);
    rec.send_blueprint(msgs, activation);
    Ok(())
}

/// The id of a view, from its blueprint path `view/{uuid}`.
fn view_id(view: &ContainerLike) -> Result<Uuid, RerunError> {
    let ContainerLike::View(v) = view else {
        return Err(err("not a view"));
    };
    let path = v.blueprint_path();
    path.last()
        .and_then(|part| part.unescaped_str().parse::<Uuid>().ok())
        .ok_or_else(|| err(format!("no view id in the blueprint path {path}")))
}

/// What the SDK sends for `blueprint`: caught by a stream into memory (of `rec`'s application,
/// as [`Blueprint::send`] names the blueprint after the stream it is given).
fn sdk_messages(rec: &RecordingStream, blueprint: &Blueprint) -> Result<Vec<LogMsg>, RerunError> {
    let app_id = rec
        .store_info()
        .map_or_else(|| "axode".into(), |i| i.application_id().clone());
    let (capture, storage) = RecordingStreamBuilder::new(app_id)
        .send_properties(false)
        .memory()
        .map_err(err)?;
    blueprint
        .send(&capture, BlueprintActivation::default())
        .map_err(err)?;
    let msgs = storage.take();
    drop(capture);
    Ok(msgs)
}

/// `VisibleTimeRanges` at each entity's override path in view `view`, in the blueprint store
/// that `activation` activates.
fn time_range_messages(
    activation: &BlueprintActivationCommand,
    view: Uuid,
    entities: &[(String, f64)],
) -> Result<Vec<LogMsg>, RerunError> {
    let store = &activation.blueprint_id;
    debug_assert_eq!(store.kind(), StoreKind::Blueprint);
    let (bp, storage) = RecordingStreamBuilder::from_store_id(store)
        .send_properties(false)
        .memory()
        .map_err(err)?;
    // The SDK's blueprint rows are all at blueprint time 0: these belong with them.
    bp.set_time_sequence("blueprint", 0);
    for (path, window_s) in entities {
        let at = ViewContents::blueprint_base_visualizer_path_for_entity(
            view,
            &EntityPath::from(path.as_str()),
        );
        bp.log(at, &VisibleTimeRanges::new([recent(*window_s)]))
            .map_err(err)?;
    }
    let msgs = storage.take();
    drop(bp);
    // The store's info is already in the SDK's messages.
    Ok(msgs
        .into_iter()
        .filter(|m| matches!(m, LogMsg::ArrowMsg(..)))
        .collect())
}
