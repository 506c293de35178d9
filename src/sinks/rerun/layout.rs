//! Where things go in a recording: the entity paths and what is logged once (static); the
//! layout that shows them is in `blueprint.rs`.

use super::style::{self, Rgba};
use super::RerunError;
use crate::robot::Robot;
use ::rerun::RecordingStream;

pub const WORLD: &str = "world";
pub const BACKBONE: &str = "world/robot/backbone";
pub const CONTACTS_TRUTH: &str = "world/contacts/truth";
pub const ESTIMATE: &str = "world/contacts/estimate";
pub const EVENTS: &str = "events";
/// A localizer's posterior over segment k's disks d_1 … d_N, as a bar chart
/// ([`posterior_bars`]).
pub fn posterior_path(k: usize) -> String {
    format!("localization/seg{k}/posterior")
}
/// A localizer's posterior over the arm: bar 0 no contact, bar m a contact on segment m.
pub const ARM_POSTERIOR: &str = "localization/arm/posterior";
/// The bars of a posterior: bar j is disk d_j, and bar 0 no contact (0 where the localizer
/// does not weigh it), so that a bar's index is its disk's.
pub fn posterior_bars(l: &crate::localize::Localization) -> Vec<f64> {
    std::iter::once(l.no_contact.unwrap_or(0.0))
        .chain(l.posterior.iter().copied())
        .collect()
}
/// Every detection-window start and reset (many, with noise); not in the default view.
pub const WINDOW_EVENTS: &str = "events/windows";

/// Disk j of segment k (j = 0 only for segment 1: the robot's base).
pub fn disk_path(k: usize, j: usize) -> String {
    format!("world/robot/seg{k}/disk{j}")
}

pub fn sensor_path(s: usize) -> String {
    format!("world/sensors/{s}")
}

pub fn sensor_truth_path(s: usize) -> String {
    format!("world/sensors_truth/{s}")
}

/// The tracker's distortion indicators, one series per sensor, in mm.
pub const INDICATORS: &str = "plots/indicator_mm";

/// Sensor `s`'s distortion indicator, mm.
pub fn indicator_path(s: usize) -> String {
    format!("{INDICATORS}/sensor{s}")
}

pub fn axode_path(k: usize, which: &str) -> String {
    format!("world/axode/seg{k}/{which}")
}

pub fn smd_path(k: usize) -> String {
    format!("plots/smd/seg{k}")
}

pub fn epsilon_path(k: usize) -> String {
    format!("plots/smd/seg{k}/epsilon")
}

/// μ_k while the gate was closed; not in the default view (it would set the plot's scale).
pub fn gated_path(k: usize) -> String {
    format!("plots/smd/seg{k}/gated")
}

/// Where every method's score, threshold and events go when a run has several methods.
pub const METHODS: &str = "methods";

/// A method's label as one entity path part, escaped as Rerun escapes it (`:`, `=` and `,`
/// get a backslash), so that the viewer's entity tree shows the label as `--method` names it.
pub fn method_part(label: &str) -> String {
    ::rerun::external::re_log_types::EntityPathPart::new(label).escaped_string()
}

/// Method `part`'s score on segment k (gate open; NaN elsewhere).
pub fn method_score_path(part: &str, k: usize) -> String {
    format!("{METHODS}/{part}/seg{k}/score")
}

/// Method `part`'s score on segment k with its gate closed; not in the default view.
pub fn method_gated_path(part: &str, k: usize) -> String {
    format!("{METHODS}/{part}/seg{k}/gated")
}

pub fn method_threshold_path(part: &str, k: usize) -> String {
    format!("{METHODS}/{part}/seg{k}/threshold")
}

/// Method `part`'s detections and localizations.
pub fn method_events_path(part: &str) -> String {
    format!("{METHODS}/{part}/events")
}

/// Method `part`'s every window start and reset; not in the default view.
pub fn method_window_events_path(part: &str) -> String {
    format!("{METHODS}/{part}/events/windows")
}

pub fn obstacle_path(name: &str) -> String {
    // An entity path part may hold any text, but '/' would split it.
    format!("world/obstacles/{}", name.replace('/', "_"))
}

fn err(e: impl std::fmt::Display) -> RerunError {
    RerunError::log(e)
}

/// Which entities have their static part (a disk's cylinder, a sensor's axes) logged: each is
/// drawn only once it has a pose, so a replay, which knows only the tracked disks and has no
/// true sensor poses, shows nothing stuck at the origin.
#[derive(Debug, Default)]
pub struct StaticOnce {
    logged: std::collections::HashSet<String>,
}

impl StaticOnce {
    /// Disk j of segment k's cylinder (its frame's z along the backbone, centred).
    pub fn disk(
        &mut self,
        rec: &RecordingStream,
        robot: &Robot,
        k: usize,
        j: usize,
    ) -> Result<(), RerunError> {
        let path = disk_path(k, j);
        let Some(seg) = robot.segment(k) else {
            return Ok(());
        };
        if !self.logged.insert(path.clone()) {
            return Ok(());
        }
        let colour: Rgba = if k == 1 && j == 0 {
            style::BASE_DISK
        } else {
            style::segment_colour(k)
        };
        let disk = ::rerun::Cylinders3D::from_lengths_and_radii(
            [seg.disk_height_m as f32],
            [seg.disk_radius_m as f32],
        )
        .with_colors([colour])
        .with_fill_mode(::rerun::FillMode::Solid);
        rec.log_static(path, &disk).map_err(err)
    }

    /// A sensor frame's axes.
    pub fn axes(&mut self, rec: &RecordingStream, path: &str) -> Result<(), RerunError> {
        if !self.logged.insert(path.to_string()) {
            return Ok(());
        }
        rec.log_static(path, &::rerun::TransformAxes3D::new(style::SENSOR_AXIS_M))
            .map_err(err)
    }
}

/// What never changes: the world's up axis, the backbone's look, the series' names and colours.
pub fn log_static(rec: &RecordingStream, robot: &Robot) -> Result<(), RerunError> {
    rec.log_static(WORLD, &::rerun::ViewCoordinates::RIGHT_HAND_Z_UP())
        .map_err(err)?;
    let backbone = ::rerun::LineStrips3D::update_fields()
        .with_colors([style::BACKBONE])
        .with_radii([style::BACKBONE_RADIUS_M]);
    rec.log_static(BACKBONE, &backbone).map_err(err)?;
    for k in 1..=robot.n_segments() {
        let line = |name: String, colour: Rgba| {
            ::rerun::SeriesLines::new()
                .with_names([name])
                .with_colors([colour])
        };
        rec.log_static(
            smd_path(k),
            &line(format!("μ_{k}"), style::segment_colour(k)),
        )
        .map_err(err)?;
        rec.log_static(epsilon_path(k), &line(format!("ε_{k}"), style::EPSILON))
            .map_err(err)?;
        let gated = line(format!("μ_{k}, gate closed"), style::GATED_SERIES);
        rec.log_static(gated_path(k), &gated).map_err(err)?;
    }
    Ok(())
}
