//! A task-space scene's paths (seed 001's Section IV-A): the tip target's path, static, and the
//! path the tip sensor measured, growing with every sample, under `world/task/`; the measured
//! tip's error at that instant (the seed's eq (15), as the results' `tracking`) in
//! `plots/tracking_error_mm`.

use super::style::{self, Rgba};
use super::RerunError;
use crate::dls::TaskPath;
use crate::math::Vec3;
use ::rerun::{LineStrips3D, Points3D, RecordingStream, Scalars};

pub const TARGET: &str = "world/task/target";
pub const WAYPOINTS: &str = "world/task/waypoints";
pub const SENSED_TIP: &str = "world/task/sensed_tip";
pub const ERROR_PLOT: &str = "plots/tracking_error_mm";

const TARGET_COLOUR: Rgba = [60, 110, 255, 255];
const SENSED_TIP_COLOUR: Rgba = [255, 200, 0, 255];
const PATH_RADIUS_M: f32 = 2.0e-4;
const WAYPOINT_RADIUS_M: f32 = 6.0e-4;

/// The target path and the sensed tip's, for a scene with a task-space trajectory.
pub struct TaskPaths {
    path: TaskPath,
    /// The tip sensor's id (its index in a tracker sample's poses).
    tip_sensor: usize,
    sensed: Vec<[f32; 3]>,
}

impl TaskPaths {
    /// Logs the target path (static) and starts the sensed one; `tip_sensor` is the tip
    /// sensor's id.
    pub fn start(
        rec: &RecordingStream,
        path: &TaskPath,
        tip_sensor: usize,
    ) -> Result<Self, RerunError> {
        let points: Vec<[f32; 3]> = path.points.iter().map(|(_, p)| style::v3(p)).collect();
        rec.log_static(
            TARGET,
            &LineStrips3D::new([points.clone()])
                .with_colors([TARGET_COLOUR])
                .with_radii([PATH_RADIUS_M]),
        )
        .and_then(|()| {
            rec.log_static(
                WAYPOINTS,
                &Points3D::new(points)
                    .with_colors([TARGET_COLOUR])
                    .with_radii([WAYPOINT_RADIUS_M]),
            )
        })
        .map_err(RerunError::log)?;
        Ok(Self {
            path: path.clone(),
            tip_sensor,
            sensed: Vec::new(),
        })
    }

    pub fn tip_sensor(&self) -> usize {
        self.tip_sensor
    }

    /// A measured tip position in {W} at `t_s`: the sensed path so far, and its distance to
    /// the target at that instant.
    pub fn tip(
        &mut self,
        rec: &RecordingStream,
        t_s: f64,
        p_tip_in_w: &Vec3,
    ) -> Result<(), RerunError> {
        self.sensed.push(style::v3(p_tip_in_w));
        style::set_time(rec, t_s);
        let error_mm = self.path.error_mm(t_s, p_tip_in_w);
        rec.log(
            SENSED_TIP,
            &LineStrips3D::new([self.sensed.clone()])
                .with_colors([SENSED_TIP_COLOUR])
                .with_radii([PATH_RADIUS_M]),
        )
        .and_then(|()| rec.log(ERROR_PLOT, &Scalars::single(error_mm)))
        .map_err(RerunError::log)
    }
}
