//! Closed-loop task-space control (seed 001, Sections III-D and IV-A): the tip target moves
//! along a path, and every servo cycle damped-least-squares inverse kinematics (eqs 8–10,
//! λ = 0.15) turns the tip's error into a change of the whole configuration
//! ψ = [d, φ, θ_L1, δ1, …]; the actuation unit then turns ψ into tendon lengths (the simulated
//! unit's calibrated lengths, as for every other controller).
//!
//! **What it reads.** Only what the robot's computer has: the tip sensor's samples as the
//! tracker delivers them (with latency, noise and dropouts, after the sensor guard), its own
//! commands, and the robot file. Never the simulator.
//!
//! **The cycle.** At t_k = k·T (T = 40 ms, the seed's servo cycle, longer than the EM tracker's
//! 25 Hz period) the controller takes the newest delivered tip position P_a, acquired at
//! t_a < t_k. The paper compares the target with the forward kinematics of the commanded ψ;
//! closing the loop on the sensor instead leaves the sample one cycle or more old, and a
//! full-step update on a position that old oscillates (with one cycle of delay, the loop
//! x_{k+1} = x_k + (r − x_{k−1}) has its poles on the unit circle). The sample is therefore
//! brought forward by the model's motion since it was taken:
//! P̂ = P_a + FK(ψ(t_k)) − FK(ψ(t_a)), a Smith predictor that uses only the commands. With no
//! sample yet, P̂ = FK(ψ(t_k)). Then dP = P_d(t_k + T) − P̂ (eq 8), dψ = J⁺·dP with
//! J⁺ = Jᵀ(JJᵀ + λI)⁻¹ (eqs 9–10) with dP clamped to [`MAX_STEP_MM`] (the linear model's reach),
//! ψ_{k+1} = ψ_k + dψ within the joints' limits, and the command
//! ramps linearly from ψ_k to ψ_{k+1} over the cycle (a motor controller interpolates between
//! set points), so the commanded ψ̇ is dψ/T.
//!
//! **Units of λ.** J's rows are in mm (the paper's unit) and its columns per rad for the angles,
//! so λ = 0.15 mm² damps only near a singularity (JJᵀ is of order 100–1000 mm² elsewhere). In
//! metres the same λ would swamp JJᵀ (~1e-4 m²) and make the update a tiny gradient step.
//!
//! **The insertion in arm lengths.** ψ mixes a length (d) with angles, and DLS takes the
//! smallest step in ψ's own units, so the unit of d decides how a tip error is shared. Per mm of
//! d the tip moves 1 mm along the arm's axis, per rad of a bend by about the arm's length (tens
//! of mm): with d in mm an error along the axis is cheapest as a bend, and a bend that barely
//! moves the tip there becomes J's smallest singular value (2–3 mm/rad on desectbot-square).
//! A tenth of a mm of error along it swings the bends by degrees in one cycle, and on the
//! simulated robot, whose response along that direction is not the model's, the swing alternated
//! from cycle to cycle and grew (the square's distal bend between 17° and 37° every 40 ms; on
//! the SCD skeleton tip errors of up to 23 mm and lurches the guard took for faults). d's column is
//! therefore taken per arm length L (the segments' summed length): a unit of d and a radian of
//! bending then move the tip by about as much, and the axis error goes to the insertion, which
//! moves the tip there directly. It is weighted least squares, dψ = W⁻¹Jᵀ(JW⁻¹Jᵀ + λI)⁻¹dP with
//! W = diag(1/L², 1, …) in mm and rad (tested), and it changes nothing for a robot without
//! insertion (its column is zero).
//!
//! **Limits.** Each segment's bending |θ0 − θ_L| stays within its skeleton's reach (π/2 where
//! the robot gives no gap limit): N_k × the gap limit for ball joints, whose every gap bends in
//! the plane δ, and N_k/2 × the gap limit for SCD disks, half of whose gaps bend about each axis
//! (±64° for DESectBot's 8 disks, the seed's four joint groups of ±16°: the reach in the
//! principal planes, the least of any δ); the insertion within the robot's `[base]
//! insertion_mm`. A joint the robot lacks keeps its column zeroed, so DLS never moves it.

use std::collections::VecDeque;

use nalgebra::{DMatrix, DVector, Matrix3};

use crate::kinematics::{tip_in_world, tip_position_jacobian, BASE_COLUMNS};
use crate::math::{Iso3, Vec3, THETA_0};
use crate::robot::{Robot, Skeleton};
use crate::sample::{BaseJoints, BaseRates, Psi, PsiDot, Sample};

/// λ of eq (10), mm² (the seed's 0.15).
pub const DEFAULT_LAMBDA_MM2: f64 = 0.15;
/// The seed's servo cycle, s (Section IV-A).
pub const DEFAULT_SERVO_PERIOD_S: f64 = 0.04;
/// Commands older than this are forgotten, s: longer than any tracker latency plus a dropout
/// burst the guard lets through.
const HISTORY_S: f64 = 2.0;
/// The largest tip error one cycle corrects, mm (chosen): eq (8) is a first-order model, and a
/// step of several mm at once leaves the region where it holds (a 5.4 mm step corrected at once
/// overshot to 7.7 mm on the model itself); 1 mm per 40 ms cycle is 25 mm/s, five times the
/// seed's paths' speed. Clamping the error is Buss's "clamped DLS".
pub const MAX_STEP_MM: f64 = 1.0;
/// A segment's largest bending where the robot gives no gap limit, rad.
const UNLIMITED_BEND_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// The controller's parameters.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct DlsGains {
    /// λ of eq (10), mm² (> 0).
    pub lambda_mm2: f64,
    /// Servo cycle T, s (> 0).
    pub servo_period_s: f64,
}

impl Default for DlsGains {
    fn default() -> Self {
        Self {
            lambda_mm2: DEFAULT_LAMBDA_MM2,
            servo_period_s: DEFAULT_SERVO_PERIOD_S,
        }
    }
}

/// A task-space trajectory (`kind = "task-space"`): the robot starts at `psi_start` with its
/// base at `base_start`, and the tip target moves through `points`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TaskPath {
    pub psi_start: Vec<Psi>,
    pub base_start: BaseJoints,
    /// `(t_s, target)`: the tip sensor's target in {W}, m; times ≥ 0 and strictly increasing,
    /// at least one. The target moves linearly between points and holds before the first and
    /// after the last.
    pub points: Vec<(f64, Vec3)>,
    pub gains: DlsGains,
}

impl TaskPath {
    /// The seed's eq (15) error of a tip at `p` (in {W}, m) at `t_s`: its distance from the
    /// target in the x–y plane the paths are drawn in, mm.
    pub fn error_mm(&self, t_s: f64, p: &Vec3) -> f64 {
        (p - self.target_at(t_s)).xy().norm() * 1e3
    }

    /// The target at `t_s`, m.
    pub fn target_at(&self, t_s: f64) -> Vec3 {
        let (Some(first), Some(last)) = (self.points.first(), self.points.last()) else {
            return Vec3::zeros();
        };
        if t_s.is_nan() || t_s <= first.0 {
            return first.1;
        }
        if t_s >= last.0 {
            return last.1;
        }
        let i = self.points.partition_point(|(t, _)| *t <= t_s) - 1;
        let ((t0, p0), (t1, p1)) = (self.points[i], self.points[i + 1]);
        p0 + (p1 - p0) * ((t_s - t0) / (t1 - t0))
    }

    /// When the target stops, s.
    pub fn end_s(&self) -> f64 {
        self.points.last().map_or(0.0, |(t, _)| *t)
    }
}

/// The whole commanded configuration: the base joints and every segment's ψ.
#[derive(Debug, Clone, PartialEq)]
pub struct Configuration {
    pub base: BaseJoints,
    pub psi: Vec<Psi>,
}

/// Its rates.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigurationRate {
    pub base: BaseRates,
    pub psi: Vec<PsiDot>,
}

/// One servo cycle's ramp: from `from` at `t_s` to `to` a cycle later.
#[derive(Debug, Clone)]
struct Ramp {
    t_s: f64,
    from: Configuration,
    to: Configuration,
}

/// The damped-least-squares controller of one run.
#[derive(Debug, Clone)]
pub struct DlsController {
    robot: Robot,
    path: TaskPath,
    /// The tip sensor (the last segment's end disk) and its mount offset.
    tip: Option<(usize, Iso3)>,
    /// Ramps in time order, the newest last; never empty.
    ramps: VecDeque<Ramp>,
    next_tick_s: f64,
    /// The newest delivered tip position and its acquisition instant.
    newest: Option<(f64, Vec3)>,
}

impl DlsController {
    /// A controller at the path's start, its first cycle at t = 0.
    pub fn new(robot: &Robot, path: &TaskPath) -> Self {
        let n = robot.n_segments();
        let start = Configuration {
            base: path.base_start,
            psi: path.psi_start.clone(),
        };
        Self {
            robot: robot.clone(),
            path: path.clone(),
            tip: robot.sensor(n).map(|m| (n, m.offset)),
            ramps: VecDeque::from([Ramp {
                t_s: f64::NEG_INFINITY,
                from: start.clone(),
                to: start,
            }]),
            next_tick_s: 0.0,
            newest: None,
        }
    }

    /// The tip sensor's mount offset (identity where the robot has no tip sensor: then the
    /// loop runs on the model alone).
    fn offset(&self) -> Iso3 {
        self.tip.map_or(Iso3::identity(), |(_, o)| o)
    }

    /// A delivered sample (as the guard passed it): its tip position, if measured.
    pub fn observe(&mut self, sample: &Sample) {
        let Some((id, _)) = self.tip else { return };
        if let Some(Some(pose)) = sample.sensors.get(id) {
            if self.newest.is_none_or(|(t, _)| sample.t_s > t) {
                self.newest = Some((sample.t_s, pose.translation.vector));
            }
        }
    }

    /// The command at `t_s`, running every servo cycle due by then.
    pub fn command_at(&mut self, t_s: f64) -> (Configuration, ConfigurationRate) {
        while self.next_tick_s <= t_s + 1e-12 {
            let t_k = self.next_tick_s;
            self.tick(t_k);
            self.next_tick_s = t_k + self.path.gains.servo_period_s;
        }
        self.commanded(t_s)
    }

    /// The command that was in force at `t_s` (not after the newest cycle run).
    pub fn commanded(&self, t_s: f64) -> (Configuration, ConfigurationRate) {
        let i = self.ramps.partition_point(|r| r.t_s <= t_s).max(1) - 1;
        let r = &self.ramps[i];
        let period = self.path.gains.servo_period_s;
        let f = if r.t_s.is_finite() {
            ((t_s - r.t_s) / period).clamp(0.0, 1.0)
        } else {
            1.0
        };
        let moving = r.t_s.is_finite() && t_s < r.t_s + period;
        let rate = |a: f64, b: f64| if moving { (b - a) / period } else { 0.0 };
        let lerp = |a: f64, b: f64| a + f * (b - a);
        let (a, b) = (&r.from, &r.to);
        let (psi, psi_dot) = a
            .psi
            .iter()
            .zip(&b.psi)
            .map(|(p, q)| {
                (
                    Psi {
                        theta_l: lerp(p.theta_l, q.theta_l),
                        delta: lerp(p.delta, q.delta),
                    },
                    PsiDot {
                        theta_l_dot: rate(p.theta_l, q.theta_l),
                        delta_dot: rate(p.delta, q.delta),
                    },
                )
            })
            .unzip();
        (
            Configuration {
                base: BaseJoints {
                    insertion_m: lerp(a.base.insertion_m, b.base.insertion_m),
                    roll_rad: lerp(a.base.roll_rad, b.base.roll_rad),
                },
                psi,
            },
            ConfigurationRate {
                base: BaseRates {
                    insertion_m_s: rate(a.base.insertion_m, b.base.insertion_m),
                    roll_rad_s: rate(a.base.roll_rad, b.base.roll_rad),
                },
                psi: psi_dot,
            },
        )
    }

    /// One servo cycle at `t_k`.
    fn tick(&mut self, t_k: f64) {
        let now = self.commanded(t_k).0;
        let offset = self.offset();
        let model_now = tip_in_world(&self.robot, &now.base, &now.psi, &offset)
            .translation
            .vector;
        let predicted = match self.newest {
            Some((t_a, p_a)) => {
                let then = self.commanded(t_a).0;
                let model_then = tip_in_world(&self.robot, &then.base, &then.psi, &offset)
                    .translation
                    .vector;
                p_a + model_now - model_then
            }
            None => model_now,
        };
        let target = self.path.target_at(t_k + self.path.gains.servo_period_s);
        let next = self.step(&now, &(target - predicted));
        self.ramps.push_back(Ramp {
            t_s: t_k,
            from: now,
            to: next,
        });
        while self.ramps.len() > 1 && self.ramps[1].t_s < t_k - HISTORY_S {
            self.ramps.pop_front();
        }
    }

    /// ψ + J⁺·dP (eqs 9–10) within the limits, for a tip error `dp_m` (m), at most
    /// [`MAX_STEP_MM`] of it per cycle.
    fn step(&self, now: &Configuration, dp_m: &Vec3) -> Configuration {
        // d per arm length (the module's "The insertion in arm lengths").
        let insertion_unit_mm = self.robot.total_length_m() * 1e3;
        let mut j = self.jacobian_mm(now);
        j.column_mut(0).scale_mut(insertion_unit_mm);
        let dp_mm = dp_m * 1e3;
        let n = dp_mm.norm();
        let dp_mm = if n > MAX_STEP_MM {
            dp_mm * (MAX_STEP_MM / n)
        } else {
            dp_mm
        };
        let dx = dls_step(&j, &dp_mm, self.path.gains.lambda_mm2);
        let mut next = now.clone();
        next.base.insertion_m += dx[0] * insertion_unit_mm * 1e-3;
        next.base.roll_rad += dx[1];
        for (k, p) in next.psi.iter_mut().enumerate() {
            p.theta_l += dx[BASE_COLUMNS + 2 * k];
            p.delta += dx[BASE_COLUMNS + 2 * k + 1];
        }
        self.clamp(next)
    }

    /// The Jacobian in the controller's units: rows in mm, columns per mm of d and per rad of
    /// the angles; the columns of joints the robot lacks are zero.
    pub fn jacobian_mm(&self, c: &Configuration) -> DMatrix<f64> {
        let mut j = tip_position_jacobian(&self.robot, &c.base, &c.psi, &self.offset()) * 1e3;
        // d is in mm too: mm per mm.
        j.column_mut(0).scale_mut(1e-3);
        let base = self.robot.base;
        if base.is_none_or(|b| b.insertion_range_m.is_none()) {
            j.column_mut(0).fill(0.0);
        }
        if base.is_none_or(|b| !b.roll) {
            j.column_mut(1).fill(0.0);
        }
        j
    }

    /// `c` within the joints' limits.
    fn clamp(&self, mut c: Configuration) -> Configuration {
        match self.robot.base.and_then(|b| b.insertion_range_m) {
            Some((lo, hi)) => c.base.insertion_m = c.base.insertion_m.clamp(lo, hi),
            None => c.base.insertion_m = 0.0,
        }
        for (p, seg) in c.psi.iter_mut().zip(&self.robot.segments) {
            let max = seg.gap_limit_rad.map_or(UNLIMITED_BEND_RAD, |g| {
                g * match seg.skeleton {
                    Skeleton::Ball => seg.disks as f64,
                    Skeleton::Scd => seg.disks as f64 / 2.0,
                }
            });
            p.theta_l = THETA_0 - (THETA_0 - p.theta_l).clamp(-max, max);
        }
        c
    }
}

/// Seed 001's tracking error (eq 15) over a run: the x–y distance between the sensed tip and the
/// reference at the same instant, at every delivered tip sample while the path runs (from its
/// first point to its last). The loop closes on the sensor, so this hides what the sensor gets
/// wrong (its static distortion); the true tip's error beside it (simulator truth, for scoring
/// only) does not.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Tracking {
    pub mean_error_mm: f64,
    pub max_error_mm: f64,
    /// Tip samples it is taken over.
    pub samples: usize,
    /// Eq (15) on the true tip at the same instants.
    pub true_mean_error_mm: f64,
    pub true_max_error_mm: f64,
}

/// Sums eq (15) as the samples come: on the sensed tip and on the true tip.
#[derive(Debug, Clone, Default)]
pub struct TrackingTally {
    sensed: ErrorSum,
    truth: ErrorSum,
}

/// The sum, the largest and the count of errors, mm.
#[derive(Debug, Clone, Copy, Default)]
struct ErrorSum {
    sum_mm: f64,
    max_mm: f64,
    samples: usize,
}

impl ErrorSum {
    fn push(&mut self, path: &TaskPath, t_s: f64, p: &Vec3) {
        let mm = path.error_mm(t_s, p);
        self.sum_mm += mm;
        self.max_mm = self.max_mm.max(mm);
        self.samples += 1;
    }

    fn mean_mm(&self) -> f64 {
        self.sum_mm / self.samples.max(1) as f64
    }
}

impl TrackingTally {
    /// The sensed tip `sensed` (m, {W}; `None` on a dropout) and the true one at `t_s` against
    /// `path`'s reference then; instants outside the path's time span are not counted.
    pub fn push(&mut self, path: &TaskPath, t_s: f64, sensed: Option<&Vec3>, truth: &Vec3) {
        let (Some(first), Some(last)) = (path.points.first(), path.points.last()) else {
            return;
        };
        if !(first.0..=last.0).contains(&t_s) {
            return;
        }
        if let Some(p) = sensed {
            self.sensed.push(path, t_s, p);
        }
        self.truth.push(path, t_s, truth);
    }

    /// The mean and the largest error so far (`None` before any sensed sample).
    pub fn result(&self) -> Option<Tracking> {
        (self.sensed.samples > 0).then(|| Tracking {
            mean_error_mm: self.sensed.mean_mm(),
            max_error_mm: self.sensed.max_mm,
            samples: self.sensed.samples,
            true_mean_error_mm: self.truth.mean_mm(),
            true_max_error_mm: self.truth.max_mm,
        })
    }
}

/// The damped-least-squares step of eqs (9)–(10): dψ = Jᵀ(JJᵀ + λI)⁻¹·dP for a 3-row J.
pub fn dls_step(j: &DMatrix<f64>, dp: &Vec3, lambda: f64) -> DVector<f64> {
    let jjt = j * j.transpose();
    let m = Matrix3::from_fn(|r, c| jjt[(r, c)]) + Matrix3::identity() * lambda;
    let y = m
        .cholesky()
        .map(|ch| ch.solve(dp))
        .unwrap_or_else(Vec3::zeros);
    j.transpose() * DVector::from_column_slice(y.as_slice())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// DESectBot with its base joints (insertion 0–50 mm, roll).
    fn desectbot() -> Robot {
        let r = Robot::load("scenes/robots/desectbot.toml".as_ref()).unwrap();
        assert_eq!(r.base.unwrap().insertion_range_m, Some((0.0, 0.05)));
        r
    }

    fn path(points: Vec<(f64, Vec3)>) -> TaskPath {
        TaskPath {
            psi_start: Psi::from_deg_pairs(&[70.0, 0.0, 70.0, 30.0]),
            base_start: BaseJoints {
                insertion_m: 0.01,
                roll_rad: 0.0,
            },
            points,
            gains: DlsGains::default(),
        }
    }

    /// Eq (10) against its two limits: λ → 0 is the minimum-norm pseudo-inverse solution
    /// (J·dψ = dP exactly, dψ in J's row space), and a large λ is the gradient step Jᵀ·dP/λ.
    #[test]
    fn the_dls_step_is_the_pseudo_inverse_and_the_gradient_in_its_limits() {
        let j = DMatrix::from_row_slice(
            3,
            4,
            &[1.0, 2.0, 0.0, -1.0, 0.5, 0.0, 3.0, 1.0, 0.0, 1.0, 1.0, 2.0],
        );
        let dp = Vec3::new(0.3, -0.2, 0.7);
        let exact = dls_step(&j, &dp, 1e-12);
        let reached = &j * &exact;
        assert!((Vec3::new(reached[0], reached[1], reached[2]) - dp).norm() < 1e-9);
        let pinv =
            j.clone().pseudo_inverse(1e-14).unwrap() * DVector::from_column_slice(dp.as_slice());
        assert!((&exact - &pinv).norm() < 1e-9);
        let lambda = 1e9;
        let grad = j.transpose() * DVector::from_column_slice(dp.as_slice()) / lambda;
        let damped = dls_step(&j, &dp, lambda);
        assert!((&damped - &grad).norm() < 1e-6 * grad.norm());
    }

    /// The target moves linearly between points and holds outside them.
    #[test]
    fn the_target_is_piecewise_linear_in_time() {
        let p = path(vec![
            (1.0, Vec3::new(0.0, 0.0, 0.04)),
            (3.0, Vec3::new(0.02, 0.0, 0.04)),
            (4.0, Vec3::new(0.02, 0.01, 0.04)),
        ]);
        assert_eq!(p.target_at(0.0), p.points[0].1);
        assert!((p.target_at(2.0) - Vec3::new(0.01, 0.0, 0.04)).norm() < 1e-15);
        assert!((p.target_at(3.5) - Vec3::new(0.02, 0.005, 0.04)).norm() < 1e-15);
        assert_eq!(p.target_at(9.0), p.points[2].1);
        assert_eq!(p.end_s(), 4.0);
    }

    /// On the model itself (the tip sensor reads the forward kinematics of the commanded ψ, a
    /// cycle late), a step of the target is reached: the Smith predictor keeps the delayed loop
    /// from ringing, and the joints stay in their limits.
    #[test]
    fn on_the_model_a_target_step_is_reached_without_overshoot() {
        let robot = desectbot();
        let start = path(vec![(0.0, Vec3::zeros())]);
        let c0 = DlsController::new(&robot, &start);
        let p0 = tip_in_world(&robot, &start.base_start, &start.psi_start, &c0.offset());
        let target = p0.translation.vector + Vec3::new(4e-3, -3e-3, 2e-3);
        let mut c = DlsController::new(&robot, &path(vec![(0.0, target)]));
        let latency_s = 0.03;
        let mut errors = Vec::new();
        let mut samples: VecDeque<(f64, Vec3)> = VecDeque::new();
        for i in 0..100 {
            let t = i as f64 * 0.01;
            let (cmd, _) = c.command_at(t);
            // The tracker at 25 Hz, delivered `latency_s` later.
            if i % 4 == 0 {
                let p = tip_in_world(&robot, &cmd.base, &cmd.psi, &c.offset());
                samples.push_back((t, p.translation.vector));
            }
            while samples
                .front()
                .is_some_and(|(ts, _)| ts + latency_s <= t + 1e-12)
            {
                let (ts, p) = samples.pop_front().unwrap();
                let mut sensors = vec![None; 3];
                sensors[2] = Some(Iso3::translation(p.x, p.y, p.z));
                c.observe(&Sample {
                    t_s: ts,
                    psi: Vec::new(),
                    psi_dot: Vec::new(),
                    base: BaseJoints::default(),
                    base_dot: BaseRates::default(),
                    sensors,
                    indicators: Vec::new(),
                    load_cells: Vec::new(),
                });
            }
            let tip = tip_in_world(&robot, &cmd.base, &cmd.psi, &c.offset());
            errors.push((tip.translation.vector - target).norm());
            assert!(cmd.base.insertion_m >= 0.0 && cmd.base.insertion_m <= 0.05);
            for p in &cmd.psi {
                assert!((THETA_0 - p.theta_l).abs() <= 64f64.to_radians() + 1e-12);
            }
        }
        let e0 = (p0.translation.vector - target).norm();
        assert!(errors.last().unwrap() < &(1e-3 * e0), "{errors:?}");
        assert!(
            errors.iter().all(|e| *e <= e0 * 1.0001),
            "no overshoot: {errors:?}"
        );
    }

    /// A cycle's step is weighted least squares with the insertion per arm length: against
    /// dψ = W⁻¹Jᵀ(JW⁻¹Jᵀ + λI)⁻¹dP with W = diag(1/L², 1, …) in mm and rad, worked out
    /// directly; and an error along the arm's axis goes mostly to the insertion, where with d in
    /// mm two thirds of it went to the bends.
    #[test]
    fn a_step_is_weighted_least_squares_with_the_insertion_per_arm_length() {
        let robot = desectbot();
        let l_mm = robot.total_length_m() * 1e3;
        assert!((l_mm - 36.0).abs() < 1e-9);
        let p = path(vec![(0.0, Vec3::zeros())]);
        let c = DlsController::new(&robot, &p);
        let now = Configuration {
            base: p.base_start,
            psi: p.psi_start.clone(),
        };
        let dp_m = Vec3::new(0.3e-3, -0.2e-3, 0.4e-3);
        let next = c.step(&now, &dp_m);
        let j = c.jacobian_mm(&now);
        let mut w_inv = DMatrix::<f64>::identity(j.ncols(), j.ncols());
        w_inv[(0, 0)] = l_mm * l_mm;
        let a = &j * &w_inv * j.transpose() + DMatrix::identity(3, 3) * DEFAULT_LAMBDA_MM2;
        let dp_mm = DVector::from_column_slice((dp_m * 1e3).as_slice());
        let expected = &w_inv * j.transpose() * a.lu().solve(&dp_mm).unwrap();
        let got = [
            (next.base.insertion_m - now.base.insertion_m) * 1e3,
            next.base.roll_rad - now.base.roll_rad,
            next.psi[0].theta_l - now.psi[0].theta_l,
            next.psi[0].delta - now.psi[0].delta,
            next.psi[1].theta_l - now.psi[1].theta_l,
            next.psi[1].delta - now.psi[1].delta,
        ];
        for (g, e) in got.iter().zip(expected.iter()) {
            assert!(
                (g - e).abs() < 1e-12 * (1.0 + e.abs()),
                "{got:?} against {expected}"
            );
        }
        // 0.5 mm along the axis: the insertion takes most of it, the bends little.
        let along = c.step(&now, &Vec3::new(0.0, 0.0, 0.5e-3));
        let dd_mm = (along.base.insertion_m - now.base.insertion_m) * 1e3;
        let bend_rad = (along.psi[0].theta_l - now.psi[0].theta_l)
            .abs()
            .max((along.psi[1].theta_l - now.psi[1].theta_l).abs());
        assert!(dd_mm > 0.4 && dd_mm < 0.6, "{dd_mm} mm of insertion");
        assert!(bend_rad < 0.5e-3 / 0.036, "{bend_rad} rad of bend");
        // With d per mm (eq 10 on `jacobian_mm` as it is) the insertion took a third of it
        // (0.16 mm) and the bends the rest.
        let per_mm = dls_step(&j, &Vec3::new(0.0, 0.0, 0.5), DEFAULT_LAMBDA_MM2);
        assert!(per_mm[0] < 0.4 * dd_mm, "{per_mm}");
    }

    /// The controller's Jacobian is the model's in mm: a d column of mm per mm (by differences
    /// of the tip), the angle columns ×1000; a robot without base joints never moves them.
    #[test]
    fn the_controllers_jacobian_is_in_mm_and_drops_missing_joints() {
        let robot = desectbot();
        let p = path(vec![(0.0, Vec3::zeros())]);
        let c = DlsController::new(&robot, &p);
        let cfg = Configuration {
            base: p.base_start,
            psi: p.psi_start.clone(),
        };
        let j = c.jacobian_mm(&cfg);
        let tip = |d: f64| {
            let b = BaseJoints {
                insertion_m: d,
                ..p.base_start
            };
            tip_in_world(&robot, &b, &cfg.psi, &c.offset())
                .translation
                .vector
                * 1e3
        };
        let h = 1e-6;
        let fd =
            (tip(p.base_start.insertion_m + h) - tip(p.base_start.insertion_m - h)) / (h * 2e3);
        assert!((fd - Vec3::new(j[(0, 0)], j[(1, 0)], j[(2, 0)])).norm() < 1e-6);
        let model = tip_position_jacobian(&robot, &cfg.base, &cfg.psi, &c.offset());
        assert!((j[(0, 2)] - 1e3 * model[(0, 2)]).abs() < 1e-9);
        let fixed = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
        let p3 = TaskPath {
            psi_start: Psi::from_deg_pairs(&[80.0, 0.0, 70.0, 10.0, 60.0, 20.0]),
            base_start: BaseJoints::default(),
            ..p
        };
        let c3 = DlsController::new(&fixed, &p3);
        let j3 = c3.jacobian_mm(&Configuration {
            base: BaseJoints::default(),
            psi: p3.psi_start.clone(),
        });
        assert!(j3
            .column(0)
            .iter()
            .chain(j3.column(1).iter())
            .all(|x| *x == 0.0));
        assert!(j3.column(2).norm() > 1.0);
    }

    /// Eq (15) counts only x–y, and only while the path runs.
    #[test]
    fn the_tracking_error_is_the_xy_distance_at_the_same_instant() {
        let p = path(vec![(1.0, Vec3::zeros()), (2.0, Vec3::new(0.01, 0.0, 0.0))]);
        let mut t = TrackingTally::default();
        assert!(t.result().is_none());
        let on = |x: f64| Vec3::new(x, 0.0, 0.0);
        // Before the path: not counted.
        t.push(&p, 0.5, Some(&Vec3::new(1.0, 1.0, 1.0)), &on(0.0));
        // 5 mm in x–y, z ignored; the truth 1 mm off in y.
        t.push(
            &p,
            1.5,
            Some(&Vec3::new(0.005 + 3e-3, 4e-3, 0.5)),
            &Vec3::new(0.005, 1e-3, 0.0),
        );
        t.push(&p, 2.0, Some(&Vec3::new(0.01, 1e-3, 0.0)), &on(0.01));
        // A dropout: only the truth counts.
        t.push(&p, 2.0, None, &Vec3::new(0.01, 3e-3, 0.0));
        let r = t.result().unwrap();
        assert_eq!(r.samples, 2);
        assert!((r.max_error_mm - 5.0).abs() < 1e-9);
        assert!((r.mean_error_mm - 3.0).abs() < 1e-9);
        assert!((r.true_max_error_mm - 3.0).abs() < 1e-9);
        assert!((r.true_mean_error_mm - 4.0 / 3.0).abs() < 1e-9);
    }

    /// The command ramps linearly over a cycle: its rate is the ramp's slope, and it is
    /// continuous at the cycle's ends.
    #[test]
    fn the_command_ramps_over_each_cycle_and_its_rate_is_the_slope() {
        let robot = desectbot();
        let start = path(vec![(0.0, Vec3::zeros())]);
        let c0 = DlsController::new(&robot, &start);
        let p0 = tip_in_world(&robot, &start.base_start, &start.psi_start, &c0.offset());
        let mut c = DlsController::new(
            &robot,
            &path(vec![(
                0.0,
                p0.translation.vector + Vec3::new(2e-3, 0.0, 0.0),
            )]),
        );
        let (a, rate) = c.command_at(0.01);
        let (b, _) = c.command_at(0.02);
        let h = 0.01;
        let fd = (b.psi[0].theta_l - a.psi[0].theta_l) / h;
        assert!((fd - rate.psi[0].theta_l_dot).abs() < 1e-9 * fd.abs().max(1.0));
        assert!(rate.psi[0].theta_l_dot != 0.0);
        let (before, _) = c.command_at(0.04 - 1e-9);
        let (after, _) = c.command_at(0.04 + 1e-9);
        assert!((before.psi[1].delta - after.psi[1].delta).abs() < 1e-6);
    }
}
