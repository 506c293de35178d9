//! The layout a recording opens with: the 3-D world on the left, one μ_k/ε_k plot per segment
//! and the event log on the right (a task-space scene adds its tip tracking error there; with several methods, a third column "methods": one plot per
//! segment with every method's score against its threshold, and the methods' events); in the
//! 3-D view the robot, the obstacles and the contacts
//! show the present (Rerun's default, the latest value at the time cursor) and each segment's
//! axodes the last detection window Q_k, so the ruled surface being swept now stands beside the
//! robot instead of a whole run of lines covering it.
//!
//! The SDK's [`Blueprint`] lays out containers and views, but its per-entity overrides are
//! visualizer overrides: it cannot give one entity a visible time range (the viewer reads that
//! from `VisibleTimeRanges` logged at the entity's override path, where the Python SDK logs it).
//! So [`send`] lets the SDK write its blueprint messages into memory, logs the time ranges into
//! the same blueprint store, and sends both to the recording before the activation command.

use super::layout::{self, EVENTS, METHODS, WORLD};
use super::methods::Shown;
use super::style::TIMELINE;
use super::RerunError;
use crate::robot::Robot;
use ::rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, ContainerLike, Horizontal, Spatial3DView,
    TextLogView, TimeSeriesView, Vertical,
};
use ::rerun::external::re_log_types::{BlueprintActivationCommand, EntityPath};
use ::rerun::external::re_sdk_types::blueprint::archetypes::{
    PlotLegend, ViewContents, VisibleTimeRanges,
};
use ::rerun::external::re_sdk_types::blueprint::components::{Corner2D, VisibleTimeRange};
use ::rerun::external::re_sdk_types::datatypes::{self, TimeInt, TimeRangeBoundary};
use ::rerun::external::uuid::Uuid;
use ::rerun::log::LogMsg;
use ::rerun::{RecordingStream, RecordingStreamBuilder, StoreKind};

/// The world, the μ_k plots and the methods column, when there is one.
const COLUMN_SHARES_WITH_METHODS: [f32; 3] = [0.4, 0.27, 0.33];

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

/// The "methods" column: per segment, every method's score and threshold in one plot (all
/// scores are in metres), then their detections and localizations; and the plots' ids.
fn methods_column(
    n_segments: usize,
    methods: &[Shown],
) -> Result<(ContainerLike, Vec<Uuid>), RerunError> {
    let mut views: Vec<ContainerLike> = (1..=n_segments)
        .map(|k| {
            let contents = methods.iter().flat_map(|m| {
                [
                    format!("+ {}", layout::method_score_path(&m.part, k)),
                    format!("+ {}", layout::method_threshold_path(&m.part, k)),
                ]
            });
            TimeSeriesView::new(format!("segment {k}: methods' scores [m]"))
                .with_origin(METHODS)
                .with_contents(contents)
                .into()
        })
        .collect();
    let plots = views.iter().map(view_id).collect::<Result<_, _>>()?;
    let events = methods
        .iter()
        .map(|m| format!("+ {}", layout::method_events_path(&m.part)));
    views.push(
        TextLogView::new("methods: events")
            .with_origin(METHODS)
            .with_contents(events)
            .into(),
    );
    Ok((Vertical::new(views).with_name("methods").into(), plots))
}

/// Sends the layout of the module docs to `rec` and makes it active; `methods` are the methods
/// logged under `methods/` (none: no methods column); `first` is the label of the method whose
/// score the per-segment plots show (`None`: the scene's paper method).
pub fn send(
    rec: &RecordingStream,
    robot: &Robot,
    methods: &[Shown],
    first: Option<&str>,
    tracking: bool,
) -> Result<(), RerunError> {
    let n = robot.n_segments();
    // The paper's score is μ_k against ε_k, in m; another method's is its own.
    let title = |k: usize| match first {
        Some(label) if !label.starts_with("paper") => {
            format!("segment {k}: {label} score vs threshold")
        }
        _ => format!("segment {k}: μ_{k} vs ε_{k} [m]"),
    };
    let mut right: Vec<ContainerLike> = (1..=n)
        .map(|k| {
            TimeSeriesView::new(title(k))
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
    // A localizer's posterior over each segment's disks (`beam`), side by side; empty for the
    // paper's.
    let posteriors: Vec<ContainerLike> = (1..=n)
        .map(|k| {
            BarChartView::new(format!("segment {k}: posterior, 0 no contact, j disk d_j"))
                .with_origin(layout::posterior_path(k))
                .into()
        })
        .chain(std::iter::once(
            BarChartView::new("arm: posterior, 0 no contact, m segment m")
                .with_origin(layout::ARM_POSTERIOR)
                .into(),
        ))
        .collect();
    right.push(Horizontal::new(posteriors).into());
    right.push(
        TimeSeriesView::new("tracker distortion indicator [mm]")
            .with_origin(layout::INDICATORS)
            .into(),
    );
    if tracking {
        right.push(
            TimeSeriesView::new("tip tracking error [mm]")
                .with_origin(super::task::ERROR_PLOT)
                .into(),
        );
    }
    let world: ContainerLike = Spatial3DView::new("world").with_origin(WORLD).into();
    let world_id = view_id(&world)?;
    let (root, legends) = if methods.is_empty() {
        let root =
            Horizontal::new([world, Vertical::new(right).into()]).with_column_shares([0.6, 0.4]);
        (root, Vec::new())
    } else {
        let (column, plots) = methods_column(n, methods)?;
        let root = Horizontal::new([world, Vertical::new(right).into(), column])
            .with_column_shares(COLUMN_SHARES_WITH_METHODS);
        (root, plots)
    };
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
    msgs.extend(extra_messages(&activation, |bp| {
        log_time_ranges(bp, world_id, &recent_entities(robot))?;
        log_legends(bp, &legends)
    })?);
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

/// The rows `log` writes, in the blueprint store that `activation` activates: what the SDK's
/// `Blueprint` cannot say.
fn extra_messages(
    activation: &BlueprintActivationCommand,
    log: impl FnOnce(&RecordingStream) -> Result<(), RerunError>,
) -> Result<Vec<LogMsg>, RerunError> {
    let store = &activation.blueprint_id;
    debug_assert_eq!(store.kind(), StoreKind::Blueprint);
    let (bp, storage) = RecordingStreamBuilder::from_store_id(store)
        .send_properties(false)
        .memory()
        .map_err(err)?;
    // The SDK's blueprint rows are all at blueprint time 0: these belong with them.
    bp.set_time_sequence("blueprint", 0);
    log(&bp)?;
    let msgs = storage.take();
    drop(bp);
    // The store's info is already in the SDK's messages.
    Ok(msgs
        .into_iter()
        .filter(|m| matches!(m, LogMsg::ArrowMsg(..)))
        .collect())
}

/// `VisibleTimeRanges` at each entity's override path in view `view`.
fn log_time_ranges(
    bp: &RecordingStream,
    view: Uuid,
    entities: &[(String, f64)],
) -> Result<(), RerunError> {
    for (path, window_s) in entities {
        let at = ViewContents::blueprint_base_visualizer_path_for_entity(
            view,
            &EntityPath::from(path.as_str()),
        );
        bp.log(at, &VisibleTimeRanges::new([recent(*window_s)]))
            .map_err(err)?;
    }
    Ok(())
}

/// The legend of each plot of `views` in its top-left corner (a view property, at
/// `view/{id}/PlotLegend` as the Python SDK logs it): the scores lie near zero for most of a
/// run, where the default bottom-left legend would hide them.
fn log_legends(bp: &RecordingStream, views: &[Uuid]) -> Result<(), RerunError> {
    for id in views {
        let legend = PlotLegend::new().with_corner(Corner2D::LeftTop);
        bp.log(format!("view/{id}/PlotLegend"), &legend)
            .map_err(err)?;
    }
    Ok(())
}
