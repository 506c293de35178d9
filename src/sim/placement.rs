//! Obstacles placed by intent: a rod where a disk's free path will be at a given time.

use super::obstacle::{Obstacle, ObstacleShape};
use crate::kinematics::ConstrainedSegment;
use crate::math::{rot_z, Iso3, Vec3};
use crate::robot::Robot;
use crate::sample::Psi;
use nalgebra::UnitQuaternion;

/// World pose of disk `disk` of segment `segment` on the constant-curvature model at ψ.
pub fn model_disk_pose(robot: &Robot, psi: &[Psi], segment: usize, disk: usize) -> Iso3 {
    let to_iso = |p: crate::kinematics::EndDiskPose| {
        Iso3::from_parts(p.p_g_in_b.into(), UnitQuaternion::from_matrix(&p.r_g_in_b))
    };
    let mut pose = Iso3::identity();
    for (i, seg) in robot.segments.iter().enumerate().take(segment) {
        let k = i + 1;
        if k < segment {
            pose *= to_iso(
                ConstrainedSegment::free(seg.length_m)
                    .expect("valid")
                    .end_disk(psi[i]),
            );
        } else if disk > 0 {
            // Disk j sits at σ_j on the same arc: the end of a segment of length σ_j bent by
            // the same curvature, i.e. by (σ_j/L)·(θ0 − θ_L).
            let sigma = seg.sigma_of_disk_m(disk);
            let frac = sigma / seg.length_m;
            let part = Psi {
                theta_l: crate::math::THETA_0 - frac * (crate::math::THETA_0 - psi[i].theta_l),
                delta: psi[i].delta,
            };
            pose *= to_iso(
                ConstrainedSegment::free(sigma)
                    .expect("valid")
                    .end_disk(part),
            );
        }
    }
    pose
}

/// A rod placed so that disk `disk` of `segment` reaches it at `at_s` while following
/// `trajectory` on the free model: its axis in the disk's plane and across the disk's motion
/// at that instant, its surface touching the disk's rim in the direction the disk moves.
#[allow(clippy::too_many_arguments)] // the scene's `hit` fields, one by one
pub fn hit_rod(
    robot: &Robot,
    trajectory: &dyn Fn(f64) -> Vec<Psi>,
    segment: usize,
    disk: usize,
    at_s: f64,
    radius_m: f64,
    length_m: f64,
    name: &str,
) -> Obstacle {
    let dt = 1e-3;
    let here = model_disk_pose(robot, &trajectory(at_s), segment, disk);
    let ahead = model_disk_pose(robot, &trajectory(at_s + dt), segment, disk);
    let motion = ahead.translation.vector - here.translation.vector;
    // Broadside to the motion: the rod lies in the disk's plane, across the direction the disk
    // moves, so it blocks that motion whichever way the bending plane turns (a rod across the
    // bending plane alone lets δ-motion slide the disk along it).
    let disk_axis = here.rotation * Vec3::z();
    let axis = match motion.cross(&disk_axis).try_normalize(1e-12) {
        Some(a) => a,
        None => {
            let base = model_disk_pose(robot, &trajectory(at_s), segment, 0);
            let psi = trajectory(at_s)[segment - 1];
            base.rotation * (rot_z(-psi.delta) * Vec3::y())
        }
    };
    let across = (motion - axis * axis.dot(&motion)).normalize();
    let rim = robot.segments[segment - 1].disk_radius_m;
    let center = here.translation.vector + across * (rim + radius_m);
    Obstacle {
        name: name.to_string(),
        shape: ObstacleShape::Rod {
            a_m: center - axis * (0.5 * length_m),
            b_m: center + axis * (0.5 * length_m),
            radius_m,
        },
        friction: 0.5,
        compliance: None,
    }
}
