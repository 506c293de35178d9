//! The 3-D shapes of a recording: contacts, obstacles and the highlight of the localized disk,
//! as Rerun archetypes in {W}, metres (poses over time are in `columns.rs`).

use super::layout;
use super::style;
use super::RerunError;
use crate::math::{Iso3, Quat, Vec3};
use crate::robot::Robot;
use crate::sim::{ContactTruth, Obstacle, ObstacleShape};
use ::rerun::RecordingStream;

fn err(e: impl std::fmt::Display) -> RerunError {
    RerunError::log(e)
}

/// The touching contacts' points (an empty list clears the previous ones).
pub fn log_contacts(rec: &RecordingStream, contacts: &[ContactTruth]) -> Result<(), RerunError> {
    let points = ::rerun::Points3D::new(contacts.iter().map(|c| style::v3(&c.point_m)))
        .with_colors([style::CONTACT_TRUTH])
        .with_radii([style::CONTACT_RADIUS_M])
        .with_labels(
            contacts
                .iter()
                .map(|c| format!("seg {} disk {}", c.segment, c.disk)),
        );
    rec.log(layout::CONTACTS_TRUTH, &points).map_err(err)
}

/// The localized disk's highlight: a translucent orange cylinder a little larger than the disk,
/// in the frame of `world/contacts/estimate` (whose pose follows the disk).
pub fn log_estimate(
    rec: &RecordingStream,
    robot: &Robot,
    segment: usize,
    disk: usize,
    no_contact: Option<f64>,
) -> Result<(), RerunError> {
    let Some(seg) = robot.segment(segment) else {
        return Ok(());
    };
    let shape = ::rerun::Cylinders3D::from_lengths_and_radii(
        [1.6 * seg.disk_height_m as f32],
        [1.35 * seg.disk_radius_m as f32],
    )
    .with_colors([style::ESTIMATE])
    .with_fill_mode(::rerun::FillMode::Solid)
    .with_labels([estimate_label(segment, disk, no_contact)]);
    rec.log(layout::ESTIMATE, &shape).map_err(err)
}

/// The localized disk's label; where the localizer finds no contact on the segment more likely
/// than one, it says so first, since the disk is then only the likeliest place if there is one.
fn estimate_label(segment: usize, disk: usize, no_contact: Option<f64>) -> String {
    match no_contact {
        Some(p) if p > 0.5 => format!("seg {segment}: no contact ({p:.2}); if any, disk {disk}"),
        _ => format!("localized: seg {segment} disk {disk}"),
    }
}

fn quat_parts(q: &Quat) -> ::rerun::Quaternion {
    style::pose_parts(&Iso3::from_parts(Vec3::zeros().into(), *q)).1
}

/// Every obstacle as a static shape, where it was placed (a soft obstacle's give is not shown).
pub fn log_obstacles(rec: &RecordingStream, obstacles: &[Obstacle]) -> Result<(), RerunError> {
    for o in obstacles {
        let path = layout::obstacle_path(&o.name);
        let label = [o.name.clone()];
        match &o.shape {
            ObstacleShape::Rod { a_m, b_m, radius_m } => {
                let axis = b_m - a_m;
                let turn = Quat::rotation_between(&Vec3::z(), &axis)
                    .unwrap_or_else(|| Quat::from_scaled_axis(Vec3::x() * std::f64::consts::PI));
                let rod = ::rerun::Capsules3D::from_lengths_and_radii(
                    [axis.norm() as f32],
                    [*radius_m as f32],
                )
                .with_translations([style::v3(a_m)])
                .with_quaternions([quat_parts(&turn)])
                .with_colors([style::OBSTACLE])
                .with_labels(label);
                rec.log_static(path, &rod).map_err(err)?;
            }
            ObstacleShape::Box {
                center_m,
                half_extents_m,
                rotation_rad,
            } => {
                let b = ::rerun::Boxes3D::from_centers_and_half_sizes(
                    [style::v3(center_m)],
                    [style::v3(half_extents_m)],
                )
                .with_quaternions([quat_parts(&Quat::from_scaled_axis(*rotation_rad))])
                .with_colors([style::OBSTACLE])
                .with_fill_mode(::rerun::FillMode::Solid)
                .with_labels(label);
                rec.log_static(path, &b).map_err(err)?;
            }
            ObstacleShape::Sphere { center_m, radius_m } => {
                let s = ::rerun::Ellipsoids3D::from_centers_and_radii(
                    [style::v3(center_m)],
                    [*radius_m as f32],
                )
                .with_colors([style::OBSTACLE])
                .with_fill_mode(::rerun::FillMode::Solid)
                .with_labels(label);
                rec.log_static(path, &s).map_err(err)?;
            }
            ObstacleShape::HalfSpace { point_m, normal } => {
                // A thin 0.2 m square slab on the plane, on the obstacle's side: the
                // simulator's stand-in is a 0.2 m cube there, but a cube would hide the robot.
                let n = normal.normalize();
                let turn = Quat::rotation_between(&Vec3::z(), &n)
                    .unwrap_or_else(|| Quat::from_scaled_axis(Vec3::x() * std::f64::consts::PI));
                let half_thick = 5e-4;
                let centre = point_m - n * half_thick;
                let b = ::rerun::Boxes3D::from_centers_and_half_sizes(
                    [style::v3(&centre)],
                    [[0.1, 0.1, half_thick as f32]],
                )
                .with_quaternions([quat_parts(&turn)])
                .with_colors([style::OBSTACLE])
                .with_fill_mode(::rerun::FillMode::Solid)
                .with_labels(label);
                rec.log_static(path, &b).map_err(err)?;
            }
            ObstacleShape::Mesh {
                path: file,
                position_m,
                rotation_rad,
                scale,
            } => {
                let asset =
                    ::rerun::Asset3D::from_file_path(file).map_err(|e| RerunError::Log {
                        message: format!(
                            "obstacle {}: cannot read {}: {e}",
                            o.name,
                            file.display()
                        ),
                    })?;
                let (t, q) = style::pose_parts(&Iso3::from_parts(
                    (*position_m).into(),
                    Quat::from_scaled_axis(*rotation_rad),
                ));
                let placed =
                    ::rerun::Transform3D::from_translation_rotation(t, q).with_scale(*scale as f32);
                rec.log_static(path.clone(), &placed).map_err(err)?;
                rec.log_static(path, &asset).map_err(err)?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::estimate_label;

    #[test]
    fn the_label_says_no_contact_where_it_is_the_likelier() {
        assert_eq!(estimate_label(2, 7, None), "localized: seg 2 disk 7");
        assert_eq!(estimate_label(2, 7, Some(0.2)), "localized: seg 2 disk 7");
        assert_eq!(
            estimate_label(1, 3, Some(0.996)),
            "seg 1: no contact (1.00); if any, disk 3"
        );
    }
}
