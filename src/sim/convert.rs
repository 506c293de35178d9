//! glam (Rapier's public math) to nalgebra (the rest of axode) and back.

use crate::math::{Iso3, Quat, Vec3};
use rapier3d_f64::math::{Pose, Vector};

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
