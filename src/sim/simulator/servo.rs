//! The actuators' length servos and the forces their tensions put on the disks.

use super::Simulator;
use crate::math::{Iso3, Vec3};
use crate::robot::Drive;
use crate::sim::actuation::chord;
use crate::sim::convert::to_glam_vec;
use crate::sim::line_friction::{line_loads, tensions_n};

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
    pub(super) fn apply_actuators(&mut self, poses: &[Iso3]) {
        let dt = self.config.dt_s;
        let lengths: Vec<f64> = self
            .paths
            .iter()
            .map(|p| p.length_m(&self.layout, poses))
            .collect();
        self.lengths_m.clone_from(&lengths);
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
            self.apply_tensions(poses);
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
        self.apply_tensions(poses);
    }

    /// Each actuator's tension (`tension_n`, at the actuation unit) acting on every disk along
    /// its path: one tension along an ideal line, a tension per piece where the line has
    /// friction (`line_friction`).
    fn apply_tensions(&mut self, poses: &[Iso3]) {
        let mut loads: Vec<(usize, Vec3, Vec3)> = Vec::new();
        let (presliding_m, dt_s) = (self.config.line_presliding_m, self.config.dt_s);
        for ((path, &tension), friction) in self
            .paths
            .iter()
            .zip(&self.tension_n)
            .zip(&mut self.friction)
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
                    loads.extend(line_loads(
                        path,
                        &self.layout,
                        poses,
                        &bends,
                        tension,
                        &line.after_n,
                    ));
                }
                continue;
            }
            if tension == 0.0 {
                continue;
            }
            for (lower, a_pt, upper, b_pt) in path.pieces(&self.layout, poses) {
                let (u, _) = chord(poses, lower, a_pt, upper, b_pt);
                loads.push((lower, tension * u, a_pt));
                loads.push((upper, -tension * u, b_pt));
            }
            if let Some(g) = path.tube_exit {
                // Out of the central tube: the tension also pulls the exit disk down the tube.
                let down = poses[g].rotation * Vec3::z();
                loads.push((g, -tension * down, poses[g].translation.vector));
            }
        }
        for (g, force, point) in loads {
            self.push(g, force, point);
        }
    }

    fn push(&mut self, g: usize, force: Vec3, point: Vec3) {
        if g == 0 {
            return; // the fixed base takes it
        }
        self.world.bodies[self.bodies[g]].add_force_at_point(
            to_glam_vec(&force),
            to_glam_vec(&point),
            true,
        );
    }
}
