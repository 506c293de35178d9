//! Obstacles placed by intent: a rod where a disk's free path will be at a given time.

use super::obstacle::{Obstacle, ObstacleShape};
use crate::math::{rot_z, Iso3, Vec3};
use crate::robot::Robot;
use crate::sample::Psi;

/// World pose of disk `disk` of segment `segment` on the constant-curvature model at ψ: the
/// kinematics' [`disk_in_world`], under the name the simulator's callers know.
use crate::kinematics::disk_in_world;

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
    let here = disk_in_world(robot, &trajectory(at_s), segment, disk);
    let ahead = disk_in_world(robot, &trajectory(at_s + dt), segment, disk);
    let motion = ahead.translation.vector - here.translation.vector;
    let base = disk_in_world(robot, &trajectory(at_s), segment, 0);
    let psi = trajectory(at_s)[segment - 1];
    let bending_normal = base.rotation * (rot_z(-psi.delta) * Vec3::y());
    let rim = robot.segments[segment - 1].disk_radius_m;
    rod_across_motion(
        &here,
        &motion,
        &bending_normal,
        rim,
        radius_m,
        length_m,
        name,
    )
}

/// A rod that a disk at world pose `disk_pose`, moving along `motion`, touches with its rim:
/// the rod's axis in the disk's plane and across the motion, its surface at the rim on the side
/// the disk moves to. `fallback_axis` is the rod's axis when the motion is along the disk's
/// own axis (or nil), where "across the motion in the disk's plane" is undefined.
pub fn rod_across_motion(
    disk_pose: &Iso3,
    motion: &Vec3,
    fallback_axis: &Vec3,
    rim_m: f64,
    radius_m: f64,
    length_m: f64,
    name: &str,
) -> Obstacle {
    // Broadside to the motion: the rod lies in the disk's plane, across the direction the disk
    // moves, so it blocks that motion whichever way the bending plane turns (a rod across the
    // bending plane alone lets δ-motion slide the disk along it).
    let disk_axis = disk_pose.rotation * Vec3::z();
    let axis = motion
        .cross(&disk_axis)
        .try_normalize(1e-12)
        .unwrap_or_else(|| fallback_axis.normalize());
    let across = (motion - axis * axis.dot(motion))
        .try_normalize(1e-12)
        .unwrap_or_else(|| axis.cross(&disk_axis).normalize());
    let center = disk_pose.translation.vector + across * (rim_m + radius_m);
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

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn rod_ends(o: &Obstacle) -> (Vec3, Vec3, f64) {
        match o.shape {
            ObstacleShape::Rod { a_m, b_m, radius_m } => (a_m, b_m, radius_m),
            _ => panic!("a rod"),
        }
    }

    #[test]
    fn the_rod_lies_across_the_motion_in_the_disk_plane_and_touches_the_rim_ahead() {
        let rot = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        let pose = Iso3::from_parts(Translation3::new(0.01, -0.02, 0.05), rot);
        let disk_axis = rot * Vec3::z();
        // A motion partly along the disk axis: only its in-plane part decides where the rod is.
        let motion = rot * Vec3::new(0.3, 0.4, 0.5);
        let (rim, r, len) = (0.004, 0.003, 0.06);
        let rod = rod_across_motion(&pose, &motion, &Vec3::x(), rim, r, len, "rod");
        let (a, b, radius) = rod_ends(&rod);
        let axis = (b - a).normalize();
        assert!(axis.dot(&disk_axis).abs() < 1e-12, "in the disk's plane");
        assert!(axis.dot(&motion).abs() < 1e-12, "across the motion");
        assert!(((b - a).norm() - len).abs() < 1e-12 && radius == r);
        let c = pose.translation.vector;
        let to_axis = (a + b) * 0.5 - c;
        assert!(
            (to_axis.norm() - (rim + r)).abs() < 1e-12,
            "surface at the rim"
        );
        assert!(to_axis.dot(&motion) > 0.0, "on the side the disk moves to");
    }

    #[test]
    fn a_motion_along_the_disk_axis_falls_back_to_the_given_axis() {
        let pose = Iso3::identity();
        let rod = rod_across_motion(&pose, &Vec3::z(), &Vec3::y(), 0.004, 0.003, 0.06, "rod");
        let (a, b, _) = rod_ends(&rod);
        assert!(((b - a).normalize() - Vec3::y()).norm() < 1e-12);
        assert!(a.iter().chain(b.iter()).all(|v| v.is_finite()));
    }
}
