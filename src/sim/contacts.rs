//! Ground truth from Rapier's narrow phase: which disk touches which obstacle, where, how hard.

use super::build::Layout;
use super::convert::to_na_vec;
use crate::math::{Iso3, Vec3};
use rapier3d_f64::prelude::*;

/// One touching disk–obstacle pair.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ContactTruth {
    /// Segment (1-based) and disk j (1..=N) that touches.
    pub segment: usize,
    pub disk: usize,
    pub obstacle: String,
    /// Deepest point of the contact on the disk, world frame, m.
    pub point_m: Vec3,
    /// Normal pointing from the obstacle into the disk, world frame.
    pub normal: Vec3,
    /// Signed distance (negative: penetration), m.
    pub distance_m: f64,
    /// Normal force on the disk over the last step, N.
    pub normal_force_n: f64,
    /// Arc length of the contact along the segment's backbone: the disk's σ_j = j·L/N plus the
    /// contact point's offset along the disk axis, m.
    pub sigma_m: f64,
}

/// A contact counts as touching within this signed distance, m ("active" contacts include
/// speculative ones millimetres away; docs/design.md).
pub const TOUCH_TOLERANCE_M: f64 = 1e-5;

/// Every touching contact in the world now.
pub fn touching(
    world: &PhysicsWorld,
    layout: &Layout,
    disk_of_collider: &dyn Fn(ColliderHandle) -> Option<usize>,
    obstacle_of_collider: &dyn Fn(ColliderHandle) -> Option<String>,
    disk_poses: &[Iso3],
    dt_s: f64,
) -> Vec<ContactTruth> {
    let mut out = Vec::new();
    for pair in world.narrow_phase.contact_pairs() {
        let (disk_first, g, name) = match (
            disk_of_collider(pair.collider1),
            obstacle_of_collider(pair.collider2),
            disk_of_collider(pair.collider2),
            obstacle_of_collider(pair.collider1),
        ) {
            (Some(g), Some(name), _, _) => (true, g, name),
            (_, _, Some(g), Some(name)) => (false, g, name),
            _ => continue,
        };
        if g == 0 {
            continue; // the fixed base is no contact ("disk 0")
        }
        let disk_collider = if disk_first {
            pair.collider1
        } else {
            pair.collider2
        };
        let Some(col) = world.colliders.get(disk_collider) else {
            continue;
        };
        let col_pose = *col.position();
        let mut deepest: Option<(f64, Vec3, Vec3, f64)> = None;
        for m in pair.manifolds() {
            let impulse: f64 = m.points.iter().map(|p| p.data.impulse).sum();
            for p in &m.points {
                if p.dist > TOUCH_TOLERANCE_M {
                    continue;
                }
                let local = if disk_first { p.local_p1 } else { p.local_p2 };
                let point = to_na_vec(col_pose.transform_point(local));
                // Rapier's normal points from collider 1 to collider 2.
                let n = to_na_vec(m.data.normal);
                let normal = if disk_first { -n } else { n };
                if deepest.is_none_or(|d| p.dist < d.0) {
                    deepest = Some((p.dist, point, normal, impulse));
                }
            }
        }
        let Some((distance_m, point_m, normal, impulse)) = deepest else {
            continue;
        };
        let (segment, disk) = layout.owner[g];
        let pitch = layout.pitch_m[g];
        let local = disk_poses[g].inverse() * nalgebra::Point3::from(point_m);
        out.push(ContactTruth {
            segment,
            disk,
            obstacle: name,
            point_m,
            normal,
            distance_m,
            normal_force_n: impulse.abs() / dt_s,
            sigma_m: disk as f64 * pitch + local.z,
        });
    }
    out.sort_by(|a, b| (a.segment, a.disk, &a.obstacle).cmp(&(b.segment, b.disk, &b.obstacle)));
    out
}
