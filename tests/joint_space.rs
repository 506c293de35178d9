//! Eqs (13)–(16) against finite differences, symmetry, and a direct sum of path lengths.

use axode::kinematics::{coupling_matrix, jacobian_q_psi, jacobian_q_psi_segment, q_segment};
use axode::math::THETA_0;
use axode::robot::{Robot, Routing};
use axode::sample::Psi;
use nalgebra::DVector;
use proptest::prelude::*;

fn robot(name: &str) -> Robot {
    let path = format!("{}/scenes/robots/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Robot::load(path.as_ref()).unwrap()
}

/// Stacked local displacements (eq 13) of every segment.
fn q_local(robot: &Robot, psi: &[Psi]) -> DVector<f64> {
    let parts: Vec<f64> = robot
        .segments
        .iter()
        .zip(psi)
        .flat_map(|(s, &p)| {
            let a = &s.actuation;
            q_segment(p, a.pitch_radius_m, a.phase_rad, a.count)
                .iter()
                .copied()
                .collect::<Vec<_>>()
        })
        .collect();
    DVector::from_vec(parts)
}

proptest! {
    #[test]
    fn segment_jacobian_equals_finite_differences(bend in -1.5f64..1.5, delta in -3.2f64..3.2,
                                                  phase in -1.0f64..1.0, count in 3usize..7) {
        let psi = Psi { theta_l: THETA_0 - bend, delta };
        let r = 0.003;
        let j = jacobian_q_psi_segment(psi, r, phase, count);
        let h = 1e-6;
        for (col, dpsi) in [(0, Psi { theta_l: h, delta: 0.0 }), (1, Psi { theta_l: 0.0, delta: h })] {
            let plus = q_segment(Psi { theta_l: psi.theta_l + dpsi.theta_l, delta: psi.delta + dpsi.delta }, r, phase, count);
            let minus = q_segment(Psi { theta_l: psi.theta_l - dpsi.theta_l, delta: psi.delta - dpsi.delta }, r, phase, count);
            let fd = (plus - minus) / (2.0 * h);
            prop_assert!((j.column(col) - fd).norm() < 1e-10);
        }
        // Evenly spaced backbones: the pushes and pulls cancel (the primary keeps its length).
        prop_assert!(q_segment(psi, r, phase, count).sum().abs() < 1e-15);
    }

    #[test]
    fn offset_coupling_equals_the_direct_path_sum(b1 in -1.0f64..1.0, d1 in -3.2f64..3.2,
                                                  b2 in -1.0f64..1.0, d2 in -3.2f64..3.2) {
        let robot = robot("desectbot");
        assert_eq!(robot.segments[1].actuation.routing, Routing::Offset);
        let psi = [Psi { theta_l: THETA_0 - b1, delta: d1 }, Psi { theta_l: THETA_0 - b2, delta: d2 }];
        let q = coupling_matrix(&robot) * q_local(&robot, &psi);
        let (s1, s2) = (&robot.segments[0].actuation, &robot.segments[1].actuation);
        let ang = |a: &axode::robot::Actuation, i: usize| {
            a.phase_rad + i as f64 * std::f64::consts::TAU / a.count as f64
        };
        for i in 0..s1.count {
            let own = s1.pitch_radius_m * (psi[0].theta_l - THETA_0) * (psi[0].delta + ang(s1, i)).cos();
            prop_assert!((q[i] - own).abs() < 1e-15);
        }
        for i in 0..s2.count {
            // A distal tendon changes length in both segments it runs through.
            let own = s2.pitch_radius_m * (psi[1].theta_l - THETA_0) * (psi[1].delta + ang(s2, i)).cos();
            let through = s2.pitch_radius_m * (psi[0].theta_l - THETA_0) * (psi[0].delta + ang(s2, i)).cos();
            prop_assert!((q[s1.count + i] - own - through).abs() < 1e-15);
        }
    }

    #[test]
    fn robot_jacobian_equals_finite_differences(b in prop::array::uniform3(-1.0f64..1.0),
                                                d in prop::array::uniform3(-3.2f64..3.2)) {
        for name in ["bajo2012", "desectbot"] {
            let robot = robot(name);
            let n = robot.n_segments();
            let psi: Vec<Psi> = (0..n).map(|i| Psi { theta_l: THETA_0 - b[i], delta: d[i] }).collect();
            let g = coupling_matrix(&robot);
            let j = jacobian_q_psi(&robot, &psi);
            let h = 1e-6;
            for col in 0..2 * n {
                let shift = |s: f64| {
                    let mut p = psi.clone();
                    if col % 2 == 0 { p[col / 2].theta_l += s } else { p[col / 2].delta += s }
                    &g * q_local(&robot, &p)
                };
                let fd = (shift(h) - shift(-h)) / (2.0 * h);
                prop_assert!((j.column(col) - fd).norm() < 1e-10, "{name} column {col}");
            }
        }
    }
}

#[test]
fn central_routing_is_decoupled() {
    let robot = robot("bajo2012");
    let g = coupling_matrix(&robot);
    assert_eq!(g, nalgebra::DMatrix::identity(9, 9));
}
