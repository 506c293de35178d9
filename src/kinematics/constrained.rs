//! Constrained direct and differential kinematics of a segment in point contact at arc length σ
//! (Bajo & Simaan 2012, Section III, eqs 1–12). With σ = 0 this is the unconstrained
//! constant-curvature model.
//!
//! Convention (docs/design.md): ψ = (θ_L, δ), θ0 = π/2 is straight, the bending direction in the base
//! frame is Rz(−δ)·x̂, and R_g^b = Rz(−δ)·Ry(θ0−θ_L)·Rz(δ).

use crate::math::{cosc, d_cosc, d_sinc, rot_y, rot_z, sinc, Mat3, Vec3, THETA_0};
use crate::sample::{Psi, PsiDot};
use crate::screw::{isa, Isa, Twist};
use nalgebra::Matrix3x2;

/// Why a constrained model cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    #[error("segment length must be positive and finite, got {length_m} m")]
    BadLength { length_m: f64 },
    #[error("contact arc length σ = {sigma_m} m lies outside [0, L = {length_m} m]")]
    SigmaOutOfRange { sigma_m: f64, length_m: f64 },
}

/// The contact frame {C} of eqs (1)–(3): fixed once the segment touches at σ (assumption A4).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactFrame {
    /// Position of {C} in the segment base frame {B}, m (eq 1).
    pub p_c_in_b: Vec3,
    /// Orientation of {C} in {B} (eq 2).
    pub r_c_in_b: Mat3,
    /// Tangent angle at the contact, θ_σ (eq 3), rad.
    pub theta_sigma: f64,
}

/// Pose of the end disk {G} in the segment base frame {B}.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndDiskPose {
    pub p_g_in_b: Vec3,
    pub r_g_in_b: Mat3,
}

/// One segment's kinematic model, unconstrained (σ = 0) or constrained at σ with the
/// configuration ψ(t_c) it had at the contact.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstrainedSegment {
    length_m: f64,
    sigma_m: f64,
    contact: ContactFrame,
}

impl ConstrainedSegment {
    /// The unconstrained segment of length `length_m`.
    ///
    /// # Examples
    /// ```
    /// use axode::kinematics::ConstrainedSegment;
    /// use axode::sample::Psi;
    /// let seg = ConstrainedSegment::free(0.05).unwrap();
    /// let straight = seg.end_disk(Psi { theta_l: std::f64::consts::FRAC_PI_2, delta: 0.3 });
    /// assert!((straight.p_g_in_b - nalgebra::Vector3::new(0.0, 0.0, 0.05)).norm() < 1e-15);
    /// ```
    pub fn free(length_m: f64) -> Result<Self, KinematicsError> {
        let straight = Psi {
            theta_l: THETA_0,
            delta: 0.0,
        };
        Self::new(length_m, 0.0, straight)
    }

    /// The segment constrained at arc length `sigma_m` ∈ [0, L], with `psi_at_contact` the
    /// commanded ψ(t_c) at the instant of contact.
    pub fn new(length_m: f64, sigma_m: f64, psi_at_contact: Psi) -> Result<Self, KinematicsError> {
        if !(length_m.is_finite() && length_m > 0.0) {
            return Err(KinematicsError::BadLength { length_m });
        }
        if !(sigma_m.is_finite() && (0.0..=length_m).contains(&sigma_m)) {
            return Err(KinematicsError::SigmaOutOfRange { sigma_m, length_m });
        }
        Ok(Self {
            length_m,
            sigma_m,
            contact: contact_frame(length_m, sigma_m, psi_at_contact),
        })
    }

    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    pub fn sigma_m(&self) -> f64 {
        self.sigma_m
    }

    pub fn contact(&self) -> &ContactFrame {
        &self.contact
    }

    /// Θ = θ_σ − θ_L: the bending of the free, distal part.
    fn big_theta(&self, psi: Psi) -> f64 {
        self.contact.theta_sigma - psi.theta_l
    }

    /// End-disk pose for the commanded ψ (eqs 4–5).
    pub fn end_disk(&self, psi: Psi) -> EndDiskPose {
        let th = self.big_theta(psi);
        let free_len = self.length_m - self.sigma_m;
        let r_f = self.contact.r_c_in_b * rot_z(-psi.delta);
        let arc = free_len * Vec3::new(cosc(th), 0.0, sinc(th));
        EndDiskPose {
            p_g_in_b: self.contact.p_c_in_b + r_f * arc,
            r_g_in_b: r_f * rot_y(th) * rot_z(psi.delta),
        }
    }

    /// Constrained translational Jacobian J_vψ (eqs 7–10): v_g = J_vψ ψ̇, in {B}.
    pub fn jacobian_v(&self, psi: Psi) -> Matrix3x2<f64> {
        let th = self.big_theta(psi);
        let free_len = self.length_m - self.sigma_m;
        // ν1 = ℓ(1 − Θ sinΘ − cosΘ)/Θ², ν2 = ℓ(sinΘ − Θ cosΘ)/Θ², ν3 = ℓ(1 − cosΘ)/Θ, written
        // as derivatives of the stable quotients since dΘ/dθ_L = −1.
        let nu1 = -free_len * d_cosc(th);
        let nu2 = -free_len * d_sinc(th);
        let nu3 = free_len * cosc(th);
        let (s, c) = psi.delta.sin_cos();
        let local = Matrix3x2::new(nu1 * c, -nu3 * s, -nu1 * s, -nu3 * c, nu2, 0.0);
        self.contact.r_c_in_b * local
    }

    /// Constrained rotational Jacobian J_ωψ (eq 12): ω_g = J_ωψ ψ̇, in {B}.
    pub fn jacobian_omega(&self, psi: Psi) -> Matrix3x2<f64> {
        let th = self.big_theta(psi);
        let (s, c) = psi.delta.sin_cos();
        let (sth, cth) = th.sin_cos();
        let local = Matrix3x2::new(-s, c * sth, -c, -s * sth, 0.0, cth - 1.0);
        self.contact.r_c_in_b * local
    }

    /// The end disk's twist (v of its origin and ω, both in {B}) for ψ and ψ̇ (eqs 6, 11).
    pub fn twist(&self, psi: Psi, psi_dot: PsiDot) -> Twist {
        let rate = nalgebra::Vector2::new(psi_dot.theta_l_dot, psi_dot.delta_dot);
        Twist {
            v: self.jacobian_v(psi) * rate,
            omega: self.jacobian_omega(psi) * rate,
        }
    }
}

/// The expected ISA of the segment at ψ, ψ̇: the axis about which the model's end disk screws
/// (eqs 17–19 applied to the twist of eqs 6 and 11 at the end-disk position of eq 4), in {B}.
/// Its point is the r_k(σ) of eq (25); `None` where the model does not turn (ψ̇ = 0, or θ̇_L = 0
/// on a straight segment).
///
/// # Examples
/// A straight segment of 50 mm that starts to bend in δ = 0 turns about ŷ through the middle of
/// its length:
/// ```
/// use axode::kinematics::{expected_isa, ConstrainedSegment};
/// use axode::math::THETA_0;
/// use axode::sample::{Psi, PsiDot};
/// let seg = ConstrainedSegment::free(0.05).unwrap();
/// let straight = Psi { theta_l: THETA_0, delta: 0.0 };
/// let bending = PsiDot { theta_l_dot: -1.0, delta_dot: 0.0 };
/// let axis = expected_isa(&seg, straight, bending).unwrap();
/// assert!((axis.point - nalgebra::Vector3::new(0.0, 0.0, 0.025)).norm() < 1e-12);
/// assert!(axis.direction.y.abs() > 1.0 - 1e-12);
/// assert!(expected_isa(&seg, straight, PsiDot::default()).is_none());
/// ```
pub fn expected_isa(model: &ConstrainedSegment, psi: Psi, psi_dot: PsiDot) -> Option<Isa> {
    isa(&model.end_disk(psi).p_g_in_b, &model.twist(psi, psi_dot))
}

/// Eqs (1)–(3), with eq (1) read as docs/design.md corrects it and written in the stable form
/// p_c = Rz(−δ_c)·σ·[(1−cos a)/a, 0, sin a/a], a = θ0 − θ_σ = σ(θ0 − θ_L(t_c))/L.
fn contact_frame(length_m: f64, sigma_m: f64, psi_c: Psi) -> ContactFrame {
    let a = sigma_m / length_m * (THETA_0 - psi_c.theta_l);
    let r_p = rot_z(-psi_c.delta);
    ContactFrame {
        p_c_in_b: r_p * (sigma_m * Vec3::new(cosc(a), 0.0, sinc(a))),
        r_c_in_b: r_p * rot_y(a) * rot_z(psi_c.delta),
        theta_sigma: THETA_0 - a,
    }
}
