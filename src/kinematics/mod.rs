//! Constant-curvature and constrained kinematics of one continuum segment (eqs 1–12), the
//! disks of the whole robot on that model, the joint-space kinematics of the robot
//! (eqs 13–16), its statics by virtual work, ψ read back from an end disk's pose, and the
//! pre-roll command, a segment as an elastic beam under a point force, and the entire
//! manipulator with its base joints (seed 001's insertion and roll).

mod arc;
mod capstan;
mod constrained;
mod inverse;
mod joint_space;
mod manipulator;
mod point_load;
mod point_load_fit;
mod preroll;
mod soft_stationarity;
mod statics;

pub use arc::{disk_in_base, disk_in_world, end_disk_in_base, end_disks_in_world};
pub use capstan::CapstanLines;
pub use constrained::{
    expected_isa, ConstrainedSegment, ContactFrame, EndDiskPose, KinematicsError,
};
pub use inverse::{psi_from_end_disk, Bend, SensedPsi, STRAIGHT_RAD};
pub use joint_space::{coupling_matrix, jacobian_q_psi, jacobian_q_psi_segment, q_segment};
pub use manipulator::{tip_in_world, tip_position_jacobian, BASE_COLUMNS};
pub use point_load::{BeamSegment, BeamShape, GapRotation, PointLoad};
pub use point_load_fit::{stationarity_cost, FitScales, PointLoadFit};
pub use preroll::preroll_psi;
pub use soft_stationarity::soft_stationarity_cost;
pub use statics::{
    contact_residual, disk_position_jacobian, elastic_gradient, end_force_in_base,
    line_generalized_force, normal_force_fit, point_force_fit, point_force_fit_weighted,
    point_force_log_bayes_factor,
};
