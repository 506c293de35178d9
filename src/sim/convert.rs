//! glam (Rapier's public math) to nalgebra (the rest of axode) and back.

use crate::math::{Iso3, Quat, Vec3};
use rapier3d_f64::math::{Pose, Rotation, Vector};

pub fn to_na_vec(v: Vector) -> Vec3 {
    Vec3::new(v.x, v.y, v.z)
}

pub fn to_glam_vec(v: &Vec3) -> Vector {
    Vector::new(v.x, v.y, v.z)
}

pub fn to_na_iso(p: &Pose) -> Iso3 {
    let q = p.rotation;
    Iso3::from_parts(
        to_na_vec(p.translation).into(),
        Quat::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z)),
    )
}

pub fn to_rapier_pose(p: &Iso3) -> Pose {
    let q = p.rotation.quaternion();
    Pose::from_parts(
        to_glam_vec(&p.translation.vector),
        Rotation::from_xyzw(q.i, q.j, q.k, q.w),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pose_survives_the_round_trip() {
        let p = Iso3::from_parts(
            Vec3::new(0.01, -0.02, 0.03).into(),
            Quat::from_scaled_axis(Vec3::new(0.3, -0.2, 1.1)),
        );
        let back = to_na_iso(&to_rapier_pose(&p));
        assert!((back.translation.vector - p.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&p.rotation) < 1e-12);
    }
}
