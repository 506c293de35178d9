//! Obstacles: fixed rods (capsules, the paper's carbon-fibre tube), boxes, spheres, half-spaces
//! and triangle meshes from OBJ/STL files; each with friction, optionally compliant.

use super::build::DISK_GROUP;
use super::convert::to_glam_vec;
use crate::math::{Quat, Vec3};
use rapier3d_f64::prelude::*;
use std::path::{Path, PathBuf};

/// The geometry of an obstacle, in the world frame {W} = {B_1}, SI.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ObstacleShape {
    /// A capsule from `a_m` to `b_m`.
    Rod {
        a_m: Vec3,
        b_m: Vec3,
        radius_m: f64,
    },
    Box {
        center_m: Vec3,
        half_extents_m: Vec3,
        /// Rotation vector (axis·angle), rad.
        rotation_rad: Vec3,
    },
    Sphere {
        center_m: Vec3,
        radius_m: f64,
    },
    /// Everything on the far side of the plane through `point_m` with outward `normal`.
    HalfSpace {
        point_m: Vec3,
        normal: Vec3,
    },
    /// A triangle mesh read from an OBJ or STL file (its units scaled by `scale` to metres).
    Mesh {
        path: PathBuf,
        position_m: Vec3,
        rotation_rad: Vec3,
        scale: f64,
    },
}

/// A soft obstacle: it is mounted on a spring (per axis) and a damper to where it was placed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Compliance {
    pub stiffness_n_m: f64,
    pub damping_n_s_m: f64,
}

/// One obstacle.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Obstacle {
    pub name: String,
    pub shape: ObstacleShape,
    pub friction: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub compliance: Option<Compliance>,
}

/// Why an obstacle cannot be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ObstacleError {
    #[error("obstacle {name}: {message}")]
    Invalid { name: String, message: String },
    #[error("obstacle {name}: cannot read mesh {}: {message}", path.display())]
    Mesh {
        name: String,
        path: PathBuf,
        message: String,
    },
}

/// Mass of the body that carries a compliant obstacle, kg (small next to its spring's force
/// scale, so it follows its spring and not its inertia).
const SOFT_MASS_KG: f64 = 1e-3;

/// The farthest an obstacle's points and the largest its sizes may be, m.
const MAX_EXTENT_M: f64 = 100.0;

/// Half the side of the cube that stands for a half-space, m.
const HALF_SPACE_HALF_M: f64 = 0.1;

impl Obstacle {
    fn invalid(&self, message: impl Into<String>) -> ObstacleError {
        ObstacleError::Invalid {
            name: self.name.clone(),
            message: message.into(),
        }
    }

    fn validate(&self) -> Result<(), ObstacleError> {
        // Within a room: the robot is a few decimetres long, a tracker's volume 3 m, and far
        // beyond this parry's contact queries lose their precision (and fail at ~1e197 m).
        let within = |v: &Vec3| v.iter().all(|x| x.is_finite() && x.abs() <= MAX_EXTENT_M);
        let positive = |x: f64| x.is_finite() && x > 0.0 && x <= MAX_EXTENT_M;
        let m = MAX_EXTENT_M;
        match &self.shape {
            ObstacleShape::Rod { a_m, b_m, radius_m } => {
                if !(within(a_m) && within(b_m) && positive(*radius_m)) || a_m == b_m {
                    return Err(self.invalid(format!(
                        "a rod needs two distinct ends and a positive radius, within {m} m"
                    )));
                }
            }
            ObstacleShape::Box {
                center_m,
                half_extents_m,
                rotation_rad,
            } => {
                if !(within(center_m)
                    && rotation_rad.iter().all(|x| x.is_finite())
                    && half_extents_m.iter().all(|&h| positive(h)))
                {
                    return Err(self.invalid(format!(
                        "a box needs a finite pose and positive half extents, within {m} m"
                    )));
                }
            }
            ObstacleShape::Sphere { center_m, radius_m } => {
                if !(within(center_m) && positive(*radius_m)) {
                    return Err(self.invalid(format!(
                        "a sphere needs a centre and a positive radius within {m} m"
                    )));
                }
            }
            ObstacleShape::HalfSpace { point_m, normal } => {
                let direction = normal.iter().all(|x| x.is_finite()) && normal.norm() > 0.0;
                if !(within(point_m) && direction) {
                    return Err(self.invalid(format!(
                        "a half-space needs a point within {m} m and a finite, non-zero normal"
                    )));
                }
            }
            ObstacleShape::Mesh {
                position_m,
                rotation_rad,
                scale,
                ..
            } => {
                if !(within(position_m)
                    && rotation_rad.iter().all(|x| x.is_finite())
                    && positive(*scale))
                {
                    return Err(self.invalid(format!(
                        "a mesh needs a position within {m} m, a finite rotation and a positive \
                         scale up to {m}"
                    )));
                }
            }
        }
        if !(self.friction.is_finite() && self.friction >= 0.0) {
            return Err(self.invalid(format!(
                "friction must be finite and ≥ 0, got {}",
                self.friction
            )));
        }
        if let Some(c) = self.compliance {
            if !(positive(c.stiffness_n_m) && c.damping_n_s_m.is_finite() && c.damping_n_s_m >= 0.0)
            {
                return Err(self.invalid("compliance needs a positive stiffness and a damping ≥ 0"));
            }
        }
        Ok(())
    }

    /// The collider (in the world frame) for this obstacle.
    fn collider(&self) -> Result<ColliderBuilder, ObstacleError> {
        let pose = |p: &Vec3, r: &Vec3| {
            let q = Quat::from_scaled_axis(*r);
            let c = q.quaternion();
            Pose::from_parts(to_glam_vec(p), Rotation::from_xyzw(c.i, c.j, c.k, c.w))
        };
        Ok(match &self.shape {
            ObstacleShape::Rod { a_m, b_m, radius_m } => ColliderBuilder::capsule_from_endpoints(
                to_glam_vec(a_m),
                to_glam_vec(b_m),
                *radius_m,
            ),
            ObstacleShape::Box {
                center_m,
                half_extents_m: h,
                rotation_rad,
            } => ColliderBuilder::cuboid(h.x, h.y, h.z).position(pose(center_m, rotation_rad)),
            ObstacleShape::Sphere { center_m, radius_m } => {
                ColliderBuilder::ball(*radius_m).translation(to_glam_vec(center_m))
            }
            ObstacleShape::HalfSpace { point_m, normal } => {
                // A 0.2 m cube with one face on the plane, half-infinite at this scale: in a
                // probe, parry's half-space found no contact with disks overlapping it along
                // −x where a cuboid did.
                let n = normal.normalize();
                let turn = Quat::rotation_between(&Vec3::z(), &n)
                    .unwrap_or_else(|| Quat::from_scaled_axis(Vec3::x() * std::f64::consts::PI));
                let center = point_m - n * HALF_SPACE_HALF_M;
                ColliderBuilder::cuboid(HALF_SPACE_HALF_M, HALF_SPACE_HALF_M, HALF_SPACE_HALF_M)
                    .position(pose(&center, &turn.scaled_axis()))
            }
            ObstacleShape::Mesh {
                path,
                position_m,
                rotation_rad,
                scale,
            } => {
                let (vertices, indices) =
                    read_mesh(path, *scale).map_err(|message| ObstacleError::Mesh {
                        name: self.name.clone(),
                        path: path.clone(),
                        message,
                    })?;
                ColliderBuilder::trimesh(vertices, indices)
                    .map_err(|e| ObstacleError::Mesh {
                        name: self.name.clone(),
                        path: path.clone(),
                        message: e.to_string(),
                    })?
                    .position(pose(position_m, rotation_rad))
            }
        }
        .friction(self.friction)
        .collision_groups(InteractionGroups::new(
            !DISK_GROUP,
            DISK_GROUP,
            InteractionTestMode::And,
        )))
    }

    /// Adds the obstacle to the world; returns its collider and, for a compliant obstacle, the
    /// body that carries it (at rest at the origin), whose spring the simulator applies.
    pub(crate) fn insert(
        &self,
        world: &mut PhysicsWorld,
        dt_s: f64,
    ) -> Result<(ColliderHandle, Option<SoftCarrier>), ObstacleError> {
        self.validate()?;
        let collider = self.collider()?;
        Ok(match self.compliance {
            None => (world.insert(RigidBodyBuilder::fixed(), collider).1, None),
            Some(c) => {
                // The spring is applied explicitly each step, so the carrier is made heavy
                // enough for the step to follow it (ω·dt = 0.5) — and never lighter than
                // 1 g. The motion is quasi-static; its inertia does not show.
                let mass_kg = (4.0 * c.stiffness_n_m * dt_s * dt_s).max(SOFT_MASS_KG);
                let (body, handle) = world.insert(
                    RigidBodyBuilder::dynamic()
                        .additional_mass(mass_kg)
                        .lock_rotations(),
                    collider.density(0.0),
                );
                (
                    handle,
                    Some(SoftCarrier {
                        body,
                        compliance: c,
                        mass_kg,
                    }),
                )
            }
        })
    }
}

/// The body of a compliant obstacle and its spring to where it was placed.
#[derive(Debug, Clone, Copy)]
pub(crate) struct SoftCarrier {
    pub body: RigidBodyHandle,
    pub compliance: Compliance,
    pub mass_kg: f64,
}

impl SoftCarrier {
    /// Spring and damper back to the placement (the body's origin), clamped so that the
    /// explicit damping stays stable (c·dt < m).
    pub fn apply(&self, world: &mut PhysicsWorld, dt_s: f64) {
        let body = &mut world.bodies[self.body];
        let x = body.translation();
        let v = body.linvel();
        let c = self.compliance.damping_n_s_m.min(0.9 * self.mass_kg / dt_s);
        body.reset_forces(false);
        body.add_force(-x * self.compliance.stiffness_n_m - v * c, true);
    }

    /// How far the obstacle has been pushed from its placement, m.
    pub fn displacement_m(&self, world: &PhysicsWorld) -> f64 {
        world.bodies[self.body].translation().length()
    }
}

/// Vertices (m) and triangles of an OBJ or STL file, by its extension; every vertex finite
/// and within [`MAX_EXTENT_M`].
fn read_mesh(path: &Path, scale: f64) -> Result<(Vec<Vector>, Vec<[u32; 3]>), String> {
    let (vertices, indices) = read_mesh_file(path, scale)?;
    let bad = |v: &Vector| !v.is_finite() || v.abs().max_element() > MAX_EXTENT_M;
    if let Some(i) = vertices.iter().position(bad) {
        return Err(format!(
            "vertex {} is {:?} m after the scale: every vertex must be finite and within \
             {MAX_EXTENT_M} m",
            i + 1,
            vertices[i].to_array()
        ));
    }
    Ok((vertices, indices))
}

fn read_mesh_file(path: &Path, scale: f64) -> Result<(Vec<Vector>, Vec<[u32; 3]>), String> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("obj") => {
            let (models, _) =
                tobj::load_obj(path, &tobj::GPU_LOAD_OPTIONS).map_err(|e| e.to_string())?;
            let mut vertices = Vec::new();
            let mut indices = Vec::new();
            for m in models {
                let base = vertices.len() as u32;
                let p = &m.mesh.positions;
                vertices.extend(
                    p.chunks(3)
                        .map(|c| Vector::new(c[0] as f64, c[1] as f64, c[2] as f64) * scale),
                );
                indices.extend(
                    m.mesh
                        .indices
                        .chunks(3)
                        .map(|t| [base + t[0], base + t[1], base + t[2]]),
                );
            }
            if indices.is_empty() {
                return Err("no triangles".into());
            }
            Ok((vertices, indices))
        }
        Some("stl") => {
            let mut file = std::fs::File::open(path).map_err(|e| e.to_string())?;
            let mesh = stl_io::read_stl(&mut file).map_err(|e| e.to_string())?;
            let vertices = mesh
                .vertices
                .iter()
                .map(|v| Vector::new(v[0] as f64, v[1] as f64, v[2] as f64) * scale)
                .collect();
            let indices: Vec<[u32; 3]> = mesh
                .faces
                .iter()
                .map(|f| {
                    [
                        f.vertices[0] as u32,
                        f.vertices[1] as u32,
                        f.vertices[2] as u32,
                    ]
                })
                .collect();
            if indices.is_empty() {
                return Err("no triangles".into());
            }
            Ok((vertices, indices))
        }
        _ => Err("expected an .obj or .stl file".into()),
    }
}
