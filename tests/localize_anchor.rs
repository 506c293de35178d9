//! Algorithm 2 with the contact frame held in the robot's base frame ({B_1}) instead of the
//! segment's own ({B_k}), checked against an independent route: the end disk's pose composed
//! from a moving base and a world-fixed contact, differentiated numerically.
use axode::kinematics::ConstrainedSegment;
use axode::localize::{localize_anchored, Aggregate, BaseMotion, ContactAnchor, WindowSample};
use axode::math::{iso3, Iso3, Vec3};
use axode::sample::{Psi, PsiDot};
use axode::screw::{isa, twist_between};
use nalgebra::{Translation3, UnitQuaternion};

const L: f64 = 0.05;
const N: usize = 7;

fn psi_at(t: f64) -> (Psi, PsiDot) {
    let (a, b) = (0.25, -0.4); // rad/s: θ_L falls (the segment bends), δ turns
    (
        Psi {
            theta_l: 1.2 + a * t,
            delta: 0.3 + b * t,
        },
        PsiDot {
            theta_l_dot: a,
            delta_dot: b,
        },
    )
}

/// The base of segment 2 in {B_1}: it turns at 0.15 rad/s about a tilted axis and drifts, as
/// when segment 1 keeps following its command.
fn base_at(t: f64, moving: bool) -> Iso3 {
    let s = if moving { t } else { 0.0 };
    let axis = nalgebra::Unit::new_normalize(Vec3::new(0.3, 1.0, 0.2));
    Iso3::from_parts(
        Translation3::new(0.01 + 0.004 * s, -0.003 * s, 0.05 + 0.002 * s),
        UnitQuaternion::from_axis_angle(&axis, 0.3 + 0.15 * s),
    )
}

/// The window a segment pinned at disk `disk` from t = 0 produces, its base moving or not.
fn window(disk: usize, moving: bool) -> (Psi, Vec<WindowSample>) {
    let psi_c = psi_at(0.0).0;
    let truth = ConstrainedSegment::new(L, disk as f64 * L / N as f64, psi_c).unwrap();
    // The end disk in {B_1}: the contact frame stays where it was at t = 0.
    let end_in_b1 = |t: f64| {
        let g = truth.end_disk(psi_at(t).0);
        base_at(0.0, moving) * iso3(&g.p_g_in_b, &g.r_g_in_b)
    };
    let h = 1e-5;
    let samples = (0..40)
        .map(|i| {
            let t = i as f64 * 0.0125;
            let rel = |t: f64| base_at(t, moving).inverse() * end_in_b1(t);
            let sensed = isa(
                &rel(t).translation.vector,
                &twist_between(&rel(t - h / 2.0), &rel(t + h / 2.0), h),
            )
            .unwrap();
            let (psi, psi_dot) = psi_at(t);
            WindowSample {
                psi,
                psi_dot,
                sensed_isa_point: sensed.point,
                base: Some(BaseMotion {
                    pose_in_b1: base_at(t, moving),
                    twist_in_b1: twist_between(
                        &base_at(t - h / 2.0, moving),
                        &base_at(t + h / 2.0, moving),
                        h,
                    ),
                }),
            }
        })
        .collect();
    (psi_c, samples)
}

#[test]
fn a_world_fixed_contact_under_a_moving_base_is_found_exactly_with_the_world_anchor() {
    for disk in [2, 4, 6] {
        let (psi_c, w) = window(disk, true);
        let world = localize_anchored(L, N, psi_c, &w, Aggregate::Mean, ContactAnchor::World)
            .unwrap()
            .unwrap();
        assert_eq!(world.disk, disk);
        let best = world.candidates[disk].mean_smd_m.unwrap();
        assert!(best < 1e-5, "disk {disk}: SMD {best} m at the true disk");
        // The paper's candidates (contact fixed in the moving base) miss it.
        let base = localize_anchored(L, N, psi_c, &w, Aggregate::Mean, ContactAnchor::Base)
            .unwrap()
            .unwrap();
        assert!(
            base.candidates[disk].mean_smd_m.unwrap() > 1e-3,
            "disk {disk}: the base anchor should not fit a world-fixed contact"
        );
    }
}

#[test]
fn with_a_base_that_does_not_move_both_anchors_score_alike() {
    let (psi_c, w) = window(4, false);
    let world = localize_anchored(L, N, psi_c, &w, Aggregate::Mean, ContactAnchor::World)
        .unwrap()
        .unwrap();
    let base = localize_anchored(L, N, psi_c, &w, Aggregate::Mean, ContactAnchor::Base)
        .unwrap()
        .unwrap();
    assert_eq!(world.disk, 4);
    assert_eq!(base.disk, 4);
    for (a, b) in world.candidates.iter().zip(&base.candidates) {
        let (a, b) = (a.mean_smd_m.unwrap(), b.mean_smd_m.unwrap());
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
    }
}

#[test]
fn without_base_motion_the_world_anchor_is_the_papers_algorithm() {
    let (psi_c, mut w) = window(4, true);
    for s in &mut w {
        s.base = None; // segment 1: its base is {B_1}
    }
    let world = localize_anchored(L, N, psi_c, &w, Aggregate::Mean, ContactAnchor::World)
        .unwrap()
        .unwrap();
    let base = axode::localize::localize(L, N, psi_c, &w, Aggregate::Mean)
        .unwrap()
        .unwrap();
    assert_eq!(world, base);
}
