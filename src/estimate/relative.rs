//! Eqs (23)–(24): the pose of end disk k relative to the previous one, from tracker poses.

use crate::math::{Iso3, Mat3, Vec3};

/// A timed pose of end disk k in its segment's base frame {B_k} = {G_(k−1)}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RelativePose {
    pub t_s: f64,
    pub p_g_in_b: Vec3,
    pub r_g_in_b: Mat3,
}

/// The disk's pose in the tracker frame, from its sensor's measured pose and the mount offset
/// (the sensor's pose in the disk frame): T_disk = T_sensor · offset⁻¹.
pub fn disk_pose_from_sensor(sensor_in_tracker: &Iso3, offset_in_disk: &Iso3) -> Iso3 {
    sensor_in_tracker * offset_in_disk.inverse()
}

/// Eqs (23)–(24): p̄_g^b = R̄_W^(g_{k−1})·(p̄_(g_k)^W − p̄_(g_{k−1})^W), R̄_g^b = R̄_W^(g_{k−1})·R̄_(g_k)^W.
/// Any tracker frame serves as {W}: only the relative motion enters.
pub fn relative_pose(t_s: f64, base_in_w: &Iso3, end_in_w: &Iso3) -> RelativePose {
    let r_w_in_base = base_in_w
        .rotation
        .to_rotation_matrix()
        .into_inner()
        .transpose();
    RelativePose {
        t_s,
        p_g_in_b: r_w_in_base * (end_in_w.translation.vector - base_in_w.translation.vector),
        r_g_in_b: r_w_in_base * end_in_w.rotation.to_rotation_matrix().into_inner(),
    }
}
