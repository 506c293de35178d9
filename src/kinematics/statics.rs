//! Statics of the robot by virtual work: the elastic energy of the constant-curvature model, the
//! generalized force the actuation lines' tensions put on ψ, the residual between the two that
//! an external contact must supply (Kastner et al.'s eq 5, quasi-static), and the force at a
//! segment's end disk that explains a residual (their eqs 6–8).
//!
//! Signs: a tension τ_a > 0 pulls line a, whose length changes by dq_a = (J_qψ dψ)_a (eq 13);
//! the lines do work −τᵀ dq on the robot, so their generalized force is −J_qψᵀ τ. Each segment
//! stores U_k = EI_k (θ0 − θ_Lk)² / (2 L_k). In equilibrium with an external generalized force
//! Q_C: −J_qψᵀ τ + Q_C − ∇U = 0, so Q_C = ∇U + J_qψᵀ τ.

use super::{disk_in_world, jacobian_q_psi, ConstrainedSegment, KinematicsError};
use crate::math::{Vec3, THETA_0};
use crate::robot::Robot;
use crate::sample::Psi;
use nalgebra::{DVector, Matrix2, Vector2};

/// ∂U/∂ψ of the whole robot (2 entries per segment: θ_L, δ), N·m/rad, with segment k's
/// bending stiffness multiplied by `stiffness_scale[k − 1]` (1 where the slice is short).
pub fn elastic_gradient(robot: &Robot, psi: &[Psi], stiffness_scale: &[f64]) -> DVector<f64> {
    let mut g = DVector::zeros(2 * robot.n_segments());
    for (k, (seg, p)) in robot.segments.iter().zip(psi).enumerate() {
        let scale = stiffness_scale.get(k).copied().unwrap_or(1.0);
        let ei_over_l = scale * seg.bending_stiffness_n_m2 / seg.length_m;
        g[2 * k] = -ei_over_l * (THETA_0 - p.theta_l);
    }
    g
}

/// The generalized force the contact must supply for the robot to hold ψ under the lines'
/// tensions `tension_n` (in `jacobian_q_psi`'s row order), quasi-statically: ∇U + J_qψᵀ τ,
/// 2 entries per segment, N·m/rad. Zero in free equilibrium.
pub fn contact_residual(
    robot: &Robot,
    psi: &[Psi],
    tension_n: &[f64],
    stiffness_scale: &[f64],
) -> DVector<f64> {
    elastic_gradient(robot, psi, stiffness_scale) + line_generalized_force(robot, psi, tension_n)
}

/// The lines' share of [`contact_residual`]: their tensions' virtual work J_qψᵀ τ at ψ, N·m/rad.
pub fn line_generalized_force(robot: &Robot, psi: &[Psi], tension_n: &[f64]) -> DVector<f64> {
    let j = jacobian_q_psi(robot, psi);
    let tau = DVector::from_iterator(j.nrows(), (0..j.nrows()).map(|a| tension_n[a]));
    j.transpose() * tau
}

/// The force on segment k's end disk (in its base frame {B}, N) that explains the segment's own
/// residual `q_c` (θ_L, δ entries): the least-norm F with J_vψᵀ F = q_c (eq 8 with the
/// pseudoinverse, since a point force has three components and the segment two degrees of
/// freedom). `damping_m` regularises the straight pose, where ∂p/∂δ vanishes.
///
/// # Errors
/// [`KinematicsError::BadLength`] for a non-positive length.
pub fn end_force_in_base(
    length_m: f64,
    psi: Psi,
    q_c: Vector2<f64>,
    damping_m: f64,
) -> Result<Vec3, KinematicsError> {
    let j = ConstrainedSegment::free(length_m)?.jacobian_v(psi);
    let gram = j.transpose() * j + Matrix2::identity() * damping_m * damping_m;
    let y = gram.try_inverse().unwrap_or_else(Matrix2::zeros) * q_c;
    Ok(j * y)
}

/// ∂p/∂ψ of disk `disk` of segment `segment` in {W} = {B_1} (3 × 2n, columns θ_L1, δ1, …; zero
/// for the segments distal to it), by central differences of [`disk_in_world`].
pub fn disk_position_jacobian(
    robot: &Robot,
    psi: &[Psi],
    segment: usize,
    disk: usize,
) -> nalgebra::DMatrix<f64> {
    const H: f64 = 1e-6;
    let n = robot.n_segments();
    let mut j = nalgebra::DMatrix::zeros(3, 2 * n);
    for col in 0..2 * segment.min(n) {
        let at = |d: f64| {
            disk_in_world(robot, &bumped(psi, col, d), segment, disk)
                .translation
                .vector
        };
        j.set_column(col, &((at(H) - at(-H)) / (2.0 * H)));
    }
    j
}

/// ψ with entry `i` (θ_L1, δ1, θ_L2, …) moved by `d`.
pub(crate) fn bumped(psi: &[Psi], i: usize, d: f64) -> Vec<Psi> {
    let mut p = psi.to_vec();
    if i % 2 == 0 {
        p[i / 2].theta_l += d;
    } else {
        p[i / 2].delta += d;
    }
    p
}

/// The point force at disk `disk` of segment `segment` (in {W}, N) whose virtual work best
/// explains the whole robot's residual `q_c` (2n entries): the least-squares F of Jᵀ F = q_c
/// (J from [`disk_position_jacobian`]), and the squared norm of what it leaves unexplained,
/// (N·m/rad)². A contact on segment k loads the ψ of k and of every proximal segment through
/// the same F, so the hypothesis that leaves the least unexplained is where the contact is.
pub fn point_force_fit(
    robot: &Robot,
    psi: &[Psi],
    q_c: &DVector<f64>,
    segment: usize,
    disk: usize,
) -> (Vec3, f64) {
    point_force_fit_weighted(robot, psi, q_c, segment, disk, None)
}

/// [`point_force_fit`] with each entry of the residual weighed by `weights` (2n entries, the
/// inverse of each entry's noise: the fit and what it leaves unexplained are then in units of
/// that noise, a χ² under the hypothesis); `None` weighs them all 1.
pub fn point_force_fit_weighted(
    robot: &Robot,
    psi: &[Psi],
    q_c: &DVector<f64>,
    segment: usize,
    disk: usize,
    weights: Option<&DVector<f64>>,
) -> (Vec3, f64) {
    let mut a = disk_position_jacobian(robot, psi, segment, disk).transpose(); // 2n × 3
    let weighed;
    let q_c = match weights {
        None => q_c,
        Some(w) => {
            for (mut row, w_i) in a.row_iter_mut().zip(w.iter()) {
                row *= *w_i;
            }
            weighed = q_c.component_mul(w);
            &weighed
        }
    };
    let f = regularised_least_squares(&a, q_c);
    let unexplained = (q_c - &a * &f).norm_squared();
    (Vec3::new(f[0], f[1], f[2]), unexplained)
}

/// [`point_force_fit`] for a force normal to the backbone at the disk (in the plane of the
/// disk's x and y axes, [`disk_in_world`]): a rod or a wall pushes on a disk's rim, and its
/// friction along the backbone is small. Where the residual barely sees one direction of F (a
/// force next to a segment's base moves the distal entries little, and the proximal segments'
/// entries not at all along the line from their base), the free fit amplifies the noise there;
/// the normal fit drops the axial direction, which is near that one. F in {W}, N.
pub fn normal_force_fit(
    robot: &Robot,
    psi: &[Psi],
    q_c: &DVector<f64>,
    segment: usize,
    disk: usize,
) -> Vec3 {
    let a = disk_position_jacobian(robot, psi, segment, disk).transpose(); // 2n × 3
    let r = disk_in_world(robot, psi, segment, disk).rotation;
    let (x, y) = (r * Vec3::x(), r * Vec3::y());
    let basis = nalgebra::DMatrix::from_columns(&[
        DVector::from_column_slice(x.as_slice()),
        DVector::from_column_slice(y.as_slice()),
    ]); // 3 × 2
    let c = regularised_least_squares(&(&a * &basis), q_c);
    x * c[0] + y * c[1]
}

/// The least-squares x of a x = b, Tikhonov-regularised at 1e-9 of the Gram matrix's scale: a
/// straight segment's ∂p/∂δ vanishes, leaving the normal equations singular (zeros if they
/// still are).
fn regularised_least_squares(a: &nalgebra::DMatrix<f64>, b: &DVector<f64>) -> DVector<f64> {
    let n = a.ncols();
    let gram = a.transpose() * a;
    let eps = 1e-9 * gram.trace().max(1e-30);
    (gram + nalgebra::DMatrix::identity(n, n) * eps)
        .try_inverse()
        .map_or_else(|| DVector::zeros(n), |g| g * a.transpose() * b)
}

/// How much better a point force at disk `disk` of segment `segment` explains the residual
/// `q_c` than no contact does, as a log Bayes factor: with q_c = Jᵀ F + e, e ~ N(0, σ_q² I)
/// (`sigma_q`, the free-motion model's error in every entry, N·m/rad) and F ~ N(0, σ_F² I)
/// (`sigma_f_n`, N), q_c is N(0, σ_q² I + σ_F² JᵀJ) under the contact and N(0, σ_q² I)
/// without. With A = Jᵀ (2n × 3), s = σ_F²/σ_q² and M = I + s AᵀA (3 × 3; Woodbury and
/// Sylvester): ln B = ½ (s/σ_q²) q_cᵀ A M⁻¹ Aᵀ q_c − ½ ln det M.
pub fn point_force_log_bayes_factor(
    robot: &Robot,
    psi: &[Psi],
    q_c: &DVector<f64>,
    segment: usize,
    disk: usize,
    sigma_q: f64,
    sigma_f_n: f64,
) -> f64 {
    let a = disk_position_jacobian(robot, psi, segment, disk).transpose();
    let s = (sigma_f_n / sigma_q).powi(2);
    let m = nalgebra::DMatrix::identity(3, 3) + a.transpose() * &a * s;
    let at_q = a.transpose() * q_c;
    // M ≥ I is symmetric positive definite.
    let Some(chol) = m.cholesky() else {
        return 0.0;
    };
    let log_det = 2.0 * chol.l().diagonal().iter().map(|d| d.ln()).sum::<f64>();
    0.5 * s / (sigma_q * sigma_q) * at_q.dot(&chol.solve(&at_q)) - 0.5 * log_det
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::end_disk_in_base;

    fn robot() -> Robot {
        Robot::load("scenes/robots/bajo2012.toml".as_ref()).expect("shipped robot")
    }

    fn energy(robot: &Robot, psi: &[Psi]) -> f64 {
        robot
            .segments
            .iter()
            .zip(psi)
            .map(|(s, p)| {
                0.5 * s.bending_stiffness_n_m2 / s.length_m * (THETA_0 - p.theta_l).powi(2)
            })
            .sum()
    }

    fn psi() -> Vec<Psi> {
        vec![
            Psi {
                theta_l: 1.1,
                delta: 0.4,
            },
            Psi {
                theta_l: 0.9,
                delta: -1.2,
            },
            Psi {
                theta_l: 1.3,
                delta: 2.0,
            },
        ]
    }

    /// A force normal to the backbone at a disk is recovered whole from its virtual work, the
    /// same as the free fit where every direction is seen; an axial part is left out (what the
    /// fit returns is normal, and explains the rest).
    #[test]
    fn a_normal_force_is_recovered_from_its_virtual_work() {
        let robot = robot();
        let psi = psi();
        for (segment, disk) in [(3, 4), (2, 1), (1, 5)] {
            let r = disk_in_world(&robot, &psi, segment, disk).rotation;
            // The disk's z axis is the backbone's tangent (its neighbours' chord, on an arc).
            let p = |j: usize| disk_in_world(&robot, &psi, segment, j).translation.vector;
            let chord = (p(disk + 1) - p(disk - 1)).normalize();
            assert!((r * Vec3::z()).dot(&chord) > 1.0 - 1e-9, "{segment}/{disk}");
            let f_true = r * Vec3::new(0.2, -0.15, 0.0);
            let j = disk_position_jacobian(&robot, &psi, segment, disk);
            let q_c = j.transpose() * DVector::from_column_slice(f_true.as_slice());
            let f = normal_force_fit(&robot, &psi, &q_c, segment, disk);
            assert!(
                (f - f_true).norm() < 1e-6 * f_true.norm(),
                "{segment}/{disk}: {f}"
            );
            if segment == 3 {
                let (free, _) = point_force_fit(&robot, &psi, &q_c, segment, disk);
                assert!((free - f_true).norm() < 1e-6 * f_true.norm(), "{free}");
            }
            let axial = r * Vec3::new(0.0, 0.0, 0.1);
            let q_axial = j.transpose() * DVector::from_column_slice((f_true + axial).as_slice());
            let f = normal_force_fit(&robot, &psi, &q_axial, segment, disk);
            assert!((r.inverse() * f).z.abs() < 1e-12, "{f}");
        }
    }

    #[test]
    fn the_gradient_is_the_energy_s_by_finite_differences() {
        let robot = robot();
        let psi = psi();
        let g = elastic_gradient(&robot, &psi, &[]);
        let h = 1e-6;
        for i in 0..2 * robot.n_segments() {
            let bump = |d: f64| energy(&robot, &bumped(&psi, i, d));
            let fd = (bump(h) - bump(-h)) / (2.0 * h);
            assert!((g[i] - fd).abs() < 1e-9, "entry {i}: {} vs {fd}", g[i]);
        }
    }

    /// A robot whose stiffness is scaled (a method's model that is off) stores that much more
    /// energy: its gradient by finite differences of the energy, and the scale slice's.
    #[test]
    fn a_scaled_stiffness_scales_the_energy_s_gradient() {
        let scaled = robot().with_stiffness_scaled(0.7);
        let psi = psi();
        let g = elastic_gradient(&scaled, &psi, &[]);
        let by_slice = elastic_gradient(&robot(), &psi, &[0.7; 3]);
        let h = 1e-6;
        for i in 0..2 * scaled.n_segments() {
            let bump = |d: f64| energy(&scaled, &bumped(&psi, i, d));
            let fd = (bump(h) - bump(-h)) / (2.0 * h);
            assert!((g[i] - fd).abs() < 1e-9, "entry {i}: {} vs {fd}", g[i]);
            assert!((g[i] - by_slice[i]).abs() < 1e-15);
        }
        let file = elastic_gradient(&robot(), &psi, &[]);
        assert!((g[0] - 0.7 * file[0]).abs() < 1e-12 * file[0].abs());
    }

    #[test]
    fn the_tensions_that_hold_psi_leave_no_residual_and_a_torque_shows() {
        // The least-norm tensions with J_qψᵀ τ = −∇U hold ψ: the residual vanishes. Adding the
        // tensions of a pure generalized force Q (τ' with J_qψᵀ τ' = Q) gives the residual Q.
        let robot = robot();
        let psi = psi();
        let j = jacobian_q_psi(&robot, &psi);
        let jt = j.transpose();
        let pinv = jt.clone().pseudo_inverse(1e-12).unwrap();
        let tau0 = &pinv * (-elastic_gradient(&robot, &psi, &[]));
        let r0 = contact_residual(&robot, &psi, tau0.as_slice(), &[]);
        assert!(r0.norm() < 1e-12, "{r0}");
        let q = DVector::from_vec(vec![0.01, -0.002, 0.0, 0.004, 0.003, 0.0]);
        let tau = &tau0 + &pinv * &q;
        let r = contact_residual(&robot, &psi, tau.as_slice(), &[]);
        assert!((r - q).norm() < 1e-12);
    }

    #[test]
    fn an_end_force_is_recovered_from_its_virtual_work() {
        // A force F at the end disk does virtual work Fᵀ δp = (J_vᵀ F)ᵀ δψ; J_v by finite
        // differences of the end disk's position, then F's part in J_v's range comes back.
        let length_m = 0.05;
        let p = Psi {
            theta_l: 1.0,
            delta: 0.7,
        };
        let seg = &robot().segments[0];
        let h = 1e-7;
        let rate = |i: usize| {
            let pos = |d: f64| {
                end_disk_in_base(seg, bumped(&[p], i, d)[0])
                    .translation
                    .vector
            };
            (pos(h) - pos(-h)) / (2.0 * h)
        };
        let (d_theta, d_delta) = (rate(0), rate(1));
        let f_in_range = d_theta * 0.3 - d_delta * 1.7;
        let q = Vector2::new(d_theta.dot(&f_in_range), d_delta.dot(&f_in_range));
        let f = end_force_in_base(length_m, p, q, 0.0).unwrap();
        assert!(
            (f - f_in_range).norm() < 1e-6 * f_in_range.norm(),
            "{f} vs {f_in_range}"
        );
    }

    #[test]
    fn a_point_force_is_told_by_its_virtual_work_on_every_segment() {
        // The residual of a known force at a known disk, by virtual work computed on its own:
        // Q_i = F · (p(ψ + h e_i) − p(ψ − h e_i)) / 2h. The fit at that disk recovers F with
        // nothing left over; every disk of another segment leaves more unexplained, proximal or
        // distal, and so does every other disk of the same segment beyond the first (segment
        // 1's residual has two entries, which any of its disks explains).
        let robot = robot();
        let psi = psi();
        let f = Vec3::new(0.05, -0.02, 0.03);
        for (segment, disk) in [(1, 4), (2, 3), (2, 7), (3, 6)] {
            let h = 1e-7;
            let q = DVector::from_fn(2 * robot.n_segments(), |i, _| {
                let bump = |d: f64| {
                    disk_in_world(&robot, &bumped(&psi, i, d), segment, disk)
                        .translation
                        .vector
                };
                f.dot(&((bump(h) - bump(-h)) / (2.0 * h)))
            });
            let (found, left) = point_force_fit(&robot, &psi, &q, segment, disk);
            // Segment 1 has two entries for three unknowns: F is found up to what does no
            // work there; beyond it, F itself.
            if segment > 1 {
                assert!((found - f).norm() < 1e-6, "{segment}/{disk}: {found}");
            }
            // Nothing left but the finite differences' rounding.
            assert!(left < 1e-10 * q.norm_squared(), "{segment}/{disk}: {left}");
            for k in 1..=robot.n_segments() {
                for j in 1..=robot.segments[k - 1].disks {
                    if (k, j) != (segment, disk) && !(k == 1 && segment == 1) {
                        let (_, other) = point_force_fit(&robot, &psi, &q, k, j);
                        assert!(
                            other > 1e-6 * q.norm_squared(),
                            "{segment}/{disk} against {k}/{j}: {other}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn weights_rescale_what_is_left_and_not_the_force() {
        // Weights of 1 are the unweighted fit, bit for bit; weights c·w leave c² times what w
        // leaves and find the same force; a residual that a force at the disk explains exactly
        // is explained under any weights (the weights only say which misfit costs more).
        let robot = robot();
        let psi = psi();
        let n = 2 * robot.n_segments();
        let q = DVector::from_fn(n, |i, _| 1e-3 * ((i as f64) * 1.7).sin());
        let w = DVector::from_fn(n, |i, _| 1.0 + i as f64);
        for (segment, disk) in [(1, 3), (2, 5), (3, 2)] {
            let plain = point_force_fit(&robot, &psi, &q, segment, disk);
            let ones = DVector::from_element(n, 1.0);
            assert_eq!(
                plain,
                point_force_fit_weighted(&robot, &psi, &q, segment, disk, Some(&ones))
            );
            let (f_w, left_w) = point_force_fit_weighted(&robot, &psi, &q, segment, disk, Some(&w));
            let w3 = &w * 3.0;
            let (f_3, left_3) =
                point_force_fit_weighted(&robot, &psi, &q, segment, disk, Some(&w3));
            assert!(
                (left_3 - 9.0 * left_w).abs() < 1e-9 * left_3,
                "{left_3} {left_w}"
            );
            assert!((f_3 - f_w).norm() < 1e-9 * f_w.norm(), "{f_3} {f_w}");
            let jt = disk_position_jacobian(&robot, &psi, segment, disk).transpose();
            let exact = &jt * DVector::from_vec(vec![0.04, -0.01, 0.02]);
            let (_, left) = point_force_fit_weighted(&robot, &psi, &exact, segment, disk, Some(&w));
            assert!(
                left < 1e-12 * exact.component_mul(&w).norm_squared(),
                "{left}"
            );
        }
    }

    #[test]
    fn a_straight_segment_gives_a_finite_force() {
        let f = end_force_in_base(
            0.05,
            Psi {
                theta_l: THETA_0,
                delta: 0.0,
            },
            Vector2::new(0.01, 0.0),
            1e-4,
        )
        .unwrap();
        assert!(f.iter().all(|x| x.is_finite()));
        // ∂p/∂θ_L = (−L/2, 0, 0) straight: a θ_L torque of 0.01 N·m is 0.4 N along −x.
        assert!((f - Vec3::new(-0.4, 0.0, 0.0)).norm() < 1e-3, "{f}");
    }
    #[test]
    fn the_bayes_factor_is_the_ratio_of_the_two_gaussian_densities() {
        // The same ratio by the 2n × 2n covariances themselves, and the true disk the likeliest
        // of its segment when its force explains the residual.
        let robot = robot();
        let psi = psi();
        let (sigma_q, sigma_f) = (2e-4, 0.7);
        let n = 2 * robot.n_segments();
        let f = Vec3::new(0.3, -0.4, 0.2);
        for (segment, disk) in [(1, 4), (2, 3), (3, 6)] {
            let a = disk_position_jacobian(&robot, &psi, segment, disk).transpose();
            let noise = DVector::from_fn(n, |i, _| 1e-5 * ((i as f64 * 1.7).sin()));
            let q = &a * DVector::from_column_slice(f.as_slice()) + noise;
            let log_density = |cov: &nalgebra::DMatrix<f64>| {
                let inv = cov.clone().try_inverse().unwrap();
                -0.5 * (q.transpose() * inv * &q)[0] - 0.5 * cov.determinant().ln()
            };
            let none = nalgebra::DMatrix::identity(n, n) * sigma_q * sigma_q;
            let contact = &none + &a * a.transpose() * sigma_f * sigma_f;
            let direct = log_density(&contact) - log_density(&none);
            let b = point_force_log_bayes_factor(&robot, &psi, &q, segment, disk, sigma_q, sigma_f);
            assert!(
                (b - direct).abs() < 1e-6 * direct.abs(),
                "{segment}/{disk}: {b} vs {direct}"
            );
            assert!(b > 0.0, "{segment}/{disk}: {b}");
            if segment > 1 {
                for j in (1..=robot.segments[segment - 1].disks).filter(|j| *j != disk) {
                    let other = point_force_log_bayes_factor(
                        &robot, &psi, &q, segment, j, sigma_q, sigma_f,
                    );
                    assert!(other < b, "{segment}/{disk} against {j}: {other} >= {b}");
                }
            }
        }
    }
}
