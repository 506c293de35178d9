//! f64 nalgebra aliases and the stable trigonometric helpers: the one place for math glue.
//!
//! The constant-curvature formulas of Bajo & Simaan (2012) divide by the bending angle and are
//! 0/0 at the straight configuration. Every such quotient is evaluated here by a form that is
//! accurate at and near zero (series below a threshold chosen so that both branches agree to
//! machine precision), never by branching on exact equality.

pub type Vec3 = nalgebra::Vector3<f64>;
pub type Mat3 = nalgebra::Matrix3<f64>;
pub type Rot3 = nalgebra::Rotation3<f64>;
pub type Quat = nalgebra::UnitQuaternion<f64>;
pub type Iso3 = nalgebra::Isometry3<f64>;

/// The straight configuration's tangent angle θ0 = π/2 (the paper's convention).
pub const THETA_0: f64 = std::f64::consts::FRAC_PI_2;

/// Rotation about z by `a` rad.
pub fn rot_z(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Rotation about y by `a` rad.
pub fn rot_y(a: f64) -> Mat3 {
    let (s, c) = a.sin_cos();
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// The skew-symmetric matrix `[u×]`, so that `skew(u) * v == u.cross(&v)`.
pub fn skew(u: &Vec3) -> Mat3 {
    Mat3::new(0.0, -u.z, u.y, u.z, 0.0, -u.x, -u.y, u.x, 0.0)
}

/// sin(x)/x, accurate at and near 0.
///
/// # Examples
/// ```
/// assert_eq!(axode::math::sinc(0.0), 1.0);
/// assert!((axode::math::sinc(1.0) - 1f64.sin()).abs() < 1e-15);
/// ```
pub fn sinc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        1.0 - x2 / 6.0 + x2 * x2 / 120.0
    } else {
        x.sin() / x
    }
}

/// (1 − cos x)/x, accurate at and near 0 (odd in x).
pub fn cosc(x: f64) -> f64 {
    if x.abs() < 1e-4 {
        let x2 = x * x;
        x * (0.5 - x2 / 24.0 + x2 * x2 / 720.0)
    } else {
        let s = (0.5 * x).sin();
        2.0 * s * s / x
    }
}

/// d/dx [sin(x)/x] = (x cos x − sin x)/x².
pub fn d_sinc(x: f64) -> f64 {
    // The closed form cancels catastrophically (relative error ≈ ε/x²); below 0.1 the series
    // Σ_{n≥1} (−1)ⁿ 2n x^(2n−1)/(2n+1)! to n = 7 is exact to ~1e-29.
    if x.abs() < 0.1 {
        series(x, |n| 2.0 * n as f64, |n| 2 * n - 1, |n| 2 * n + 1, 1)
    } else {
        (x * x.cos() - x.sin()) / (x * x)
    }
}

/// d/dx [(1 − cos x)/x] = (x sin x − (1 − cos x))/x².
pub fn d_cosc(x: f64) -> f64 {
    if x.abs() < 0.1 {
        series(x, |n| (2 * n + 1) as f64, |n| 2 * n, |n| 2 * n + 2, 0)
    } else {
        let s = (0.5 * x).sin();
        (x * x.sin() - 2.0 * s * s) / (x * x)
    }
}

/// Σ_{n=first}^{first+7} (−1)ⁿ coef(n) x^pow(n) / fact(n)!
fn series(
    x: f64,
    coef: impl Fn(u32) -> f64,
    pow: impl Fn(u32) -> u32,
    fact: impl Fn(u32) -> u32,
    first: u32,
) -> f64 {
    (first..first + 8)
        .map(|n| {
            let sign = if n % 2 == 0 { 1.0 } else { -1.0 };
            let factorial: f64 = (1..=fact(n)).map(f64::from).product();
            sign * coef(n) * x.powi(pow(n) as i32) / factorial
        })
        .sum()
}

/// Iterations of the fit of a rotation to a matrix in [`iso3`]: a rotation matrix converges in a
/// few; `Quat::from_matrix` has no bound, and on a NaN matrix it never stops.
const ROTATION_FIT_MAX_ITER: usize = 1000;

/// The pose with position `p` and rotation matrix `r` (orthonormal; re-orthonormalised by the
/// quaternion conversion). A non-finite `r` (from a NaN or infinite ψ in a sample) gives a NaN
/// rotation, as arithmetic would, rather than a hang.
pub fn iso3(p: &Vec3, r: &Mat3) -> Iso3 {
    let rotation = if r.iter().all(|x| x.is_finite()) {
        Quat::from_matrix_eps(r, f64::EPSILON, ROTATION_FIT_MAX_ITER, Quat::identity())
    } else {
        Quat::new_unchecked(nalgebra::Quaternion::from_vector(
            nalgebra::Vector4::repeat(f64::NAN),
        ))
    };
    Iso3::from_parts((*p).into(), rotation)
}

/// Logarithm of SO(3) as a rotation vector (axis × angle, |angle| ≤ π).
///
/// The angle comes from atan2 of the skew and symmetric parts, so small rotations keep full
/// relative precision (an acos of the trace loses half the digits below ~1e-4 rad, which ruins
/// finite differences of EM samples).
pub fn so3_log(r: &Mat3) -> Vec3 {
    let vee = Vec3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    );
    let sin_th = 0.5 * vee.norm();
    let cos_th = 0.5 * (r.trace() - 1.0);
    let th = sin_th.atan2(cos_th);
    if th < 3.0 {
        // φ = θ/(2 sin θ)·vee, with θ/sin θ = 1/sinc(θ) accurate down to 0.
        vee * (0.5 / sinc(th))
    } else {
        // Near π the skew part vanishes: the axis comes from the symmetric part
        // (R + Rᵀ)/2 − cos θ·I = (1 − cos θ)·n nᵀ, its sign from the skew part.
        let b = (r + r.transpose()) * 0.5 - Mat3::identity() * cos_th;
        let i = (0..3)
            .max_by(|&a, &c| b[(a, a)].total_cmp(&b[(c, c)]))
            .unwrap_or(0);
        let mut n = b.column(i).into_owned().normalize();
        if n.dot(&vee) < 0.0 {
            n = -n;
        }
        n * th
    }
}

/// Exponential of so(3): the rotation by the rotation vector `phi`.
pub fn so3_exp(phi: &Vec3) -> Mat3 {
    Rot3::from_scaled_axis(*phi).into_inner()
}

/// Left Jacobian of SO(3): for R(t) = exp(φ(t))·R0, the angular velocity Ṙ Rᵀ is
/// `[ (J_l(φ) φ̇) × ]`.
pub fn so3_left_jacobian(phi: &Vec3) -> Mat3 {
    let th = phi.norm();
    let th2 = th * th;
    // a = (1 − cos θ)/θ², b = (θ − sin θ)/θ³, both by series near 0.
    let (a, b) = if th < 1e-3 {
        (
            0.5 - th2 / 24.0 + th2 * th2 / 720.0,
            1.0 / 6.0 - th2 / 120.0 + th2 * th2 / 5040.0,
        )
    } else {
        (cosc(th) / th, (th - th.sin()) / (th2 * th))
    };
    let k = skew(phi);
    Mat3::identity() + a * k + b * k * k
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fd(f: impl Fn(f64) -> f64, x: f64) -> f64 {
        let h = 1e-5;
        (f(x + h) - f(x - h)) / (2.0 * h)
    }

    #[test]
    fn stable_forms_match_closed_forms_on_both_sides_of_their_thresholds() {
        for &x in &[
            1e-9, 5e-5, 9.9e-5, 1.01e-4, 0.05, 0.099, 0.101, 0.5, 1.5, -0.7, -3e-6,
        ] {
            assert!((sinc(x) - x.sin() / x).abs() < 1e-15, "sinc {x}");
            let half = (0.5 * x).sin();
            assert!((cosc(x) - 2.0 * half * half / x).abs() < 1e-16, "cosc {x}");
            assert!((d_sinc(x) - fd(sinc, x)).abs() < 1e-9, "d_sinc {x}");
            assert!((d_cosc(x) - fd(cosc, x)).abs() < 1e-9, "d_cosc {x}");
        }
        assert_eq!(sinc(0.0), 1.0);
        assert_eq!(cosc(0.0), 0.0);
        assert_eq!(d_sinc(0.0), 0.0);
        assert_eq!(d_cosc(0.0), 0.5);
    }

    #[test]
    fn series_and_closed_forms_agree_at_the_switch_points() {
        let below = |x: f64| x - 1e-12;
        assert!((d_sinc(below(0.1)) - d_sinc(0.1)).abs() < 1e-12);
        assert!((d_cosc(below(0.1)) - d_cosc(0.1)).abs() < 1e-12);
    }

    #[test]
    fn so3_log_inverts_exp_for_tiny_moderate_and_near_pi_angles() {
        // Up to 2.7e-6 short of π, where the log's axis comes from the symmetric part.
        for &th in &[
            0.0,
            1e-12,
            1.5e-6,
            1e-3,
            0.7,
            2.9,
            3.05,
            std::f64::consts::PI - 2.7e-6,
        ] {
            let axis = Vec3::new(0.2, -0.9, 0.4).normalize();
            let phi = axis * th;
            let back = so3_log(&so3_exp(&phi));
            assert!(
                (back - phi).norm() <= 1e-12 * th.max(1e-3),
                "θ = {th}: {back} vs {phi}"
            );
        }
    }

    #[test]
    fn left_jacobian_maps_rotation_vector_rates_to_angular_velocity() {
        let r0 = so3_exp(&Vec3::new(0.3, -0.2, 0.9));
        let phi = Vec3::new(0.4, 0.1, -0.5);
        let phi_dot = Vec3::new(-0.2, 0.7, 0.3);
        let h = 1e-6;
        let rp = so3_exp(&(phi + h * phi_dot)) * r0;
        let rm = so3_exp(&(phi - h * phi_dot)) * r0;
        let omega_fd = so3_log(&(rp * rm.transpose())) / (2.0 * h);
        let omega = so3_left_jacobian(&phi) * phi_dot;
        assert!((omega - omega_fd).norm() < 1e-8, "{omega} vs {omega_fd}");
        let tiny = Vec3::new(1e-5, 0.0, 0.0);
        let omega_tiny = so3_left_jacobian(&tiny) * phi_dot;
        assert!((omega_tiny - phi_dot).norm() < 1e-4);
    }
}
