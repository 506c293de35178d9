//! The entire manipulator with its base joints (seed 001, Section III-C): the pose of the tip
//! sensor in the world for ψ = [d, φ, θ_L1, δ1, …, θ_Ln, δn] (eq 6) and its position Jacobian
//! (eq 7), the one the damped-least-squares controller inverts (eqs 8–10).
//!
//! The world {W} is where the base stands at d = 0, φ = 0; the robot's base frame is
//! {B_1} = Tz(d)·Rz(φ) in it ([`BaseJoints::pose`]). For a fixed base, {W} = {B_1} as
//! everywhere else in axode. The segments' part is the constant-curvature model of
//! [`end_disks_in_world`]; the Jacobian is written from the segments' own J_vψ and J_ωψ
//! (eqs 7–12 with σ = 0), not by differences, and tested against differences of the pose.

use nalgebra::DMatrix;

use super::{end_disk_in_base, ConstrainedSegment};
use crate::math::{Iso3, Vec3};
use crate::robot::Robot;
use crate::sample::{BaseJoints, Psi};

/// Number of base columns of the manipulator's Jacobian (d and φ), before the segments' pairs.
pub const BASE_COLUMNS: usize = 2;

/// Pose in {W} of a point fixed to the last segment's end disk at `offset` (the tip sensor's
/// mount) for base joints `base` and segment configurations `psi`: eq (6),
/// T_tip^w = T_1b^w · ∏ T_ke^kb · offset.
pub fn tip_in_world(robot: &Robot, base: &BaseJoints, psi: &[Psi], offset: &Iso3) -> Iso3 {
    let mut pose = base.pose();
    for (seg, &p) in robot.segments.iter().zip(psi) {
        pose *= end_disk_in_base(seg, p);
    }
    pose * offset
}

/// The tip point's position Jacobian in {W}, 3 × (2 + 2n), columns [d, φ, θ_L1, δ1, …] (m per
/// m or per rad): ṗ_tip = J·ψ̇ (eq 7). Every column is there whether or not the robot has the
/// joint; a caller drops a joint by ignoring (zeroing) its column.
///
/// Segment k's columns are R_{B_k}^w·(J_vψ,k + (J_ωψ,k ψ̇)× a_{k+1}) where a_{k+1} is the tip
/// relative to the end disk {G_k}, expressed in {B_k}: bending segment k moves its end disk and
/// swings everything beyond it.
pub fn tip_position_jacobian(
    robot: &Robot,
    base: &BaseJoints,
    psi: &[Psi],
    offset: &Iso3,
) -> DMatrix<f64> {
    let n = robot.n_segments().min(psi.len());
    let mut j = DMatrix::zeros(3, BASE_COLUMNS + 2 * n);
    // The frames {B_k} in {W}, k = 1..n+1 ({B_{n+1}} = {G_n}).
    let mut frames = vec![base.pose()];
    for (seg, &p) in robot.segments.iter().zip(psi).take(n) {
        let last = *frames.last().expect("starts with the base");
        frames.push(last * end_disk_in_base(seg, p));
    }
    let tip = frames[n] * offset;
    let p_tip = tip.translation.vector;
    let z = Vec3::z();
    j.fixed_view_mut::<3, 1>(0, 0).copy_from(&z);
    let axis = z.cross(&(p_tip - base.pose().translation.vector));
    j.fixed_view_mut::<3, 1>(0, 1).copy_from(&axis);
    for k in 0..n {
        let seg = &robot.segments[k];
        let model = ConstrainedSegment::free(seg.length_m)
            .expect("a validated segment has a positive length");
        let r_b = frames[k].rotation.to_rotation_matrix().into_inner();
        // The tip relative to {G_k}'s origin, in {B_k}.
        let g_origin = frames[k + 1].translation.vector;
        let lever = r_b.transpose() * (p_tip - g_origin);
        let jv = model.jacobian_v(psi[k]);
        let jw = model.jacobian_omega(psi[k]);
        for c in 0..2 {
            let col: Vec3 = jv.column(c).into_owned() + jw.column(c).cross(&lever);
            j.fixed_view_mut::<3, 1>(0, BASE_COLUMNS + 2 * k + c)
                .copy_from(&(r_b * col));
        }
    }
    j
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::THETA_0;

    fn robot(name: &str) -> Robot {
        Robot::load(format!("scenes/robots/{name}.toml").as_ref()).expect("shipped robot")
    }

    fn configurations() -> Vec<(BaseJoints, Vec<Psi>)> {
        let b = |d_mm: f64, phi_deg: f64| BaseJoints {
            insertion_m: d_mm * 1e-3,
            roll_rad: phi_deg.to_radians(),
        };
        vec![
            (b(0.0, 0.0), Psi::from_deg_pairs(&[60.0, 20.0, 50.0, -70.0])),
            (
                b(12.0, 35.0),
                Psi::from_deg_pairs(&[45.0, 170.0, 80.0, 10.0]),
            ),
            (
                b(3.0, -120.0),
                Psi::from_deg_pairs(&[89.0, 0.0, 30.0, 45.0]),
            ),
            // Near straight: the stable quotients' series branch.
            (
                b(30.0, 10.0),
                Psi::from_deg_pairs(&[90.0 - 1e-7, 5.0, 90.0, 0.0]),
            ),
        ]
    }

    /// Central differences of [`tip_in_world`] agree with the analytic Jacobian, with a sensor
    /// offset off the axis so the rotation columns matter.
    #[test]
    fn the_jacobian_is_the_derivative_of_the_tip_position() {
        let robot = robot("desectbot");
        let offset = Iso3::translation(1e-3, -2e-3, 4e-3);
        for (base, psi) in configurations() {
            let j = tip_position_jacobian(&robot, &base, &psi, &offset);
            let h = 1e-6;
            for c in 0..j.ncols() {
                let bumped = |s: f64| {
                    let (mut b, mut p) = (base, psi.clone());
                    match c {
                        0 => b.insertion_m += s,
                        1 => b.roll_rad += s,
                        _ => {
                            let q = &mut p[(c - BASE_COLUMNS) / 2];
                            if (c - BASE_COLUMNS) % 2 == 0 {
                                q.theta_l += s;
                            } else {
                                q.delta += s;
                            }
                        }
                    }
                    tip_in_world(&robot, &b, &p, &offset).translation.vector
                };
                let fd = (bumped(h) - bumped(-h)) / (2.0 * h);
                let an: Vec3 = j.fixed_view::<3, 1>(0, c).into_owned();
                assert!(
                    (fd - an).norm() < 1e-8,
                    "column {c} at {base:?} {psi:?}: {fd:?} against {an:?}"
                );
            }
        }
    }

    /// Insertion lifts the tip along z and roll turns it about z: T_1b^w = Tz(d)·Rz(φ), and a
    /// fixed base gives the segments' own world poses ({W} = {B_1}).
    #[test]
    fn the_base_joints_move_the_whole_arm_rigidly() {
        let robot = robot("desectbot");
        let psi = Psi::from_deg_pairs(&[50.0, 30.0, 70.0, -40.0]);
        let id = Iso3::identity();
        let at_rest = tip_in_world(&robot, &BaseJoints::default(), &psi, &id);
        let ends = super::super::end_disks_in_world(&robot, &psi);
        assert!((at_rest.translation.vector - ends[1].translation.vector).norm() < 1e-15);
        let moved = tip_in_world(
            &robot,
            &BaseJoints {
                insertion_m: 0.02,
                roll_rad: std::f64::consts::FRAC_PI_2,
            },
            &psi,
            &id,
        );
        let p0 = at_rest.translation.vector;
        let want = Vec3::new(-p0.y, p0.x, p0.z + 0.02);
        assert!((moved.translation.vector - want).norm() < 1e-15);
        // Straight: the tip on the axis, at the arm's length above the insertion.
        let straight = vec![
            Psi {
                theta_l: THETA_0,
                delta: 0.0
            };
            2
        ];
        let base = BaseJoints {
            insertion_m: 0.01,
            roll_rad: 1.0,
        };
        let tip = tip_in_world(&robot, &base, &straight, &id);
        assert!((tip.translation.vector - Vec3::new(0.0, 0.0, 0.046)).norm() < 1e-15);
    }
}
