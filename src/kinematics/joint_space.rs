//! Joint-space kinematics (eqs 13–16): actuator displacements q_{k,i} = L_{k,i} − L_k of the
//! backbones or tendons, their Jacobian, and the coupling matrix G for offset routing.

use crate::math::THETA_0;
use crate::robot::{Actuation, Robot, Routing};
use crate::sample::Psi;
use nalgebra::{DMatrix, DVector};

/// Eq (13) for one segment: q_i = r(θ_L − θ0)·cos(δ + φ_i), φ_i = phase + i·2π/m.
pub fn q_segment(psi: Psi, pitch_radius_m: f64, phase_rad: f64, count: usize) -> DVector<f64> {
    DVector::from_iterator(
        count,
        (0..count).map(|i| {
            pitch_radius_m
                * (psi.theta_l - THETA_0)
                * (psi.delta + Actuation::spaced_angle_rad(phase_rad, count, i)).cos()
        }),
    )
}

/// Eq (14): J_qψ_k, the m × 2 Jacobian of eq (13) with respect to (θ_L, δ).
pub fn jacobian_q_psi_segment(
    psi: Psi,
    pitch_radius_m: f64,
    phase_rad: f64,
    count: usize,
) -> DMatrix<f64> {
    DMatrix::from_fn(count, 2, |i, col| {
        let angle = psi.delta + Actuation::spaced_angle_rad(phase_rad, count, i);
        match col {
            0 => pitch_radius_m * angle.cos(),
            _ => -pitch_radius_m * (psi.theta_l - THETA_0) * angle.sin(),
        }
    })
}

/// The coupling matrix G of eq (16), mapping the segments' own displacements (eq 13, stacked
/// segment by segment) to the displacements each actuator must make.
///
/// Central routing gives G = I. An actuator of an offset-routed segment k also runs through every
/// proximal segment p at its own radius r_a and angle φ_a, where its length changes by
/// r_a(θ_Lp − θ0)cos(δ_p + φ_a). For m_p ≥ 3 evenly spaced actuators in p this equals
/// Σ_j (2/m_p)(r_a/r_p)cos(φ_pj − φ_a)·q_pj, because Σ_j cos(δ+φ_pj)cos(φ_pj−φ_a) = (m_p/2)cos(δ+φ_a):
/// the row's entries in p's block.
pub fn coupling_matrix(robot: &Robot) -> DMatrix<f64> {
    let offsets: Vec<usize> = robot
        .segments
        .iter()
        .scan(0, |acc, s| {
            let start = *acc;
            *acc += s.actuation.count;
            Some(start)
        })
        .collect();
    let total: usize = robot.segments.iter().map(|s| s.actuation.count).sum();
    let mut g = DMatrix::identity(total, total);
    for (k, seg) in robot.segments.iter().enumerate() {
        if seg.actuation.routing != Routing::Offset {
            continue;
        }
        let a_act = &seg.actuation;
        for a in 0..a_act.count {
            let phi_a = a_act.angle_rad(a);
            for (p, prox) in robot.segments[..k].iter().enumerate() {
                let p_act = &prox.actuation;
                for j in 0..p_act.count {
                    let phi_pj = p_act.angle_rad(j);
                    g[(offsets[k] + a, offsets[p] + j)] = 2.0 / p_act.count as f64
                        * (a_act.pitch_radius_m / p_act.pitch_radius_m)
                        * (phi_pj - phi_a).cos();
                }
            }
        }
    }
    g
}

/// Eqs (15)–(16): J_qψ = G·blockdiag(J_qψ_1, …, J_qψ_n), so that q̇ = J_qψ ψ̇.
pub fn jacobian_q_psi(robot: &Robot, psi: &[Psi]) -> DMatrix<f64> {
    let total: usize = robot.segments.iter().map(|s| s.actuation.count).sum();
    let mut block = DMatrix::zeros(total, 2 * robot.segments.len());
    let mut row = 0;
    for (k, (seg, &psi_k)) in robot.segments.iter().zip(psi).enumerate() {
        let a = &seg.actuation;
        let jk = jacobian_q_psi_segment(psi_k, a.pitch_radius_m, a.phase_rad, a.count);
        block.view_mut((row, 2 * k), (a.count, 2)).copy_from(&jk);
        row += a.count;
    }
    coupling_matrix(robot) * block
}
