//! Obstacles placed by intent: a rod, or a wall, where a disk's free path will be at a given
//! time.
//!
//! The free path is the constant-curvature model along the commanded ψ(t), carried by the
//! commanded base joints d(t), φ(t) where the base moves ([`FreePath`]): the simulated base
//! tracks its command exactly (docs/physics.md, "Base joints"), so before any contact the
//! simulated disk follows the model on that base.

use super::obstacle::{Obstacle, ObstacleShape};
use crate::math::{rot_z, Iso3, Quat, Vec3};
use crate::robot::Robot;
use crate::sample::{BaseJoints, Psi};

/// World pose of disk `disk` of segment `segment` on the constant-curvature model at ψ: the
/// kinematics' [`disk_in_world`], under the name the simulator's callers know.
use crate::kinematics::disk_in_world;

/// Where the free model stands at `t_s`: its base joints and every segment's ψ. A closure
/// `Fn(f64) -> Vec<Psi>` is a free path on a fixed base; [`OnBase`] adds the base's motion.
pub trait FreePath {
    fn at(&self, t_s: f64) -> (BaseJoints, Vec<Psi>);
}

impl<F: Fn(f64) -> Vec<Psi>> FreePath for F {
    fn at(&self, t_s: f64) -> (BaseJoints, Vec<Psi>) {
        (BaseJoints::default(), self(t_s))
    }
}

/// A free path whose base moves: the base joints and the segments' ψ, each a function of time.
pub struct OnBase<'a> {
    pub base: &'a dyn Fn(f64) -> BaseJoints,
    pub psi: &'a dyn Fn(f64) -> Vec<Psi>,
}

impl FreePath for OnBase<'_> {
    fn at(&self, t_s: f64) -> (BaseJoints, Vec<Psi>) {
        ((self.base)(t_s), (self.psi)(t_s))
    }
}

/// Disk `disk` of `segment` in {W} on the free path at `t_s`.
pub fn disk_on_path(
    robot: &Robot,
    path: &dyn FreePath,
    segment: usize,
    disk: usize,
    t_s: f64,
) -> Iso3 {
    let (base, psi) = path.at(t_s);
    base.carry(disk_in_world(robot, &psi, segment, disk))
}

/// The free model's pose of disk `disk` of `segment` at `at_s` along `path`, and its
/// displacement over the next millisecond (a direction, not scaled).
fn model_motion(
    robot: &Robot,
    path: &dyn FreePath,
    segment: usize,
    disk: usize,
    at_s: f64,
) -> (Iso3, Vec3) {
    let dt = 1e-3;
    let here = disk_on_path(robot, path, segment, disk, at_s);
    let ahead = disk_on_path(robot, path, segment, disk, at_s + dt);
    (here, ahead.translation.vector - here.translation.vector)
}

/// A rod placed so that disk `disk` of `segment` reaches it at `at_s` while following
/// `trajectory` on the free model: its axis in the disk's plane and across the disk's motion
/// at that instant, its surface touching the disk's rim in the direction the disk moves.
#[allow(clippy::too_many_arguments)] // the scene's `hit` fields, one by one
pub fn hit_rod(
    robot: &Robot,
    trajectory: &dyn FreePath,
    segment: usize,
    disk: usize,
    at_s: f64,
    radius_m: f64,
    length_m: f64,
    name: &str,
) -> Obstacle {
    let (here, motion) = model_motion(robot, trajectory, segment, disk, at_s);
    let base = disk_on_path(robot, trajectory, segment, 0, at_s);
    let psi = trajectory.at(at_s).1[segment - 1];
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

/// A wall placed so that disk `disk` of `segment` reaches it at `at_s` while following
/// `trajectory` on the free model: a square plate (side `side_m`, thickness `thickness_m`)
/// facing the disk's motion at that instant, its face through the point of the disk that
/// leads.
#[allow(clippy::too_many_arguments)] // the scene's `hit` fields, one by one
pub fn hit_wall(
    robot: &Robot,
    trajectory: &dyn FreePath,
    segment: usize,
    disk: usize,
    at_s: f64,
    side_m: f64,
    thickness_m: f64,
    name: &str,
) -> Obstacle {
    let (here, motion) = model_motion(robot, trajectory, segment, disk, at_s);
    let seg = &robot.segments[segment - 1];
    wall_across_motion(
        &here,
        &motion,
        seg.disk_radius_m,
        seg.disk_height_m,
        side_m,
        thickness_m,
        name,
    )
}

/// The point of a disk (a cylinder of radius `rim_m` and height `height_m` at `disk_pose`,
/// its axis the pose's z) farthest along the unit direction `u`.
pub fn disk_support_point(disk_pose: &Iso3, u: &Vec3, rim_m: f64, height_m: f64) -> Vec3 {
    let axis = disk_pose.rotation * Vec3::z();
    let along = axis.dot(u);
    let radial = (u - axis * along)
        .try_normalize(1e-12)
        .unwrap_or_else(Vec3::zeros);
    disk_pose.translation.vector + radial * rim_m + axis * (0.5 * height_m * along.signum())
}

/// A wall that a disk at world pose `disk_pose`, moving along `motion`, meets head-on: a box
/// plate whose face (normal −motion) passes through the disk's leading point, centred on it.
/// A disk at rest (nil motion) faces the wall along its own axis.
pub fn wall_across_motion(
    disk_pose: &Iso3,
    motion: &Vec3,
    rim_m: f64,
    height_m: f64,
    side_m: f64,
    thickness_m: f64,
    name: &str,
) -> Obstacle {
    let u = motion
        .try_normalize(1e-12)
        .unwrap_or_else(|| disk_pose.rotation * Vec3::z());
    let face = disk_support_point(disk_pose, &u, rim_m, height_m);
    // The box's local z onto u; a half turn about x where u is −z (rotation_between is
    // undefined there).
    let rotation = Quat::rotation_between(&Vec3::z(), &u)
        .unwrap_or_else(|| Quat::from_axis_angle(&Vec3::x_axis(), std::f64::consts::PI));
    Obstacle {
        name: name.to_string(),
        shape: ObstacleShape::Box {
            center_m: face + u * (0.5 * thickness_m),
            half_extents_m: Vec3::new(0.5 * side_m, 0.5 * side_m, 0.5 * thickness_m),
            rotation_rad: rotation.scaled_axis(),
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
    fn the_wall_faces_the_motion_through_the_disks_leading_point() {
        let rot = UnitQuaternion::from_euler_angles(0.3, -0.7, 1.1);
        let pose = Iso3::from_parts(Translation3::new(0.01, -0.02, 0.05), rot);
        let (rim, h, side, thick) = (0.004, 0.0035, 0.08, 0.01);
        for motion in [
            rot * Vec3::new(0.3, 0.4, 0.5),
            -Vec3::z(),
            Vec3::z(),
            Vec3::x(),
        ] {
            let wall = wall_across_motion(&pose, &motion, rim, h, side, thick, "wall");
            let ObstacleShape::Box {
                center_m,
                half_extents_m,
                rotation_rad,
            } = wall.shape
            else {
                panic!("a box")
            };
            let u = motion.normalize();
            let r = Quat::from_scaled_axis(rotation_rad);
            assert!(
                (r * Vec3::z() - u).norm() < 1e-12,
                "the plate's normal is the motion"
            );
            assert_eq!(half_extents_m, Vec3::new(0.04, 0.04, 0.005));
            // The face plane is the disk's extent along u: every rim point and face corner of
            // the cylinder is behind it, one touches it.
            let face = center_m - u * 0.005;
            let axis = rot * Vec3::z();
            let e1 = axis.cross(&Vec3::x()).normalize();
            let e2 = axis.cross(&e1);
            let mut lead = f64::NEG_INFINITY;
            for i in 0..360 {
                let a = f64::from(i).to_radians();
                for s in [-0.5, 0.5] {
                    let p = pose.translation.vector
                        + (e1 * a.cos() + e2 * a.sin()) * rim
                        + axis * (s * h);
                    lead = lead.max((p - face).dot(&u));
                }
            }
            assert!(
                lead <= 1e-12 && lead > -1e-4,
                "touching, not crossing: {lead}"
            );
        }
    }

    fn desectbot() -> Robot {
        Robot::load(std::path::Path::new("scenes/robots/desectbot.toml")).unwrap()
    }

    /// A bend of both segments over 2 s from 0.5 s (desectbot-rod-seg1's quintic).
    fn bend(t: f64) -> Vec<Psi> {
        let s = ((t - 0.5) / 2.0).clamp(0.0, 1.0);
        let (a, b) = (
            Psi::from_deg_pairs(&[85.0, 0.0, 85.0, 90.0]),
            Psi::from_deg_pairs(&[45.0, 30.0, 45.0, 120.0]),
        );
        a.iter()
            .zip(&b)
            .map(|(a, b)| Psi {
                theta_l: a.theta_l + s * (b.theta_l - a.theta_l),
                delta: a.delta + s * (b.delta - a.delta),
            })
            .collect()
    }

    fn rod_and_wall(robot: &Robot, path: &dyn FreePath) -> [Obstacle; 2] {
        [
            hit_rod(robot, path, 1, 6, 1.5, 0.002, 0.03, "rod"),
            hit_wall(robot, path, 2, 8, 1.5, 0.03, 0.004, "wall"),
        ]
    }

    #[test]
    fn a_base_at_rest_at_zero_places_bit_for_bit_as_a_fixed_base() {
        let robot = desectbot();
        let zero = |_: f64| BaseJoints::default();
        let on_zero = OnBase {
            base: &zero,
            psi: &bend,
        };
        assert_eq!(rod_and_wall(&robot, &on_zero), rod_and_wall(&robot, &bend));
    }

    #[test]
    fn a_base_standing_elsewhere_carries_the_placement_rigidly() {
        // The same ψ(t) on a base inserted 12 mm and rolled 70° (at rest): every placed point
        // is the fixed base's, moved by Tz(d)·Rz(φ), and every direction turned by Rz(φ).
        let robot = desectbot();
        let joints = BaseJoints {
            insertion_m: 0.012,
            roll_rad: 70f64.to_radians(),
        };
        let standing = |_: f64| joints;
        let moved = OnBase {
            base: &standing,
            psi: &bend,
        };
        let t = crate::math::iso3(&Vec3::new(0.0, 0.0, 0.012), &rot_z(70f64.to_radians()));
        let [rod, wall] = rod_and_wall(&robot, &moved);
        let [rod0, wall0] = rod_and_wall(&robot, &bend);
        let (a, b, _) = rod_ends(&rod);
        let (a0, b0, _) = rod_ends(&rod0);
        for (p, p0) in [(a, a0), (b, b0)] {
            assert!((p - (t * nalgebra::Point3::from(p0)).coords).norm() < 1e-12);
        }
        let (
            ObstacleShape::Box {
                center_m,
                rotation_rad,
                ..
            },
            ObstacleShape::Box {
                center_m: c0,
                rotation_rad: r0,
                ..
            },
        ) = (wall.shape, wall0.shape)
        else {
            panic!("boxes")
        };
        assert!((center_m - (t * nalgebra::Point3::from(c0)).coords).norm() < 1e-12);
        let normal = Quat::from_scaled_axis(rotation_rad) * Vec3::z();
        let normal0 = Quat::from_scaled_axis(r0) * Vec3::z();
        assert!((normal - t.rotation * normal0).norm() < 1e-12);
    }

    #[test]
    fn a_moving_base_s_motion_joins_the_disk_s_own() {
        // Only the base moves (ψ held): the disk's motion at the hit is the base's, an
        // insertion along z_w plus a roll about it, so the wall faces that motion (central
        // differences of the base pose, applied to the disk's fixed-base position).
        let robot = desectbot();
        let held = |_: f64| bend(0.0);
        let base = |t: f64| BaseJoints {
            insertion_m: 0.01 * t,
            roll_rad: 0.5 * t,
        };
        let path = OnBase {
            base: &base,
            psi: &held,
        };
        let wall = hit_wall(&robot, &path, 2, 8, 1.0, 0.03, 0.004, "wall");
        let ObstacleShape::Box { rotation_rad, .. } = wall.shape else {
            panic!("a box")
        };
        let disk = disk_in_world(&robot, &bend(0.0), 2, 8).translation.vector;
        let at = |t: f64| base(t).pose() * nalgebra::Point3::from(disk);
        let motion = (at(1.0 + 1e-6) - at(1.0 - 1e-6)).normalize();
        let normal = Quat::from_scaled_axis(rotation_rad) * Vec3::z();
        // The placement's motion is the chord over its next millisecond, not the tangent: on
        // the roll's circle they differ by half the velocity's turn in that time (≈ 3e-5).
        assert!(
            (normal - motion).norm() < 1e-4,
            "{normal:?} against {motion:?}"
        );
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
