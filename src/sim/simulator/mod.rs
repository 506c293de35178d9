//! One loop drives the immutable robot and the mutable world: actuator servos, spring
//! re-anchoring, a Rapier step, health checks.

use super::actuation::{actuator_paths, calibrated_lengths_on_m, ActuatorPath, PathsAt};
use super::build::{build, Layout};
use super::config::{LineFriction, SimConfig};
use super::contacts::{touching, ContactTruth};
use super::convert::{to_glam_vec, to_na_iso, to_na_vec, to_rapier_pose};
use super::error::{Divergence, SimError};
use super::line_friction::{FrictionLine, LineCoefficients};
use super::obstacle::{Obstacle, ObstacleError, SoftCarrier};
use super::snapshot::{ActuatorState, Snapshot};
use crate::math::{so3_log, Iso3, Vec3};
use crate::robot::{Robot, Skeleton};
use crate::sample::{BaseJoints, Psi};
use rapier3d_f64::prelude::*;

#[cfg(test)]
mod geometry_tests;
mod servo;

/// A simulated robot.
pub struct Simulator {
    robot: Robot,
    config: SimConfig,
    world: PhysicsWorld,
    layout: Layout,
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<Option<MultibodyJointHandle>>,
    skeleton: Vec<Skeleton>,
    bending_k: Vec<f64>,
    twist_k: Vec<f64>,
    paths: Vec<ActuatorPath>,
    /// Each actuator's segment stiffness along it, (EI/L)/r², N/m: the servo gains' scale.
    k_len: Vec<f64>,
    commanded_m: Vec<f64>,
    /// The ψ `commanded_m` was worked out for (a held command is not worked out again).
    commanded_psi: Vec<Psi>,
    integral_m_s: Vec<f64>,
    previous_m: Vec<Option<f64>>,
    /// Each actuator's tension at the actuation unit (its proximal end), N.
    tension_n: Vec<f64>,
    /// Each actuator's friction along its path; `None` for an ideal line.
    friction: Vec<Option<FrictionLine>>,
    /// Each actuator's path length at the start of the last step, m.
    lengths_m: Vec<f64>,
    /// With compliant actuation: the same robot without obstacles, driven by the stiff servo
    /// with the same commands. Its tensions are what free motion needs.
    shadow: Option<Box<Simulator>>,
    actuation: bool,
    /// Collider of every disk (global index) and of every obstacle with its name.
    disk_colliders: Vec<ColliderHandle>,
    obstacles: Vec<(ColliderHandle, String)>,
    soft: Vec<SoftCarrier>,
    /// First time each segment touched an obstacle, s.
    first_contact_s: Vec<Option<f64>>,
    /// Persistent external torques on global disks, N·m (world frame).
    torques: Vec<(usize, Vec3)>,
    /// Each global disk's divergence bounds: angular speed (rad/s) and contact penetration
    /// (m), from its size and the step (see the constants below).
    max_rate_rad_s: Vec<f64>,
    max_penetration_m: Vec<f64>,
    /// The commanded base joints (zero for a fixed base).
    base: BaseJoints,
    t_s: f64,
    /// The disks' poses as the last step left them and the paths at them (`Geometry`).
    geometry: Geometry,
}

/// The disks' poses at some instant, as Rapier holds them and converted, and the actuators'
/// paths at them: what the end of a step works out, a snapshot and the next step's servo read.
/// Current only while every body is where `rapier` says (`Simulator::is_current`).
#[derive(Debug, Clone, Default)]
struct Geometry {
    rapier: Vec<Pose>,
    poses: Vec<Iso3>,
    paths: PathsAt,
}

/// A joint whose two halves drift apart by more than this has left the multibody's
/// constraint, m (a reduced-coordinate joint holds them together to rounding). Ball joints and
/// SCD revolutes alike sit at the middle of the gap, half a pitch from each disk.
const MAX_JOINT_SEPARATION_M: f64 = 1e-6;

/// The most a disk may turn in one step, rad: an integrator that turns a body by more than a
/// radian per step no longer follows its rotation (docs/physics.md, "Divergence").
const MAX_TURN_PER_STEP_RAD: f64 = 1.0;

/// The deepest a disk may sink into an obstacle, in disk diameters: at that depth no part of
/// the disk is outside, whichever way it touches, and the contact has no outside left to push
/// it back to. The contact tests accept 0.05 mm; the shipped scenes reach 2.8 mm (Kastner's
/// wall, X+, at speed 2.5: the servo keeps pushing the tip disk into the wall), 0.35 of a
/// bajo2012 disk's 8 mm (docs/physics.md, "Divergence").
const MAX_PENETRATION_OF_DIAMETER: f64 = 1.0;

impl Simulator {
    /// The robot straight, its actuators holding the straight lengths.
    pub fn new(robot: &Robot, config: SimConfig) -> Result<Self, SimError> {
        validate(&config)?;
        let built = build(robot, &config)?;
        let paths = actuator_paths(robot, &built.layout);
        let straight: Vec<Psi> = robot
            .segments
            .iter()
            .map(|_| Psi {
                theta_l: crate::math::THETA_0,
                delta: 0.0,
            })
            .collect();
        let commanded_m = calibrated_lengths_on_m(robot, &built.layout, &paths, &straight);
        let commanded_psi = straight;
        let n = paths.len();
        let shadow = match config.actuation_yield {
            Some(_) => Some(Box::new(Simulator::new(
                robot,
                SimConfig {
                    actuation_yield: None,
                    ..config.clone()
                },
            )?)),
            None => None,
        };
        let k_len = paths
            .iter()
            .map(|p| {
                let seg = &robot.segments[p.segment - 1];
                seg.bending_stiffness_n_m2 / seg.length_m / (p.radius_m() * p.radius_m())
            })
            .collect();
        let friction = paths
            .iter()
            .map(|p| FrictionLine::new(p, line_coefficients(robot, &config, p.segment)))
            .collect();
        // No point of a disk moves faster than the speed bound (its rim: ω·r), and no disk
        // turns more than MAX_TURN_PER_STEP_RAD per step.
        let max_rate_rad_s = built
            .layout
            .radius_m
            .iter()
            .map(|r| (config.max_speed_m_s / r).min(MAX_TURN_PER_STEP_RAD / config.dt_s))
            .collect();
        let max_penetration_m = built
            .layout
            .radius_m
            .iter()
            .map(|r| MAX_PENETRATION_OF_DIAMETER * 2.0 * r)
            .collect();
        Ok(Self {
            robot: robot.clone(),
            config,
            world: built.world,
            layout: built.layout,
            bodies: built.bodies,
            joints: built.joints,
            skeleton: built.skeleton,
            bending_k: built.bending_k,
            twist_k: built.twist_k,
            paths,
            k_len,
            commanded_m,
            commanded_psi,
            integral_m_s: vec![0.0; n],
            previous_m: vec![None; n],
            tension_n: vec![0.0; n],
            friction,
            lengths_m: vec![0.0; n],
            shadow,
            actuation: true,
            disk_colliders: built.colliders,
            obstacles: Vec::new(),
            soft: Vec::new(),
            first_contact_s: vec![None; robot.n_segments()],
            torques: Vec::new(),
            max_rate_rad_s,
            max_penetration_m,
            base: BaseJoints::default(),
            t_s: 0.0,
            geometry: Geometry::default(),
        })
    }

    pub fn t_s(&self) -> f64 {
        self.t_s
    }

    /// A copy whose steps continue bit for bit as this simulator's would: the same bodies,
    /// joints, contacts and their warm starts, servo state and clock. Rapier's pipelines are
    /// workspaces that every step overwrites, so the copy starts fresh ones. This is what lets
    /// the trials of one scene share its pre-roll (`run::preroll`), tested against a pre-roll
    /// of their own in `tests/sim.rs`.
    pub fn fork(&self) -> Simulator {
        let w = &self.world;
        let world = PhysicsWorld {
            gravity: w.gravity,
            integration_parameters: w.integration_parameters,
            physics_pipeline: PhysicsPipeline::new(),
            collision_pipeline: CollisionPipeline::new(),
            islands: w.islands.clone(),
            broad_phase: w.broad_phase.clone(),
            narrow_phase: w.narrow_phase.clone(),
            bodies: w.bodies.clone(),
            colliders: w.colliders.clone(),
            impulse_joints: w.impulse_joints.clone(),
            multibody_joints: w.multibody_joints.clone(),
            soft_bodies: w.soft_bodies.clone(),
            ccd_solver: w.ccd_solver.clone(),
        };
        Simulator {
            robot: self.robot.clone(),
            config: self.config.clone(),
            world,
            layout: self.layout.clone(),
            bodies: self.bodies.clone(),
            joints: self.joints.clone(),
            skeleton: self.skeleton.clone(),
            bending_k: self.bending_k.clone(),
            twist_k: self.twist_k.clone(),
            paths: self.paths.clone(),
            k_len: self.k_len.clone(),
            commanded_m: self.commanded_m.clone(),
            commanded_psi: self.commanded_psi.clone(),
            integral_m_s: self.integral_m_s.clone(),
            previous_m: self.previous_m.clone(),
            tension_n: self.tension_n.clone(),
            friction: self.friction.clone(),
            lengths_m: self.lengths_m.clone(),
            shadow: self.shadow.as_ref().map(|s| Box::new(s.fork())),
            actuation: self.actuation,
            disk_colliders: self.disk_colliders.clone(),
            obstacles: self.obstacles.clone(),
            soft: self.soft.clone(),
            first_contact_s: self.first_contact_s.clone(),
            torques: self.torques.clone(),
            max_rate_rad_s: self.max_rate_rad_s.clone(),
            max_penetration_m: self.max_penetration_m.clone(),
            base: self.base,
            t_s: self.t_s,
            geometry: self.geometry.clone(),
        }
    }

    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Commands the actuators to the calibrated lengths of ψ (one per segment).
    pub fn set_command(&mut self, psi: &[Psi]) -> Result<(), SimError> {
        if psi.len() != self.robot.n_segments() {
            return Err(SimError::CommandShape {
                got: psi.len(),
                expected: self.robot.n_segments(),
            });
        }
        if psi != self.commanded_psi.as_slice() {
            self.commanded_m = calibrated_lengths_on_m(&self.robot, &self.layout, &self.paths, psi);
            self.commanded_psi.clear();
            self.commanded_psi.extend_from_slice(psi);
        }
        if let Some(shadow) = &mut self.shadow {
            shadow.set_command(psi)?;
        }
        Ok(())
    }

    /// Commands the base joints (insertion d, roll φ; seed 001's Section III-C). The base disk
    /// is the root of the chain's multibody; once commanded away from zero it is a kinematic
    /// body placed at Tz(d)·Rz(φ) before every step, and the chain moves with it
    /// (docs/physics.md, "Base joints").
    ///
    /// # Errors
    /// [`SimError::BaseCommand`] for joints the robot's `[base]` does not have or out of its
    /// range (a robot without `[base]` takes only zero).
    pub fn set_base(&mut self, base: &BaseJoints) -> Result<(), SimError> {
        let admitted = match &self.robot.base {
            Some(spec) => spec.admits(base),
            None => *base == BaseJoints::default(),
        };
        if !admitted {
            return Err(SimError::BaseCommand {
                insertion_m: base.insertion_m,
                roll_rad: base.roll_rad,
            });
        }
        if *base != BaseJoints::default() {
            // The base becomes the multibody's kinematic root the first time it leaves zero. Until
            // then it is the fixed body every robot has: a kinematic root that stays put still
            // changes Rapier's islands and so the bits of a fixed-base run (measured on
            // desectbot-contact: μ_1's peak 29.9 mm → 31.4 mm).
            let body = &mut self.world.bodies[self.bodies[0]];
            if body.body_type() != RigidBodyType::KinematicPositionBased {
                body.set_body_type(RigidBodyType::KinematicPositionBased, true);
            }
        }
        self.base = *base;
        if let Some(shadow) = &mut self.shadow {
            shadow.set_base(base)?;
        }
        Ok(())
    }

    /// The commanded base joints.
    pub fn base(&self) -> BaseJoints {
        self.base
    }

    /// Adds a fixed or compliant obstacle.
    pub fn add_obstacle(&mut self, obstacle: &Obstacle) -> Result<(), ObstacleError> {
        if self.obstacles.iter().any(|(_, n)| *n == obstacle.name) {
            return Err(ObstacleError::Invalid {
                name: obstacle.name.clone(),
                message: "two obstacles have this name".into(),
            });
        }
        let (handle, soft) = obstacle.insert(&mut self.world, self.config.dt_s)?;
        self.obstacles.push((handle, obstacle.name.clone()));
        self.soft.extend(soft);
        Ok(())
    }

    /// How far each compliant obstacle has been pushed from its placement, m (in the order
    /// they were added).
    pub fn soft_displacements_m(&self) -> Vec<f64> {
        self.soft
            .iter()
            .map(|s| s.displacement_m(&self.world))
            .collect()
    }

    /// First instant each segment touched an obstacle (index k − 1), s.
    pub fn first_contact_s(&self) -> &[Option<f64>] {
        &self.first_contact_s
    }

    /// The touching contacts now.
    pub fn contacts(&self) -> Vec<ContactTruth> {
        let fresh;
        let poses = if self.is_current(&self.geometry) {
            &self.geometry.poses
        } else {
            fresh = self.poses();
            &fresh
        };
        let disk_of = |c: ColliderHandle| self.disk_colliders.iter().position(|&d| d == c);
        let obstacle_of = |c: ColliderHandle| {
            self.obstacles
                .iter()
                .find(|(h, _)| *h == c)
                .map(|(_, n)| n.clone())
        };
        touching(
            &self.world,
            &self.layout,
            &disk_of,
            &obstacle_of,
            poses,
            self.config.dt_s,
        )
    }

    /// Switches every actuator off (tests of the bare elastic chain) or on.
    pub fn set_actuation(&mut self, enabled: bool) {
        self.actuation = enabled;
    }

    /// A persistent external torque (world frame, N·m) on disk j of segment k.
    pub fn apply_torque(&mut self, segment: usize, disk: usize, torque: Vec3) {
        self.torques
            .push((self.layout.global(segment, disk), torque));
    }

    fn poses(&self) -> Vec<Iso3> {
        self.bodies
            .iter()
            .map(|h| to_na_iso(self.world.bodies[*h].position()))
            .collect()
    }

    /// Whether every body is where `geometry` has it (bit for bit).
    fn is_current(&self, geometry: &Geometry) -> bool {
        geometry.rapier.len() == self.bodies.len()
            && self
                .bodies
                .iter()
                .zip(&geometry.rapier)
                .all(|(h, p)| self.world.bodies[*h].position() == p)
    }

    /// Works `geometry` out at the bodies' poses now (reusing its buffers).
    fn refresh(&self, geometry: &mut Geometry) {
        geometry.rapier.clear();
        geometry.rapier.extend(
            self.bodies
                .iter()
                .map(|h| *self.world.bodies[*h].position()),
        );
        geometry.poses.clear();
        geometry.poses.extend(geometry.rapier.iter().map(to_na_iso));
        geometry
            .paths
            .update(&self.paths, &self.layout, &geometry.poses);
    }

    /// Advances one physics step.
    pub fn step(&mut self) -> Result<(), SimError> {
        if let Some(shadow) = &mut self.shadow {
            shadow.step()?;
        }
        let mut geometry = std::mem::take(&mut self.geometry);
        if !self.is_current(&geometry) {
            self.refresh(&mut geometry);
        }
        for &h in &self.bodies[1..] {
            let body = &mut self.world.bodies[h];
            body.reset_forces(false);
            body.reset_torques(false);
        }
        self.reanchor_springs();
        if self.actuation {
            self.apply_actuators(&geometry);
        }
        for s in &self.soft {
            s.apply(&mut self.world, self.config.dt_s);
        }
        for &(g, torque) in &self.torques {
            self.world.bodies[self.bodies[g]].add_torque(to_glam_vec(&torque), true);
        }
        if self.world.bodies[self.bodies[0]].is_kinematic() {
            // Placed before the step, so that the step's forward kinematics starts the chain
            // from it and the base and disk 1 stay joined.
            let pose = to_rapier_pose(&self.base.pose());
            self.world.bodies[self.bodies[0]].set_position(pose, true);
        }
        self.world.step();
        self.t_s += self.config.dt_s;
        self.refresh(&mut geometry);
        self.geometry = geometry;
        self.check_health()?;
        if !self.obstacles.is_empty() {
            let contacts = self.contacts();
            self.check_penetration(&contacts)?;
            for c in contacts {
                let first = &mut self.first_contact_s[c.segment - 1];
                if first.is_none() {
                    *first = Some(self.t_s);
                }
            }
        }
        Ok(())
    }

    /// Runs until `t_s` (at least one step when it lies ahead).
    pub fn run_until(&mut self, t_s: f64) -> Result<(), SimError> {
        while self.t_s + 0.5 * self.config.dt_s < t_s {
            self.step()?;
        }
        Ok(())
    }

    /// The ball joint's coordinates integrate angular velocity, so a spring on them drifts once
    /// the bending plane turns (docs/design.md). Each step the rest value is moved so that the spring
    /// acts on the true rotation of the joint: rest = coordinate − log(R_joint). An SCD revolute's
    /// coordinate is its angle, so its spring stays where the build put it.
    fn reanchor_springs(&mut self) {
        for g in 1..self.joints.len() {
            let (Some(handle), Skeleton::Ball) = (self.joints[g], self.skeleton[g]) else {
                continue;
            };
            let Some((mb, link_id)) = self.world.multibody_joints.get_mut(handle) else {
                continue;
            };
            let Some(link) = mb.link_mut(link_id) else {
                continue;
            };
            let phi = link.joint.joint_rot().to_scaled_axis();
            let coords = link.joint.coords();
            for axis in 0..3 {
                let k = if axis == 2 {
                    self.twist_k[g]
                } else {
                    self.bending_k[g]
                };
                link.joint
                    .set_spring(3 + axis, k, coords[3 + axis] - phi[axis]);
            }
        }
    }

    /// Every disk after a step: a finite pose, a speed and an angular speed within their
    /// bounds, its joint closed. O(disks), with no allocation beyond the poses; the first
    /// disk that fails names the step's divergence.
    fn check_health(&self) -> Result<(), SimError> {
        let poses = &self.geometry.poses;
        let diverged = |g: usize, cause: Divergence| {
            let (segment, disk) = self.layout.owner[g];
            Err(SimError::Diverged {
                t_s: self.t_s,
                segment,
                disk,
                cause,
            })
        };
        for g in 1..self.bodies.len() {
            let body = &self.world.bodies[self.bodies[g]];
            let pose = &poses[g];
            if !pose.translation.vector.iter().all(|x| x.is_finite())
                || !pose.rotation.coords.iter().all(|x| x.is_finite())
            {
                return diverged(g, Divergence::NonFinite { quantity: "pose" });
            }
            let speed = to_na_vec(body.linvel()).norm();
            if !speed.is_finite() || speed > self.config.max_speed_m_s {
                return diverged(
                    g,
                    Divergence::Speed {
                        speed_m_s: speed,
                        bound_m_s: self.config.max_speed_m_s,
                    },
                );
            }
            let rate = to_na_vec(body.angvel()).norm();
            if !rate.is_finite() || rate > self.max_rate_rad_s[g] {
                return diverged(
                    g,
                    Divergence::AngularSpeed {
                        rate_rad_s: rate,
                        bound_rad_s: self.max_rate_rad_s[g],
                    },
                );
            }
            let half = 0.5 * self.layout.pitch_m[g];
            let below = poses[g - 1] * nalgebra::Point3::new(0.0, 0.0, half);
            let above = pose * nalgebra::Point3::new(0.0, 0.0, -half);
            let separation = (below - above).norm();
            if separation > MAX_JOINT_SEPARATION_M {
                return diverged(
                    g,
                    Divergence::JointSeparated {
                        separation_m: separation,
                        bound_m: MAX_JOINT_SEPARATION_M,
                    },
                );
            }
        }
        Ok(())
    }

    /// Every touching contact within its disk's penetration bound (O(contacts)).
    fn check_penetration(&self, contacts: &[ContactTruth]) -> Result<(), SimError> {
        for c in contacts {
            let bound_m = self.max_penetration_m[self.layout.global(c.segment, c.disk)];
            let depth_m = -c.distance_m;
            if depth_m.is_nan() || depth_m > bound_m {
                return Err(SimError::Diverged {
                    t_s: self.t_s,
                    segment: c.segment,
                    disk: c.disk,
                    cause: Divergence::Penetration {
                        obstacle: c.obstacle.clone(),
                        depth_m,
                        bound_m,
                    },
                });
            }
        }
        Ok(())
    }

    /// The state now.
    pub fn snapshot(&self) -> Snapshot {
        let fresh;
        let geometry = if self.is_current(&self.geometry) {
            &self.geometry
        } else {
            let mut g = Geometry::default();
            self.refresh(&mut g);
            fresh = g;
            &fresh
        };
        let poses = &geometry.poses;
        let disks = (1..=self.robot.n_segments())
            .map(|k| {
                let n = self.robot.segments[k - 1].disks;
                (0..=n).map(|j| poses[self.layout.global(k, j)]).collect()
            })
            .collect();
        let actuators = self
            .paths
            .iter()
            .enumerate()
            .map(|(a, p)| ActuatorState {
                segment: p.segment,
                index: p.index,
                commanded_m: self.commanded_m[a],
                length_m: geometry.paths.lengths_m()[a],
                tension_n: self.tension_n[a],
            })
            .collect();
        Snapshot {
            t_s: self.t_s,
            disks,
            actuators,
            contacts: if self.obstacles.is_empty() {
                Vec::new()
            } else {
                self.contacts()
            },
        }
    }

    /// The tension each piece of actuator `a`'s path carries now (in `snapshot().actuators`
    /// order; pieces bottom to top), N. An ideal line carries its unit tension in every piece;
    /// with line friction the tension changes at every bend. Simulator truth, for tests of the
    /// line model: no method sees it.
    pub fn piece_tensions_n(&self, a: usize) -> Vec<f64> {
        let pieces = self.paths[a].disks.len() - 1;
        match &self.friction[a] {
            Some(line) if !line.after_n.is_empty() => {
                let tube = self.paths[a].tube_exit.unwrap_or(0);
                line.after_n[tube..tube + pieces].to_vec()
            }
            _ => vec![self.tension_n[a]; pieces],
        }
    }

    /// Bending angle of every gap of every segment (the rotation between consecutive disks
    /// without its twist about the disk axis), rad.
    pub fn gap_angles_rad(&self) -> Vec<Vec<f64>> {
        gap_angles_rad(&self.snapshot())
    }
}

/// Bending angles of every gap from a snapshot's disk poses, rad.
pub fn gap_angles_rad(snapshot: &Snapshot) -> Vec<Vec<f64>> {
    snapshot
        .disks
        .iter()
        .map(|seg| {
            seg.windows(2)
                .map(|w| {
                    let rel = w[0].rotation.inverse() * w[1].rotation;
                    let phi = so3_log(&rel.to_rotation_matrix().into_inner());
                    phi.xy().norm()
                })
                .collect()
        })
        .collect()
}

/// The friction coefficients of the lines of segment k under `config`.
fn line_coefficients(robot: &Robot, config: &SimConfig, segment: usize) -> LineCoefficients {
    let a = &robot.segments[segment - 1].actuation;
    match config.line_friction {
        LineFriction::Off => LineCoefficients {
            coulomb: 0.0,
            viscous_n_s_m: 0.0,
        },
        LineFriction::Robot => LineCoefficients {
            coulomb: a.line_friction,
            viscous_n_s_m: a.line_viscous_n_s_m,
        },
        LineFriction::Coulomb(mu) => LineCoefficients {
            coulomb: mu,
            viscous_n_s_m: a.line_viscous_n_s_m,
        },
    }
}

fn validate(c: &SimConfig) -> Result<(), SimError> {
    let positive = [
        ("dt_s", c.dt_s),
        ("density_kg_m3", c.density_kg_m3),
        ("twist_stiffness_factor", c.twist_stiffness_factor),
        ("max_speed_m_s", c.max_speed_m_s),
        ("line_presliding_m", c.line_presliding_m),
    ];
    for (field, v) in positive {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::Config {
                field,
                message: format!("must be positive and finite, got {v}"),
            });
        }
    }
    let non_negative = [
        ("actuator_gain", c.actuator_gain),
        ("actuator_integral_per_s", c.actuator_integral_per_s),
        ("actuator_damping_s", c.actuator_damping_s),
        ("gap_damping_s", c.gap_damping_s),
        ("armature_time_s", c.armature_time_s),
    ];
    for (field, v) in non_negative {
        if !(v.is_finite() && v >= 0.0) {
            return Err(SimError::Config {
                field,
                message: format!("must be finite and ≥ 0, got {v}"),
            });
        }
    }
    if let Some(v) = c.actuation_yield {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::Config {
                field: "actuation_yield",
                message: format!("must be positive and finite, got {v}"),
            });
        }
    }
    if let LineFriction::Coulomb(mu) = c.line_friction {
        if !(0.0..=1.0).contains(&mu) {
            return Err(SimError::Config {
                field: "line_friction",
                message: format!("a Coulomb coefficient must be in [0, 1], got {mu}"),
            });
        }
    }
    if !(1..=MAX_SOLVER_ITERATIONS).contains(&c.solver_iterations) {
        return Err(SimError::Config {
            field: "solver_iterations",
            message: format!(
                "must be from 1 to {MAX_SOLVER_ITERATIONS}, got {}",
                c.solver_iterations
            ),
        });
    }
    if c.dt_s < MIN_DT_S {
        return Err(SimError::Config {
            field: "dt_s",
            message: format!(
                "must be at least {MIN_DT_S} s (a trial's steps grow as 1/dt_s: the accuracy \
                 tests pass at 2 ms and the default is 10 ms), got {}",
                c.dt_s
            ),
        });
    }
    Ok(())
}

/// The shortest step a run may ask for, s: 20× finer than the finest accuracy test's, and
/// already 100 steps per step of the default (a trial of minutes).
const MIN_DT_S: f64 = 1e-4;

/// The most solver iterations a run may ask for: each costs nearly a step (docs/physics.md,
/// "Speed"), Rapier's own default is 4.
const MAX_SOLVER_ITERATIONS: usize = 100;

/// What of `robot` the simulator does not model and so ignores, one sentence each, for the
/// caller to warn about (an option that silently does nothing is a bug): the gap limit of a
/// ball-joint segment (an SCD segment's joints stop there).
pub fn ignored_by_simulator(robot: &Robot) -> Vec<String> {
    robot
        .segments
        .iter()
        .enumerate()
        .filter(|(_, s)| s.skeleton == Skeleton::Ball)
        .filter_map(|(i, s)| {
            s.gap_limit_rad.map(|limit| {
                format!(
                    "robot {}: segment[{}].gap_limit_deg = {:.1}° is not simulated (the disks are \
                     joined by ball joints without stops; skeleton = \"scd\" has stops) and is \
                     ignored",
                    robot.name,
                    i + 1,
                    limit.to_degrees()
                )
            })
        })
        .collect()
}

#[cfg(test)]
mod ignored_tests {
    use super::ignored_by_simulator;
    use crate::robot::{Robot, Skeleton};

    #[test]
    fn a_gap_limit_is_named_as_not_simulated_on_ball_joints_only() {
        let load = |name: &str| {
            Robot::load(format!("scenes/robots/{name}.toml").as_ref()).expect("shipped robot")
        };
        assert!(ignored_by_simulator(&load("bajo2012")).is_empty());
        // DESectBot's SCD joints stop at its gap limit.
        let mut desectbot = load("desectbot");
        assert!(ignored_by_simulator(&desectbot).is_empty());
        desectbot.segments[1].skeleton = Skeleton::Ball;
        let warnings = ignored_by_simulator(&desectbot);
        assert_eq!(warnings.len(), 1, "{warnings:?}");
        assert!(
            warnings[0].contains("segment[2].gap_limit_deg = 16.0°"),
            "{warnings:?}"
        );
    }
}
