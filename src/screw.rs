//! Twists and instantaneous screw axes (Bajo & Simaan 2012, eqs 17–22).

use crate::math::{skew, so3_log, Iso3, Mat3, Vec3};

/// A rigid-body twist: `v` is the velocity of a named body point and `omega` the angular
/// velocity, both in one frame (for the pipeline: the segment base frame {B_k}, m/s and rad/s).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Twist {
    pub v: Vec3,
    pub omega: Vec3,
}

/// An instantaneous screw axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Isa {
    /// r: the point of the axis closest to the frame's origin, m (eq 17).
    pub point: Vec3,
    /// ω̂: unit direction of the axis (eq 18).
    pub direction: Vec3,
    /// λ: the pitch, m/rad (eq 19).
    pub pitch: f64,
}

/// The ISA of a body whose point `p` moves with `twist.v` while it turns at `twist.omega`
/// (eqs 17–19). `None` where ‖ω‖ is zero (the axis is at infinity or undefined).
///
/// # Examples
/// A pure rotation about the z axis through (1, 0, 0):
/// ```
/// use axode::{math::Vec3, screw::{isa, Twist}};
/// let p = Vec3::new(2.0, 0.0, 0.0);
/// let twist = Twist { v: Vec3::new(0.0, 1.0, 0.0), omega: Vec3::new(0.0, 0.0, 1.0) };
/// let axis = isa(&p, &twist).unwrap();
/// assert!((axis.point - Vec3::new(1.0, 0.0, 0.0)).norm() < 1e-15);
/// assert!(axis.pitch.abs() < 1e-15);
/// assert!(isa(&p, &Twist { v: Vec3::x(), omega: Vec3::zeros() }).is_none());
/// ```
pub fn isa(p: &Vec3, twist: &Twist) -> Option<Isa> {
    let w = &twist.omega;
    let w2 = w.norm_squared();
    if !(w2 > 0.0 && w2.is_finite()) {
        return None;
    }
    // Velocity of the body point momentarily at the origin.
    let v_o = twist.v + p.cross(w);
    let point = w.cross(&v_o) / w2;
    let direction = w / w2.sqrt();
    let pitch = direction.dot(&v_o) / w2.sqrt();
    (point.iter().all(|x| x.is_finite()) && pitch.is_finite()).then_some(Isa {
        point,
        direction,
        pitch,
    })
}

/// The screw motion deviation μ of eq (25): the distance between the expected ISA's point
/// r_k(σ) and the sensed ISA's point r̄_k, both the axes' points closest to the origin of one
/// frame ({B_k}), m. Algorithm 1 compares it with ε_k; Algorithm 2 averages it per candidate σ.
///
/// # Examples
/// ```
/// use axode::{math::Vec3, screw::smd};
/// let expected = Vec3::new(0.0, 0.0, 0.025);
/// let sensed = Vec3::new(0.003, 0.0, 0.021);
/// assert!((smd(&expected, &sensed) - 0.005).abs() < 1e-15);
/// assert_eq!(smd(&sensed, &expected), smd(&expected, &sensed));
/// ```
pub fn smd(expected_point: &Vec3, sensed_point: &Vec3) -> f64 {
    (expected_point - sensed_point).norm()
}

/// The point r of eq (20): r = A†b with A = [Ω; ωᵀ], b = [Ω p − Λ v; 0], Λ = I − ωωᵀ/‖ω‖².
///
/// An independent route to `isa(..).point`, by the SVD pseudo-inverse; `None` where ‖ω‖ is zero.
pub fn isa_point_least_squares(p: &Vec3, twist: &Twist) -> Option<Vec3> {
    let w = &twist.omega;
    let w2 = w.norm_squared();
    if !(w2 > 0.0 && w2.is_finite()) {
        return None;
    }
    let omega = skew(w);
    let lambda = Mat3::identity() - w * w.transpose() / w2;
    let mut a = nalgebra::Matrix4x3::zeros();
    a.fixed_view_mut::<3, 3>(0, 0).copy_from(&omega);
    a.fixed_view_mut::<1, 3>(3, 0).copy_from(&w.transpose());
    let top = omega * p - lambda * twist.v;
    let b = nalgebra::Vector4::new(top.x, top.y, top.z, 0.0);
    let pinv = a.pseudo_inverse(1e-12 * w2.sqrt()).ok()?;
    Some(pinv * b)
}

/// The constant twist that carries pose `a` to pose `b` in `dt_s` (both poses in one frame):
/// v of the origin and ω in that frame, by first-order differences. Centred on the midpoint
/// when `a` and `b` straddle it, so second-order accurate there.
///
/// # Examples
/// ```
/// use axode::{math::{Iso3, Vec3}, screw::twist_between};
/// let a = Iso3::identity();
/// let b = Iso3::new(Vec3::new(0.0, 0.0, 1e-3), Vec3::new(0.0, 0.0, 2e-3));
/// let t = twist_between(&a, &b, 1e-3);
/// assert!((t.v - Vec3::z()).norm() < 1e-12);
/// assert!((t.omega - Vec3::new(0.0, 0.0, 2.0)).norm() < 1e-9);
/// ```
pub fn twist_between(a: &Iso3, b: &Iso3, dt_s: f64) -> Twist {
    let turn = (b.rotation * a.rotation.inverse()).to_rotation_matrix();
    Twist {
        v: (b.translation.vector - a.translation.vector) / dt_s,
        omega: so3_log(turn.matrix()) / dt_s,
    }
}
