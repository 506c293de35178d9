//! Builds the Rapier world of a robot: one rigid body per disk, a multibody joint in the middle
//! of each gap (a ball joint, or an SCD revolute: src/sim/skeleton.rs), disks that never collide
//! with each other.

use super::config::SimConfig;
use super::convert::to_glam_vec;
use super::error::SimError;
use crate::math::Vec3;
use crate::robot::{Robot, Skeleton};
use rapier3d_f64::prelude::*;

/// Collision group of the robot's disks; obstacles are in every other group.
pub const DISK_GROUP: Group = Group::GROUP_1;

/// Where every disk of the chain sits: global index g = 0 is the robot's base disk, then the
/// disks of segment 1, segment 2, … (the end disk of segment k is the base disk of k + 1).
#[derive(Debug, Clone)]
pub struct Layout {
    /// Global index of each segment's base disk; its disks are `start + 1 ..= start + N`.
    pub segment_start: Vec<usize>,
    /// Segment (1-based; 0 for the base) and disk number j of every global disk.
    pub owner: Vec<(usize, usize)>,
    /// Disk height and radius of every global disk, m.
    pub height_m: Vec<f64>,
    pub radius_m: Vec<f64>,
    /// Pitch L/N of the segment each joint belongs to, indexed by the child disk, m.
    pub pitch_m: Vec<f64>,
}

impl Layout {
    pub fn new(robot: &Robot) -> Self {
        let mut l = Layout {
            segment_start: Vec::new(),
            owner: vec![(0, 0)],
            height_m: vec![robot.segments[0].disk_height_m],
            radius_m: vec![robot.segments[0].disk_radius_m],
            pitch_m: vec![0.0],
        };
        for (i, seg) in robot.segments.iter().enumerate() {
            l.segment_start.push(l.owner.len() - 1);
            for j in 1..=seg.disks {
                l.owner.push((i + 1, j));
                l.height_m.push(seg.disk_height_m);
                l.radius_m.push(seg.disk_radius_m);
                l.pitch_m.push(seg.disk_pitch_m());
            }
        }
        l
    }

    pub fn n_disks(&self) -> usize {
        self.owner.len()
    }

    /// Global index of disk j of segment k (j = 0: its base disk).
    pub fn global(&self, segment: usize, disk: usize) -> usize {
        self.segment_start[segment - 1] + disk
    }
}

/// The built world and the handles that matter.
pub struct Built {
    pub world: PhysicsWorld,
    pub layout: Layout,
    pub bodies: Vec<RigidBodyHandle>,
    pub colliders: Vec<ColliderHandle>,
    /// `joints[g]` joins disk g − 1 to disk g (`joints[0]` is unused).
    pub joints: Vec<Option<MultibodyJointHandle>>,
    /// The skeleton each joint belongs to (src/sim/skeleton.rs).
    pub skeleton: Vec<Skeleton>,
    /// Bending and twist stiffness of each joint, N·m/rad.
    pub bending_k: Vec<f64>,
    pub twist_k: Vec<f64>,
}

pub fn build(robot: &Robot, config: &SimConfig) -> Result<Built, SimError> {
    let layout = Layout::new(robot);
    let mut world = PhysicsWorld::new();
    world.gravity = Vector::ZERO; // assumption A1: gravity is negligible at this scale
    let ip = &mut world.integration_parameters;
    ip.dt = config.dt_s;
    ip.num_solver_iterations = config.solver_iterations;
    // Millimetre-scale contacts in metres (docs/design.md: parry's tolerances are absolute).
    ip.length_unit = 1e-3;
    // Stiff contacts that correct penetration quickly: ~1 µm measured with these (docs/design.md).
    ip.normalized_max_corrective_velocity = config.contact_max_corrective_velocity;
    ip.contact_softness.natural_frequency = config.contact_frequency_hz;
    ip.static_contact_softness.natural_frequency = config.contact_frequency_hz;
    // Speculative contacts must reach as far as a disk moves in a step (0.02 × 1 mm by default).
    ip.normalized_prediction_distance = config.contact_prediction_m / ip.length_unit;

    let disk_groups = InteractionGroups::new(DISK_GROUP, !DISK_GROUP, InteractionTestMode::And);
    let mut bodies = Vec::with_capacity(layout.n_disks());
    let mut colliders = Vec::with_capacity(layout.n_disks());
    let mut z = 0.0;
    for g in 0..layout.n_disks() {
        z += layout.pitch_m[g];
        let mut body = if g == 0 {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
        }
        .translation(to_glam_vec(&Vec3::new(0.0, 0.0, z)));
        if g + 1 == layout.n_disks() && config.tip_payload_kg > 0.0 {
            // A solid sphere of the disk's radius at its centre: I = 2/5 m r².
            let m = config.tip_payload_kg;
            let r = layout.radius_m[g];
            body = body.additional_mass_properties(MassProperties::new(
                Vector::ZERO,
                m,
                Vector::splat(0.4 * m * r * r),
            ));
        }
        // parry's cylinder axis is +Y: turn it onto the disk's z axis.
        let collider = ColliderBuilder::cylinder(0.5 * layout.height_m[g], layout.radius_m[g])
            .rotation(Vector::new(std::f64::consts::FRAC_PI_2, 0.0, 0.0))
            .density(config.density_kg_m3)
            .collision_groups(disk_groups);
        let (b, c) = world.insert(body, collider);
        bodies.push(b);
        colliders.push(c);
    }

    let gaps = super::skeleton::insert_gap_joints(&mut world, robot, &layout, &bodies, config)?;
    Ok(Built {
        world,
        layout,
        bodies,
        colliders,
        joints: gaps.handles,
        skeleton: gaps.skeleton,
        bending_k: gaps.bending_k,
        twist_k: gaps.twist_k,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tip_payload_adds_its_mass_and_a_spheres_inertia_to_the_last_disk_only() {
        let robot = Robot::load(std::path::Path::new("scenes/robots/bajo2012.toml")).unwrap();
        let mut bare = build(&robot, &SimConfig::default()).unwrap();
        let mut loaded = build(
            &robot,
            &SimConfig {
                tip_payload_kg: 0.02,
                ..SimConfig::default()
            },
        )
        .unwrap();
        // Rapier folds a body's mass properties together in its first step.
        bare.world.step();
        loaded.world.step();
        let mass = |b: &Built, g: usize| b.world.bodies[b.bodies[g]].mass();
        let last = bare.layout.n_disks() - 1;
        let added_kg = mass(&loaded, last) - mass(&bare, last);
        assert!((added_kg - 0.02).abs() < 1e-12, "{added_kg}");
        for g in 1..last {
            assert_eq!(mass(&loaded, g), mass(&bare, g), "disk {g} unchanged");
        }
        // The disk alone: a steel cylinder, ρ π r² h.
        let seg = &robot.segments[2];
        let cylinder =
            7900.0 * std::f64::consts::PI * seg.disk_radius_m.powi(2) * seg.disk_height_m;
        assert!((mass(&bare, last) - cylinder).abs() < 1e-9 * cylinder.max(1.0));
        // A sphere's inertia is the same about every axis: it adds to each principal moment
        // (in whatever order Rapier lists them).
        let inertia = |b: &Built| {
            let i = b.world.bodies[b.bodies[last]]
                .mass_properties()
                .local_mprops
                .principal_inertia();
            let mut v = [i[0], i[1], i[2]];
            v.sort_by(f64::total_cmp);
            v
        };
        let added = 0.4 * 0.02 * seg.disk_radius_m.powi(2);
        let (i0, i1) = (inertia(&bare), inertia(&loaded));
        for axis in 0..3 {
            assert!(
                (i1[axis] - i0[axis] - added).abs() < 1e-3 * added,
                "moment {axis}: {} against {added}",
                i1[axis] - i0[axis]
            );
        }
    }

    proptest::proptest! {
        /// The patched Rapier's closed-form cylinder box (`shape_aabb`, vendor/rapier3d-f64
        /// AXODE.md) against parry's from six support points, at any pose: the same box to
        /// rounding (an ulp of the pose's scale and ten of the cylinder's), and it holds the
        /// support points, the cylinder's farthest points along each world axis.
        #[test]
        fn a_cylinders_box_in_closed_form_is_the_support_points_box(
            half_height in 1e-4f64..0.05,
            radius in 1e-4f64..0.05,
            axis in proptest::array::uniform3(-1.0f64..1.0),
            angle in -3.2f64..3.2,
            t in proptest::array::uniform3(-0.5f64..0.5),
        ) {
            use rapier3d_f64::math::{Pose, Rotation, Vector};
            use rapier3d_f64::parry::shape::{Cylinder, Shape, SupportMap};
            let axis = Vector::new(axis[0], axis[1], axis[2]);
            proptest::prop_assume!(axis.length() > 1e-3);
            let pos = Pose::from_parts(
                Vector::new(t[0], t[1], t[2]),
                Rotation::from_axis_angle(axis.normalize(), angle),
            );
            let c = Cylinder::new(half_height, radius);
            let closed = rapier3d_f64::geometry::shape_aabb(&c, &pos);
            let support = c.aabb(&pos);
            // Every coordinate is t ± extent with |t| ≤ 0.5: the two routes' final roundings
            // differ by at most an ulp of 0.5 + h + r, and their extents, each some ten
            // roundings of terms at most h and r (a rotation's entries, a square root, products),
            // by at most 10 ε (h + r). (Over 200 000 random cases the largest difference was
            // 0.97 ε (0.5 + h + r).)
            let tol = f64::EPSILON * (0.5 + half_height + radius)
                + 10.0 * f64::EPSILON * (half_height + radius);
            for d in 0..3 {
                let mut basis = [0.0; 3];
                basis[d] = 1.0;
                let e = Vector::from_array(basis);
                let (hi, lo) = (c.support_point(&pos, e), c.support_point(&pos, -e));
                proptest::prop_assert!((closed.maxs[d] - support.maxs[d]).abs() <= tol);
                proptest::prop_assert!((closed.mins[d] - support.mins[d]).abs() <= tol);
                proptest::prop_assert!(hi[d] <= closed.maxs[d] + tol && lo[d] >= closed.mins[d] - tol);
            }
            // Other shapes are parry's, bit for bit.
            let ball = rapier3d_f64::parry::shape::Ball::new(radius);
            proptest::prop_assert_eq!(
                rapier3d_f64::geometry::shape_aabb(&ball, &pos),
                ball.compute_aabb(&pos)
            );
        }
    }
}
