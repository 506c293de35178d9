//! The physics: the robot as rigid disks on an elastic backbone in Rapier (f64, metres), driven
//! by length-controlled backbones or tendons. The only module that imports Rapier; it hands out
//! plain nalgebra snapshots.

mod actuation;
mod build;
mod config;
mod contacts;
mod convert;
mod error;
mod line_friction;
#[cfg(test)]
mod mass_matrix_tests;
mod obstacle;
mod placement;
mod shape;
mod simulator;
mod skeleton;
mod snapshot;

pub use actuation::{calibrated_lengths_m, ActuatorPath};
pub use config::{LineFriction, SimConfig};
pub use contacts::ContactTruth;
pub use error::{Divergence, SimError};
pub use obstacle::{Compliance, Obstacle, ObstacleError, ObstacleShape};
pub use placement::{
    disk_on_path, disk_support_point, hit_rod, hit_wall, rod_across_motion, wall_across_motion,
    FreePath, OnBase,
};
pub use shape::{settle_shape, PoseOut, ShapeReport, ShapeSegment, MAX_SETTLE_S};
pub use simulator::{gap_angles_rad, ignored_by_simulator, Simulator};
pub use snapshot::{ActuatorState, Snapshot};
