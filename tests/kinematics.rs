//! Eqs (1)–(12) against independent routes: finite differences of the forward kinematics, the
//! closed-form circle of docs/design.md, continuity at the contact, and the limits σ = 0 and σ = L.

use axode::kinematics::ConstrainedSegment;
use axode::math::{rot_y, rot_z, so3_log, Mat3, Vec3, THETA_0};
use axode::sample::{Psi, PsiDot};
use axode::screw::{isa, isa_point_least_squares, Twist};
use proptest::prelude::*;

const L: f64 = 0.05;

/// Central differences of eqs (4)–(5) along ψ̇: (v, ω) with ω from log(R₊R₋ᵀ).
fn fd_twist(seg: &ConstrainedSegment, psi: Psi, psi_dot: PsiDot) -> Twist {
    let h = 1e-6;
    let at = |s: f64| {
        seg.end_disk(Psi {
            theta_l: psi.theta_l + s * psi_dot.theta_l_dot,
            delta: psi.delta + s * psi_dot.delta_dot,
        })
    };
    let (p, m) = (at(h), at(-h));
    Twist {
        v: (p.p_g_in_b - m.p_g_in_b) / (2.0 * h),
        omega: so3_log(&(p.r_g_in_b * m.r_g_in_b.transpose())) / (2.0 * h),
    }
}

/// Bending angles: a spread that includes exactly straight and within 1e-9..1e-3 rad of it.
fn bend() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        (-9.0f64..-3.0).prop_map(|e| 10f64.powf(e)),
        (-9.0f64..-3.0).prop_map(|e| -(10f64.powf(e))),
        -1.2f64..1.2,
    ]
}

fn psi_near(bend: f64, delta: f64) -> Psi {
    Psi {
        theta_l: THETA_0 - bend,
        delta,
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn jacobians_equal_finite_differences(
        bend_c in bend(), bend_rel in bend(), delta_c in -3.2f64..3.2, delta in -3.2f64..3.2,
        sigma_frac in prop_oneof![Just(0.0), Just(1.0), 0.0f64..1.0],
        rate_t in -1.0f64..1.0, rate_d in -1.0f64..1.0,
    ) {
        let psi_c = psi_near(bend_c, delta_c);
        let seg = ConstrainedSegment::new(L, sigma_frac * L, psi_c).unwrap();
        // ψ after contact: θ_σ − θ_L ranges over the `bend` spread too (Θ near 0 included).
        let theta_sigma = seg.contact().theta_sigma;
        let psi = Psi { theta_l: theta_sigma - bend_rel, delta };
        let psi_dot = PsiDot { theta_l_dot: rate_t, delta_dot: rate_d };
        let model = seg.twist(psi, psi_dot);
        let fd = fd_twist(&seg, psi, psi_dot);
        prop_assert!((model.v - fd.v).norm() < 1e-9, "v {} vs {}", model.v, fd.v);
        prop_assert!((model.omega - fd.omega).norm() < 1e-8, "ω {} vs {}", model.omega, fd.omega);
    }

    #[test]
    fn sigma_zero_is_the_closed_form_circle(bend in 1e-3f64..1.5, delta in -3.2f64..3.2,
                                            bend_c in -1.0f64..1.0, delta_c in -3.0f64..3.0) {
        let psi = psi_near(bend, delta);
        // σ = 0: the configuration at contact must not matter.
        let seg = ConstrainedSegment::new(L, 0.0, psi_near(bend_c, delta_c)).unwrap();
        let got = seg.end_disk(psi);
        let th = THETA_0 - psi.theta_l;
        let p = rot_z(-delta) * (L / th) * Vec3::new(1.0 - th.cos(), 0.0, th.sin());
        let r = rot_z(-delta) * rot_y(th) * rot_z(delta);
        // The reference's own 1 − cos Θ loses ~ε/Θ² relatively: allow its rounding, (L/Θ)·4ε.
        prop_assert!((got.p_g_in_b - p).norm() < 1e-15 + L / th * 4.0 * f64::EPSILON);
        prop_assert!((got.r_g_in_b - r).norm() < 1e-14);
        let free = ConstrainedSegment::free(L).unwrap().end_disk(psi);
        prop_assert!((got.p_g_in_b - free.p_g_in_b).norm() < 1e-15);
        prop_assert!((got.r_g_in_b - free.r_g_in_b).norm() < 1e-14);
    }

    #[test]
    fn constrained_model_is_continuous_at_the_contact(bend_c in bend(), delta_c in -3.2f64..3.2,
                                                      sigma_frac in 0.0f64..=1.0) {
        let psi_c = psi_near(bend_c, delta_c);
        let seg = ConstrainedSegment::new(L, sigma_frac * L, psi_c).unwrap();
        let free = ConstrainedSegment::free(L).unwrap().end_disk(psi_c);
        let at_contact = seg.end_disk(psi_c);
        prop_assert!((free.p_g_in_b - at_contact.p_g_in_b).norm() < 1e-15);
        prop_assert!((free.r_g_in_b - at_contact.r_g_in_b).norm() < 1e-14);
        // The contact frame is the end disk of a free segment of length σ at the same curvature.
        if sigma_frac > 0.0 {
            let sigma = sigma_frac * L;
            let short = ConstrainedSegment::free(sigma).unwrap().end_disk(Psi {
                theta_l: THETA_0 - bend_c * sigma_frac,
                delta: delta_c,
            });
            prop_assert!((short.p_g_in_b - seg.contact().p_c_in_b).norm() < 1e-15);
            prop_assert!((short.r_g_in_b - seg.contact().r_c_in_b).norm() < 1e-14);
        }
    }

    #[test]
    fn isa_closed_form_equals_least_squares_and_lies_on_the_motion(
        bend_c in bend(), bend_rel in 1e-4f64..1.2, delta in -3.2f64..3.2,
        sigma_frac in 0.0f64..=1.0, rate_t in -1.0f64..1.0, rate_d in -1.0f64..1.0,
    ) {
        prop_assume!(rate_t.abs() + rate_d.abs() > 1e-3);
        let seg = ConstrainedSegment::new(L, sigma_frac * L, psi_near(bend_c, 0.4)).unwrap();
        let psi = Psi { theta_l: seg.contact().theta_sigma - bend_rel, delta };
        let tw = seg.twist(psi, PsiDot { theta_l_dot: rate_t, delta_dot: rate_d });
        let p = seg.end_disk(psi).p_g_in_b;
        let axis = isa(&p, &tw).unwrap();
        let ls = isa_point_least_squares(&p, &tw).unwrap();
        prop_assert!((axis.point - ls).norm() < 1e-12, "{} vs {}", axis.point, ls);
        // r is the closest point to the origin: r ⊥ ω.
        prop_assert!(axis.point.dot(&axis.direction).abs() < 1e-12);
        // Any point on the axis moves parallel to ω, at speed λ‖ω‖.
        for s in [-0.03, 0.0, 0.02] {
            let q = axis.point + s * axis.direction;
            let v_q = tw.v + tw.omega.cross(&(q - p));
            prop_assert!(v_q.cross(&axis.direction).norm() < 1e-12 * (1.0 + v_q.norm()));
            prop_assert!((v_q.dot(&axis.direction) - axis.pitch * tw.omega.norm()).abs() < 1e-12);
        }
    }
}

#[test]
fn straight_configuration_is_finite_and_exact() {
    let seg = ConstrainedSegment::free(L).unwrap();
    let straight = Psi {
        theta_l: THETA_0,
        delta: 0.7,
    };
    let pose = seg.end_disk(straight);
    assert_eq!(pose.p_g_in_b, Vec3::new(0.0, 0.0, L));
    assert!((pose.r_g_in_b - Mat3::identity()).norm() < 1e-15);
    // L'Hôpital limits of eqs 8–10: ν1 = L/2 · (−1)·(−1)… checked as the Jacobian's θ_L column:
    // a small bend from straight moves the tip by L/2 per rad in the bending direction.
    let jv = seg.jacobian_v(straight);
    let dir = rot_z(-0.7) * Vec3::x();
    assert!((jv.column(0) - (-L / 2.0) * dir).norm() < 1e-15);
    assert!(jv.column(1).norm() < 1e-15);
}

#[test]
fn fully_constrained_end_disk_pivots_about_the_contact() {
    // σ = L: the end disk is pinned (v = 0) but eq (12) still turns it, so its ISA passes
    // through the contact point, the paper's d_N column.
    let psi_c = psi_near(0.5, 0.2);
    let seg = ConstrainedSegment::new(L, L, psi_c).unwrap();
    let psi = psi_near(0.6, 0.25);
    let tw = seg.twist(
        psi,
        PsiDot {
            theta_l_dot: -0.3,
            delta_dot: 0.1,
        },
    );
    assert!(tw.v.norm() < 1e-18);
    let p = seg.end_disk(psi).p_g_in_b;
    assert!((p - seg.contact().p_c_in_b).norm() < 1e-18);
    let axis = isa(&p, &tw).unwrap();
    assert!((p - axis.point).cross(&axis.direction).norm() < 1e-15);
}

#[test]
fn bad_lengths_and_sigmas_are_errors() {
    let psi = psi_near(0.1, 0.0);
    assert!(ConstrainedSegment::new(0.0, 0.0, psi).is_err());
    assert!(ConstrainedSegment::new(f64::NAN, 0.0, psi).is_err());
    assert!(ConstrainedSegment::new(L, -1e-9, psi).is_err());
    assert!(ConstrainedSegment::new(L, L * 1.0001, psi).is_err());
    assert!(ConstrainedSegment::new(L, f64::NAN, psi).is_err());
}

#[test]
fn isa_is_none_without_rotation() {
    let tw = Twist {
        v: Vec3::new(0.1, 0.0, 0.0),
        omega: Vec3::zeros(),
    };
    assert!(isa(&Vec3::zeros(), &tw).is_none());
    assert!(isa_point_least_squares(&Vec3::zeros(), &tw).is_none());
}
