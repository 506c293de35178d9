//! Constant-curvature and constrained kinematics of one continuum segment (eqs 1–12) and the
//! joint-space kinematics of the robot (eqs 13–16).

mod constrained;
mod joint_space;

pub use constrained::{ConstrainedSegment, ContactFrame, EndDiskPose, KinematicsError};
pub use joint_space::{coupling_matrix, jacobian_q_psi, jacobian_q_psi_segment, q_segment};
