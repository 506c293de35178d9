//! The actuators' length servos and the forces their tensions put on the disks.

use super::{Geometry, Simulator};
use crate::math::Vec3;
use crate::robot::Drive;
use crate::sim::convert::to_glam_vec;
use crate::sim::line_friction::{line_loads, tensions_n};
use rapier3d_f64::math::Vector;
use rapier3d_f64::prelude::{RigidBodyHandle, RigidBodySet};

impl Simulator {
    /// Each actuator's length servo, and its tension acting on every disk along its path.
    ///
    /// The servo is proportional on the length error and, for push-pull backbones, integral on
    /// its differential part (the error minus the mean error of the segment's actuators); its
    /// tension saturates at the line's `max_tension_n` (a drive's limit; ±max for push-pull). The
    /// common mode of a
    /// segment's lengths is held only by the proportional gain: with the primary backbone
    /// incompressible it is statically indeterminate, and an integrator on it winds up a
    /// prestress that buckles the chain (measured: 13.6 N of compression on segment 1 at
    /// 45°, against a buckling load near k_gap/pitch ≈ 12 N).
    pub(super) fn apply_actuators(&mut self, geometry: &Geometry) {
        let dt = self.config.dt_s;
        let lengths = geometry.paths.lengths_m();
        self.lengths_m.clear();
        self.lengths_m.extend_from_slice(lengths);
        if let (Some(shadow), Some(c)) = (&self.shadow, self.config.actuation_yield) {
            // Compliant actuation: the tension free motion needs here (the shadow's, at the
            // shadow's length) plus a spring on how far this robot's path is from the
            // shadow's. In free motion the two robots are one, and the spring is slack.
            for (a, (tension, path)) in self.tension_n.iter_mut().zip(&self.paths).enumerate() {
                let t =
                    shadow.tension_n[a] + c * self.k_len[a] * (lengths[a] - shadow.lengths_m[a]);
                let max = path.max_tension_n;
                *tension = if path.drive == Drive::PullOnly {
                    t.max(0.0).min(max)
                } else {
                    t.clamp(-max, max)
                };
            }
            self.apply_tensions(geometry);
            return;
        }
        let errors: Vec<f64> = lengths
            .iter()
            .zip(&self.commanded_m)
            .map(|(l, c)| l - c)
            .collect();
        for (a, path) in self.paths.iter().enumerate() {
            let (sum, count) = self
                .paths
                .iter()
                .zip(&errors)
                .filter(|(p, _)| p.segment == path.segment)
                .fold((0.0, 0usize), |(s, n), (_, e)| (s + e, n + 1));
            let error = errors[a];
            // Tendons cannot push, so their common mode cannot wind up into compression of the
            // chain beyond what the pulling tendons hold: they integrate their own error.
            let integrated = match path.drive {
                Drive::PushPull => error - sum / count as f64,
                Drive::PullOnly => error,
            };
            let rate = self.previous_m[a].map_or(0.0, |p| (lengths[a] - p) / dt);
            self.previous_m[a] = Some(lengths[a]);
            let c = &self.config;
            let k_len = self.k_len[a];
            let candidate = self.integral_m_s[a] + integrated * dt;
            let mut tension = k_len
                * (c.actuator_gain * error
                    + c.actuator_integral_per_s * candidate
                    + c.actuator_damping_s * rate);
            let max = path.max_tension_n;
            if path.drive == Drive::PullOnly && tension < 0.0 {
                // A slack tendon: no force, and no wind-up while it is slack.
                tension = 0.0;
            } else if tension.abs() > max {
                // A saturated drive (a motor at its current limit): the most it gives, and no
                // wind-up while saturated, so that it lets go as soon as the error does.
                tension = max.copysign(tension);
            } else {
                self.integral_m_s[a] = candidate;
            }
            self.tension_n[a] = tension;
        }
        self.apply_tensions(geometry);
    }

    /// Each actuator's tension (`tension_n`, at the actuation unit) acting on every disk along
    /// its path: one tension along an ideal line, a tension per piece where the line has
    /// friction (`line_friction`).
    fn apply_tensions(&mut self, geometry: &Geometry) {
        let poses = &geometry.poses;
        let mut loads = Loads::new(&self.world.bodies, &self.bodies);
        let (presliding_m, dt_s) = (self.config.line_presliding_m, self.config.dt_s);
        for (a, ((path, &tension), friction)) in self
            .paths
            .iter()
            .zip(&self.tension_n)
            .zip(&mut self.friction)
            .enumerate()
        {
            if let Some(line) = friction {
                let bends = path.bends(&self.layout, poses);
                let speeds = line.state.slide(&bends.bends, presliding_m, dt_s);
                line.after_n = tensions_n(
                    tension,
                    &bends.bends,
                    &line.state.direction,
                    &speeds,
                    &line.coefficients,
                    path.drive == Drive::PullOnly,
                );
                if tension != 0.0 || line.after_n.iter().any(|t| *t != 0.0) {
                    for (g, force, point) in
                        line_loads(path, &self.layout, poses, &bends, tension, &line.after_n)
                    {
                        loads.add(g, force, point);
                    }
                }
                continue;
            }
            if tension == 0.0 {
                continue;
            }
            for p in geometry.paths.pieces(a) {
                loads.add(p.lower, tension * p.u, p.a);
                loads.add(p.upper, -tension * p.u, p.b);
            }
            if let Some(g) = path.tube_exit {
                // Out of the central tube: the tension also pulls the exit disk down the tube.
                let down = geometry.paths.z_axis(g);
                let point = poses[g].translation.vector;
                loads.add(g, -tension * down, point);
            }
        }
        loads.apply(&mut self.world.bodies, &self.bodies);
    }
}

/// The loads of one step on every disk, summed as Rapier's `add_force_at_point` sums them
/// (force, and torque `(point − centre of mass) × force`, in the order they come, zero forces
/// and the fixed base skipped), so that each disk is handed one force and one torque: the same
/// bits as a call per load, for a tenth of the calls.
pub(super) struct Loads {
    /// Per global disk: its centre of mass (world), `None` for the fixed base and any body that
    /// is not dynamic (Rapier ignores forces on them).
    com: Vec<Option<Vector>>,
    /// Per global disk: its force and torque so far, `None` while nothing acts on it.
    per_disk: Vec<Option<(Vector, Vector)>>,
}

impl Loads {
    /// No load yet on the disks `handles` (global order) of `bodies`.
    pub(super) fn new(bodies: &RigidBodySet, handles: &[RigidBodyHandle]) -> Self {
        let com = handles
            .iter()
            .enumerate()
            .map(|(g, h)| {
                let body = &bodies[*h];
                (g != 0 && body.is_dynamic()).then(|| body.center_of_mass())
            })
            .collect();
        Self {
            com,
            per_disk: vec![None; handles.len()],
        }
    }

    /// Force `f` at the world point `p` on disk g.
    pub(super) fn add(&mut self, g: usize, f: Vec3, p: Vec3) {
        let force = to_glam_vec(&f);
        let Some(com) = self.com[g] else {
            return; // the fixed base takes it
        };
        if force == Vector::ZERO {
            return;
        }
        let torque = (to_glam_vec(&p) - com).cross(force);
        let (sum_f, sum_t) = self.per_disk[g].get_or_insert((Vector::ZERO, Vector::ZERO));
        *sum_f += force;
        *sum_t += torque;
    }

    /// Hands each disk its summed force and torque (and wakes it, as every load would have).
    pub(super) fn apply(self, bodies: &mut RigidBodySet, handles: &[RigidBodyHandle]) {
        for (g, load) in self.per_disk.iter().enumerate() {
            let Some((force, torque)) = load else {
                continue;
            };
            let body = &mut bodies[handles[g]];
            body.add_force(*force, true);
            body.add_torque(*torque, true);
            body.wake_up(true);
        }
    }
}
