//! The disks of a robot on the constant-curvature model: disk j of segment k in its segment's
//! base frame {B_k} and in the world {W} = {B_1}, for the ψ of every segment (eqs 4–5 with
//! σ = 0, composed segment by segment).
//!
//! The one place that says where a disk is on the model: obstacle placement, `axode shape`
//! and the viewer's model backbone all call these.

use super::ConstrainedSegment;
use crate::math::{iso3, Iso3, THETA_0};
use crate::robot::{Robot, Segment};
use crate::sample::Psi;

/// Pose of disk `j` of `seg` in the segment's base frame {B_k} on the constant-curvature arc
/// at ψ (j = 0: {B_k} itself, j = N: the end disk {G_k}).
///
/// Disk j sits at σ_j = j·L/N on the same arc: it is the end disk of a segment of length σ_j
/// bent with the same curvature, i.e. by (σ_j/L)·(θ0 − θ_L), in the same plane δ.
///
/// # Panics
/// If the segment's length is not positive (a loaded robot's always is).
///
/// # Examples
/// Disk 2 of 4 on a straight segment of 40 mm is 20 mm up its axis:
/// ```
/// # use axode::robot::Robot;
/// use axode::kinematics::disk_in_base;
/// use axode::math::{Vec3, THETA_0};
/// use axode::sample::Psi;
/// # let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
/// # let mut seg = robot.segments[0].clone();
/// # (seg.length_m, seg.disks) = (0.04, 4);
/// let pose = disk_in_base(&seg, Psi { theta_l: THETA_0, delta: 0.7 }, 2);
/// assert!((pose.translation.vector - Vec3::new(0.0, 0.0, 0.02)).norm() < 1e-15);
/// ```
pub fn disk_in_base(seg: &Segment, psi: Psi, j: usize) -> Iso3 {
    if j == 0 {
        return Iso3::identity();
    }
    let sigma_m = seg.sigma_of_disk_m(j);
    let part = Psi {
        theta_l: THETA_0 - sigma_m / seg.length_m * (THETA_0 - psi.theta_l),
        delta: psi.delta,
    };
    let end = ConstrainedSegment::free(sigma_m)
        .expect("a disk above the base has a positive arc length")
        .end_disk(part);
    iso3(&end.p_g_in_b, &end.r_g_in_b)
}

/// Pose of the end disk {G_k} of `seg` in {B_k} at ψ: p_g^b and R_g^b of eqs (4)–(5), σ = 0.
///
/// # Panics
/// If the segment's length is not positive (a loaded robot's always is).
pub fn end_disk_in_base(seg: &Segment, psi: Psi) -> Iso3 {
    let end = ConstrainedSegment::free(seg.length_m)
        .expect("a validated segment has a positive length")
        .end_disk(psi);
    iso3(&end.p_g_in_b, &end.r_g_in_b)
}

/// World poses ({W} = {B_1}) of every segment's end disk at ψ (one ψ per segment): the
/// product of the segments' end-disk transforms, base to tip. Index k − 1 for segment k.
///
/// # Examples
/// A straight robot's end disks stand on the z axis at the cumulative lengths:
/// ```
/// use axode::kinematics::end_disks_in_world;
/// use axode::math::THETA_0;
/// use axode::robot::Robot;
/// use axode::sample::Psi;
/// let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
/// let straight = vec![Psi { theta_l: THETA_0, delta: 0.0 }; robot.n_segments()];
/// let ends = end_disks_in_world(&robot, &straight);
/// let total: f64 = robot.segments.iter().map(|s| s.length_m).sum();
/// assert!((ends[2].translation.vector.z - total).abs() < 1e-15);
/// ```
pub fn end_disks_in_world(robot: &Robot, psi: &[Psi]) -> Vec<Iso3> {
    let mut pose = Iso3::identity();
    robot
        .segments
        .iter()
        .zip(psi)
        .map(|(seg, &p)| {
            pose *= end_disk_in_base(seg, p);
            pose
        })
        .collect()
}

/// World pose of disk `j` of segment `segment` (1-based) at ψ: the end disks of segments
/// 1..k−1 composed with disk j in {B_k}. Disk 0 is the segment's base {B_k}.
pub fn disk_in_world(robot: &Robot, psi: &[Psi], segment: usize, j: usize) -> Iso3 {
    let mut pose = Iso3::identity();
    for (seg, &p) in robot.segments.iter().zip(psi).take(segment - 1) {
        pose *= end_disk_in_base(seg, p);
    }
    if j > 0 {
        pose *= disk_in_base(&robot.segments[segment - 1], psi[segment - 1], j);
    }
    pose
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{rot_y, rot_z, Mat3, Vec3};
    use proptest::prelude::*;

    fn robot() -> Robot {
        Robot::load("scenes/robots/bajo2012.toml".as_ref()).expect("shipped robot")
    }

    fn close(a: &Iso3, b: &Iso3, tol: f64) -> bool {
        (a.translation.vector - b.translation.vector).norm() < tol
            && a.rotation.angle_to(&b.rotation) < tol
    }

    /// The closed-form circle (docs/design.md): disk j of a segment bent by β = θ0 − θ_L sits at
    /// Rz(−δ)·(L/β)·[1 − cos a, 0, sin a], a = β σ_j/L, turned by Rz(−δ)·Ry(a)·Rz(δ).
    fn on_circle(seg: &Segment, psi: Psi, j: usize) -> (Vec3, Mat3) {
        let beta = THETA_0 - psi.theta_l;
        let a = beta * seg.sigma_of_disk_m(j) / seg.length_m;
        let radius = seg.length_m / beta;
        let p = rot_z(-psi.delta) * Vec3::new(radius * (1.0 - a.cos()), 0.0, radius * a.sin());
        (p, rot_z(-psi.delta) * rot_y(a) * rot_z(psi.delta))
    }

    #[test]
    fn disk_n_is_the_end_disk_of_eqs_4_5_at_sigma_l() {
        let r = robot();
        let psi = Psi {
            theta_l: 40f64.to_radians(),
            delta: -0.6,
        };
        for seg in &r.segments {
            let end = ConstrainedSegment::free(seg.length_m)
                .unwrap()
                .end_disk(psi);
            let want = iso3(&end.p_g_in_b, &end.r_g_in_b);
            assert_eq!(end_disk_in_base(seg, psi), want);
            assert!(close(&disk_in_base(seg, psi, seg.disks), &want, 1e-15));
            assert!((seg.sigma_of_disk_m(seg.disks) - seg.length_m).abs() < 1e-15);
        }
    }

    #[test]
    fn straight_disks_stand_on_the_axis_at_their_arc_length() {
        let r = robot();
        let seg = &r.segments[1];
        for delta in [0.0, 1.0, -2.5] {
            let psi = Psi {
                theta_l: THETA_0,
                delta,
            };
            for j in 0..=seg.disks {
                let p = disk_in_base(seg, psi, j);
                let want = Vec3::new(0.0, 0.0, seg.sigma_of_disk_m(j));
                assert!((p.translation.vector - want).norm() < 1e-15, "j = {j}");
                assert!(p.rotation.angle() < 1e-7, "j = {j}");
            }
        }
    }

    proptest! {
        #[test]
        fn every_disk_lies_on_the_closed_form_circle(
            bend in prop_oneof![0.05f64..1.4, -1.4f64..-0.05], delta in -3.1f64..3.1, k in 0usize..3,
        ) {
            let r = robot();
            let seg = &r.segments[k];
            let psi = Psi { theta_l: THETA_0 - bend, delta };
            for j in 0..=seg.disks {
                let got = disk_in_base(seg, psi, j);
                let (p, rot) = on_circle(seg, psi, j);
                prop_assert!((got.translation.vector - p).norm() < 1e-12, "j = {}", j);
                let want = Iso3::from_parts(p.into(), crate::math::Quat::from_matrix(&rot));
                prop_assert!(got.rotation.angle_to(&want.rotation) < 1e-9, "j = {}", j);
            }
        }

        /// Bent and turned ψ, where only the base-to-tip order of the product passes: the
        /// composed pose against the closed-form circles chained by hand.
        #[test]
        fn the_world_pose_is_the_product_of_the_segments_transforms(
            b in proptest::array::uniform3(prop_oneof![0.1f64..1.3, -1.3f64..-0.1]),
            d in proptest::array::uniform3(-3.1f64..3.1),
            k in 1usize..=3, j in 0usize..=6,
        ) {
            let r = robot();
            let psi: Vec<Psi> = (0..3)
                .map(|i| Psi { theta_l: THETA_0 - b[i], delta: d[i] })
                .collect();
            let (mut p_w, mut r_w) = (Vec3::zeros(), Mat3::identity());
            for (seg, &psi_i) in r.segments.iter().zip(&psi).take(k - 1) {
                let (p, rot) = on_circle(seg, psi_i, seg.disks);
                p_w += r_w * p;
                r_w *= rot;
            }
            let (p, rot) = on_circle(&r.segments[k - 1], psi[k - 1], j);
            let (p_w, r_w) = (p_w + r_w * p, r_w * rot);
            let got = disk_in_world(&r, &psi, k, j);
            prop_assert!((got.translation.vector - p_w).norm() < 1e-12);
            prop_assert!((got.rotation.to_rotation_matrix().matrix() - r_w).norm() < 1e-9);
            // The end disks in {W} are disk N of each segment in {W}, and the next base.
            let ends = end_disks_in_world(&r, &psi);
            let n = r.segments[k - 1].disks;
            prop_assert!(close(&ends[k - 1], &disk_in_world(&r, &psi, k, n), 1e-14));
            if k < 3 {
                prop_assert_eq!(disk_in_world(&r, &psi, k + 1, 0), ends[k - 1]);
            }
        }
    }
}
