//! The joints between consecutive disks, one per gap, as the robot file's `skeleton` says:
//!
//! - `ball`: a multibody ball joint at the primary backbone in the middle of the gap, springs
//!   k = EI/p on both bending axes and a stiff twist spring (re-anchored every step by the
//!   simulator, docs/design.md).
//! - `scd`: DESectBot's spatial cross-curved disks (seed 001, Section II-B): the two disks of a
//!   gap roll on each other's cylindrical arcs, so the gap turns about one axis in the disk
//!   plane only, and successive gaps are turned 90°. Modelled as a multibody revolute joint at
//!   the middle of the gap (the pivot of the seed's Fig. 3 and eq (11)); docs/physics.md "The SCD
//!   skeleton" derives it and bounds its error against true rolling. Stops at ± the gap limit
//!   (Rapier joint limits), spring k = EI/(2p): only every other gap bends about a given axis,
//!   so the segment keeps the file's bending stiffness EI about both axes.

use super::build::Layout;
use super::config::SimConfig;
use super::convert::to_glam_vec;
use super::error::SimError;
use crate::robot::{Robot, Segment, Skeleton};
use nalgebra::{UnitQuaternion, UnitVector3};
use rapier3d_f64::prelude::*;

/// Index of the first angular coordinate of a multibody joint (after the three linear ones):
/// the ball joint's three rotation coordinates are 3, 4, 5; a revolute's one angle is 3.
const ANGULAR: usize = 3;

/// The joints of the whole chain; index g joins disk g − 1 to disk g (index 0 is unused).
pub struct GapJoints {
    pub handles: Vec<Option<MultibodyJointHandle>>,
    /// Which skeleton each joint belongs to (the segment of its upper disk).
    pub skeleton: Vec<Skeleton>,
    /// Bending stiffness of each joint about each of its bending axes, N·m/rad.
    pub bending_k: Vec<f64>,
    /// Twist stiffness of each ball joint, N·m/rad (0 for a revolute: twist is locked).
    pub twist_k: Vec<f64>,
}

/// Inserts one joint per gap, then sets the damping, armature and (for revolutes) springs
/// once the multibody is complete (inserting joints rebuilds it).
pub fn insert_gap_joints(
    world: &mut PhysicsWorld,
    robot: &Robot,
    layout: &Layout,
    bodies: &[RigidBodyHandle],
    config: &SimConfig,
) -> Result<GapJoints, SimError> {
    let mut out = GapJoints {
        handles: vec![None],
        skeleton: vec![Skeleton::Ball],
        bending_k: vec![0.0],
        twist_k: vec![0.0],
    };
    for g in 1..layout.n_disks() {
        let (k, j) = layout.owner[g];
        let seg = &robot.segments[k - 1];
        let half = 0.5 * layout.pitch_m[g];
        let (anchor1, anchor2) = (Vector::new(0.0, 0.0, half), Vector::new(0.0, 0.0, -half));
        let ei_over_p = seg.bending_stiffness_n_m2 / layout.pitch_m[g];
        let (joint, bending_k, twist_k): (GenericJoint, f64, f64) = match seg.skeleton {
            Skeleton::Ball => (
                SphericalJointBuilder::new()
                    .local_anchor1(anchor1)
                    .local_anchor2(anchor2)
                    .contacts_enabled(false)
                    .into(),
                ei_over_p,
                ei_over_p * config.twist_stiffness_factor,
            ),
            Skeleton::Scd => {
                let axis = to_glam_vec(&seg.scd_gap_axis(j));
                let mut b = RevoluteJointBuilder::new(axis)
                    .local_anchor1(anchor1)
                    .local_anchor2(anchor2)
                    .contacts_enabled(false);
                if let Some(limit) = seg.gap_limit_rad {
                    b = b.limits([-limit, limit]);
                }
                (b.into(), 0.5 * ei_over_p, 0.0)
            }
        };
        let handle = world
            .insert_multibody_joint(bodies[g - 1], bodies[g], joint)
            .ok_or_else(|| SimError::Robot {
                segment: k,
                message: format!("Rapier refused the joint below disk {j}"),
            })?;
        out.handles.push(Some(handle));
        out.skeleton.push(seg.skeleton);
        out.bending_k.push(bending_k);
        out.twist_k.push(twist_k);
    }

    for g in 1..layout.n_disks() {
        let handle = out.handles[g].expect("every gap has a joint");
        let Some((mb, link_id)) = world.multibody_joints.get_mut(handle) else {
            continue;
        };
        let offset = mb.link(link_id).map_or(0, |l| l.assembly_id());
        let stiffness: &[f64] = match out.skeleton[g] {
            // Bending about x and y, twist about z.
            Skeleton::Ball => &[out.bending_k[g], out.bending_k[g], out.twist_k[g]],
            Skeleton::Scd => &[out.bending_k[g]],
        };
        for (axis, &k) in stiffness.iter().enumerate() {
            mb.damping_mut()[offset + axis] = k * config.gap_damping_s;
            mb.armature_mut()[offset + axis] = k * config.armature_time_s.powi(2);
        }
        if out.skeleton[g] == Skeleton::Scd {
            // The revolute's coordinate is its true angle: a spring at rest 0 needs no
            // re-anchoring.
            if let Some(link) = mb.link_mut(link_id) {
                link.joint.set_spring(ANGULAR, out.bending_k[g], 0.0);
            }
        }
    }
    Ok(out)
}

/// The rotation gap j of `seg` takes in the equal-gap shape whose every ball gap turns by
/// `alpha_rad` about `axis` (in the disk plane). A ball gap turns so itself; an SCD gap by
/// β_j = 2 α (axis·a_j) about its own axis a_j: half the gaps bend about each axis, so each
/// takes twice its share, and the segment's total bend Σ β_j a_j equals N α·axis, as the ball
/// chain's does to first order.
pub fn gap_rotation(
    seg: &Segment,
    j: usize,
    axis: &UnitVector3<f64>,
    alpha_rad: f64,
) -> UnitQuaternion<f64> {
    match seg.skeleton {
        Skeleton::Ball => UnitQuaternion::from_axis_angle(axis, alpha_rad),
        Skeleton::Scd => {
            let a_j = UnitVector3::new_unchecked(seg.scd_gap_axis(j));
            UnitQuaternion::from_axis_angle(&a_j, 2.0 * alpha_rad * axis.dot(&a_j))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{so3_log, Vec3};

    fn desectbot() -> Robot {
        Robot::load(std::path::Path::new("scenes/robots/desectbot.toml")).unwrap()
    }

    /// The product of the equal-gap rotations of one segment.
    fn segment_rotation(seg: &Segment, axis: &UnitVector3<f64>, alpha: f64) -> UnitQuaternion<f64> {
        (1..=seg.disks).fold(UnitQuaternion::identity(), |r, j| {
            r * gap_rotation(seg, j, axis, alpha)
        })
    }

    #[test]
    fn scd_gaps_turn_about_their_own_axes_by_twice_their_share() {
        let r = desectbot();
        let seg = &r.segments[1]; // phase 45°: both gap axes see every bending plane
        let delta: f64 = 0.7;
        let axis = UnitVector3::new_normalize(Vec3::new(delta.sin(), delta.cos(), 0.0));
        let alpha = 0.05;
        for j in 1..=seg.disks {
            let phi = gap_rotation(seg, j, &axis, alpha).scaled_axis();
            let a = seg.scd_gap_axis(j);
            // About a_j only, by 2α (u·a_j).
            assert!((phi - phi.dot(&a) * a).norm() < 1e-15, "gap {j}: {phi}");
            assert!((phi.dot(&a) - 2.0 * alpha * axis.dot(&a)).abs() < 1e-15);
        }
    }

    #[test]
    fn the_scd_segment_bends_as_the_ball_segment_to_first_order() {
        // Σ β_j a_j = N α u: the two chains' end rotations differ only by the crossed
        // rotations' commutators, O((Nα)²); halving α quarters the difference.
        let r = desectbot();
        let mut ball = r.segments[1].clone();
        ball.skeleton = Skeleton::Ball;
        let scd = &r.segments[1];
        let axis = UnitVector3::new_normalize(Vec3::new(0.3, 0.8, 0.0));
        let gap = |alpha: f64| {
            let d = segment_rotation(&ball, &axis, alpha).inverse()
                * segment_rotation(scd, &axis, alpha);
            so3_log(&d.to_rotation_matrix().into_inner()).norm()
        };
        let (big, small) = (gap(0.04), gap(0.02));
        let total = 8.0 * 0.04;
        assert!(
            big < total * total,
            "{big} against (Nα)² = {}",
            total * total
        );
        assert!((big / small - 4.0).abs() < 0.1, "{big} / {small}");
    }
}
