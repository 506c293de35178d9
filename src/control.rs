//! The robot's controller, what turns the desired ψ_d into the ψ the actuation unit is
//! commanded to: open loop (the joint-space servo alone), or the paper's tiered controller
//! (Bajo & Simaan 2012, Section VII, eqs 29–31), which adds configuration-space feedback on
//! the ψ_c the trackers sense.
//!
//! # From eq (31) to a commanded ψ
//! The paper's low-level joint-space controller takes joint speeds
//! `q̇_comm = κ·J_qψ·(ψ̇_d + K_p·e_ψ + K_d·ė_ψ)` (31), with e_ψ = ψ_d − ψ_c (29). The simulated
//! actuation unit's servo holds the actuator lengths at q = Q(ψ_cmd), the calibrated lengths of
//! a commanded ψ (`sim::calibrated_lengths_m`), whose Jacobian is the J_qψ of the simulated
//! chain: q̇ = J_qψ(ψ_cmd)·ψ̇_cmd. J_qψ has full column rank wherever the segment is bent, so
//! integrating (31) in joint space is commanding ψ_cmd with
//! `ψ̇_cmd = κ·(ψ̇_d + K_p·e_ψ + K_d·ė_ψ)`, and integrated from the start of the run (t = 0,
//! where the pre-roll left ψ_cmd = ψ_d(0)):
//! `ψ_cmd(t) = ψ_d(0) + κ·(ψ_d(t) − ψ_d(0)) + c(t)`, `c(t) = κ·(K_p·∫e_ψ + K_d·(e_ψ(t) − e_ψ(0)))`.
//! The K_d term of (31) is a proportional term of the command, K_p an integral one.
//!
//! **The chart.** Where the segment is straight, δ is undefined and J_qψ loses its δ column;
//! a δ error read off a nearly straight segment is tracker noise magnified by 1/Θ. The law is
//! therefore written in the bending vector b = Θ·(cos δ, sin δ) ([`Bend`]), the chart of ψ in
//! which eq (13) is linear (q = J_qb·b with J_qb constant and of full rank everywhere): e = b_d
//! − b_c, and c is a correction of the commanded bending vector. With scalar gains the law is
//! the same to first order in either chart (ψ̇ = ψ̇_d + K·e is covariant under a change of chart
//! at e → 0), so its time constant is the paper's.
//!
//! **κ.** The paper's κ > 1 (its ref. [27]) compensates an actuation that delivers only a
//! fraction η of the commanded motion (its eq 30: ė_ψ = ψ̇_d − ηκ·J_qψ†·q̇_comm); with the
//! plant delivering ψ̇_c = η·ψ̇_cmd, the error obeys ė = ψ̇_d − ηκ·(ψ̇_d + K_p·e + K_d·ė), which for
//! ηκ = 1 is (1 + K_d)·ė = −K_p·e: the error decays with time constant (1 + K_d)/K_p. The
//! simulated actuation unit is calibrated to the chain (its static error is 0.01°,
//! docs/physics.md), so η = 1 and κ = 1 by default; κ stays a parameter for a plant that loses
//! motion.
//!
//! **Sampling.** ψ_c comes only from the trackers: segment k's end disk relative to its base
//! (sensors k − 1 and k, eqs 23–24), read as delivered (with the tracker's latency and noise),
//! never from the simulator. The controller updates at each delivered sample (the error at its
//! acquisition instant, against ψ_d at that instant) and holds its correction between samples
//! (zero-order hold); on a dropout, or for a segment without both sensors, it holds. The
//! correction is saturated at `max_correction_rad` in length, so that noise, a distorted field
//! or a contact that stops the segment cannot drive the command far from ψ_d (the clamp also
//! keeps the integral from winding up).

use crate::dls::{DlsController, TaskPath};
use crate::kinematics::Bend;
use crate::pipeline::SegmentSensors;
use crate::robot::Robot;
use crate::sample::{BaseJoints, BaseRates, Psi, PsiDot, Sample};

/// Default K_p, 1/s: the error's time constant 1/K_p = 0.2 s (chosen on free-motion seeds
/// 101..110, docs/decisions.md "The tiered controller").
pub const DEFAULT_KP_PER_S: f64 = 5.0;
/// Default K_d (dimensionless; docs/decisions.md).
pub const DEFAULT_KD: f64 = 0.0;
/// Default κ: the simulated actuation delivers what it is commanded (η = 1).
pub const DEFAULT_KAPPA: f64 = 1.0;
/// Default bound on the correction's length, degrees (docs/decisions.md).
pub const DEFAULT_MAX_CORRECTION_DEG: f64 = 5.0;

/// Which controller turns ψ_d into the actuation unit's command.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ControllerConfig {
    /// ψ_cmd = ψ_d: the joint-space servo alone.
    #[default]
    OpenLoop,
    /// Section VII's tiered controller: configuration-space feedback on the sensed ψ_c.
    Tiered(TieredGains),
}

impl ControllerConfig {
    /// The kind as a scene or `--set controller=` names it.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Self::OpenLoop => "open-loop",
            Self::Tiered(_) => "tiered",
        }
    }

    /// The tiered controller's gains, if it is the tiered one.
    pub fn tiered(&self) -> Option<&TieredGains> {
        match self {
            Self::OpenLoop => None,
            Self::Tiered(g) => Some(g),
        }
    }
}

/// The gains of eq (31) (scalar K_p, K_d: the same for every segment and both components).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct TieredGains {
    /// K_p, 1/s (> 0).
    pub kp_per_s: f64,
    /// K_d, dimensionless (≥ 0).
    pub kd: f64,
    /// κ, the actuation compensation factor (> 0).
    pub kappa: f64,
    /// Largest length of a segment's correction of its commanded bending vector, rad (> 0).
    pub max_correction_rad: f64,
}

impl Default for TieredGains {
    fn default() -> Self {
        Self {
            kp_per_s: DEFAULT_KP_PER_S,
            kd: DEFAULT_KD,
            kappa: DEFAULT_KAPPA,
            max_correction_rad: DEFAULT_MAX_CORRECTION_DEG.to_radians(),
        }
    }
}

/// The tiered controller's state: per segment, the correction c of the commanded bending
/// vector and the last error, updated from sensed bending vectors.
#[derive(Debug, Clone)]
pub struct TieredController {
    gains: TieredGains,
    /// b_d(0), the anchor of κ's feedforward.
    start: Vec<Bend>,
    correction: Vec<Bend>,
    last_error: Vec<Option<Bend>>,
    last_t_s: Option<f64>,
}

impl TieredController {
    /// A controller starting at ψ_d(0) = `psi_start` with no correction.
    pub fn new(gains: TieredGains, psi_start: &[Psi]) -> Self {
        let n = psi_start.len();
        Self {
            gains,
            start: psi_start.iter().map(|&p| Bend::of_psi(p)).collect(),
            correction: vec![Bend::default(); n],
            last_error: vec![None; n],
            last_t_s: None,
        }
    }

    /// One measurement, acquired at `t_s`: the desired ψ_d then and each segment's sensed
    /// bending vector (`None`: not measured, the segment's correction holds). The integral
    /// term integrates the error over the interval since the previous measurement.
    pub fn update(&mut self, t_s: f64, psi_d: &[Psi], sensed: &[Option<Bend>]) {
        let dt_s = self.last_t_s.map_or(0.0, |t0| (t_s - t0).max(0.0));
        self.last_t_s = Some(t_s);
        let g = self.gains;
        for (k, b_c) in sensed.iter().enumerate().take(self.correction.len()) {
            let Some(b_c) = b_c else { continue };
            let e = Bend::of_psi(psi_d[k]) - *b_c;
            let de = self.last_error[k].map_or(Bend::default(), |e0| e - e0);
            self.last_error[k] = Some(e);
            let step = (e * (g.kp_per_s * dt_s) + de * g.kd) * g.kappa;
            self.correction[k] = (self.correction[k] + step).clamped(g.max_correction_rad);
        }
    }

    /// The command for the desired ψ_d now: b_d(0) + κ·(b_d − b_d(0)) + c per segment. Where
    /// the commanded bending vector is exactly straight, ψ_d's δ stands in.
    pub fn command(&self, psi_d: &[Psi]) -> Vec<Psi> {
        psi_d
            .iter()
            .enumerate()
            .map(|(k, &p)| {
                let b_d = Bend::of_psi(p);
                let feedforward = self.start[k] + (b_d - self.start[k]) * self.gains.kappa;
                (feedforward + self.correction[k]).to_psi(p.delta)
            })
            .collect()
    }

    /// Each segment's correction c (index k − 1), rad.
    pub fn correction(&self) -> &[Bend] {
        &self.correction
    }
}

/// The controller of one run: what the run loop commands, and what it tells the controller of
/// each delivered sample.
#[derive(Debug, Clone)]
pub enum ControlLoop {
    OpenLoop,
    Tiered {
        controller: TieredController,
        sensors: Vec<SegmentSensors>,
    },
    /// Seed 001's task-space control: damped least squares on the tip sensor (`crate::dls`).
    TaskSpace(Box<DlsController>),
}

/// What a sample carries of the commands at its instant: ψ, ψ̇ and the base joints and rates.
pub type SampleCommand = (Vec<Psi>, Vec<PsiDot>, BaseJoints, BaseRates);

impl ControlLoop {
    /// The controller `config` names for `robot`, starting at ψ_d(0) = `psi_start`.
    pub fn new(config: &ControllerConfig, robot: &Robot, psi_start: &[Psi]) -> Self {
        match config {
            ControllerConfig::OpenLoop => Self::OpenLoop,
            ControllerConfig::Tiered(gains) => Self::Tiered {
                controller: TieredController::new(*gains, psi_start),
                sensors: (1..=robot.n_segments())
                    .map(|k| SegmentSensors::of(robot, k))
                    .collect(),
            },
        }
    }

    /// Whether the actuators are commanded to another ψ than the samples carry (the tiered
    /// controller's correction of ψ_d; the load cells' readings then carry the command).
    pub fn corrects_psi(&self) -> bool {
        matches!(self, Self::Tiered { .. })
    }

    /// The task-space controller following `path`.
    pub fn task_space(robot: &Robot, path: &TaskPath) -> Self {
        Self::TaskSpace(Box::new(DlsController::new(robot, path)))
    }

    /// The ψ to command for the desired ψ_d now (the task-space controller's last command
    /// does not depend on ψ_d: see [`ControlLoop::command_at`]).
    pub fn command(&self, psi_d: &[Psi]) -> Vec<Psi> {
        match self {
            Self::OpenLoop => psi_d.to_vec(),
            Self::Tiered { controller, .. } => controller.command(psi_d),
            Self::TaskSpace(c) => c.commanded(f64::INFINITY).0.psi,
        }
    }

    /// The ψ and base joints to command at `t_s` for the desired ψ_d and base then; the
    /// task-space controller runs the servo cycles due by `t_s` and commands its own.
    pub fn command_at(
        &mut self,
        t_s: f64,
        psi_d: &[Psi],
        base_d: BaseJoints,
    ) -> (Vec<Psi>, BaseJoints) {
        match self {
            Self::TaskSpace(c) => {
                let (cfg, _) = c.command_at(t_s);
                (cfg.psi, cfg.base)
            }
            _ => (self.command(psi_d), base_d),
        }
    }

    /// What a sample acquired at `t_s` carries as the commands: the desired ψ, ψ̇ and base
    /// (`desired`) for the joint-space controllers, as Bajo & Simaan's pipeline reads them; the
    /// command then for the task-space controller, which has no other.
    pub fn sample_command(&self, t_s: f64, desired: SampleCommand) -> SampleCommand {
        match self {
            Self::TaskSpace(c) => {
                let (cfg, rate) = c.commanded(t_s);
                (cfg.psi, rate.psi, cfg.base, rate.base)
            }
            _ => desired,
        }
    }

    /// A delivered sample: its sensed ψ_c against its desired ψ (`sample.psi`, ψ_d at the
    /// acquisition instant).
    pub fn observe(&mut self, sample: &Sample) {
        if let Self::TaskSpace(c) = self {
            c.observe(sample);
            return;
        }
        if let Self::Tiered {
            controller,
            sensors,
        } = self
        {
            let sensed: Vec<Option<Bend>> = sensors
                .iter()
                .map(|s| {
                    s.relative(sample)
                        .map(|(_, rel)| Bend::from_end_disk(&rel.r_g_in_b))
                })
                .collect();
            controller.update(sample.t_s, &sample.psi, &sensed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::THETA_0;

    fn gains(kp_per_s: f64, kd: f64) -> TieredGains {
        TieredGains {
            kp_per_s,
            kd,
            kappa: 1.0,
            max_correction_rad: 1.0,
        }
    }

    /// A toy plant: one segment whose bending vector follows the command's with a first-order
    /// lag τ_lag and a constant offset (an actuation that misses by `bias`), measured every
    /// `dt_s` without noise; ψ_d held. Returns the error's length at each measurement.
    fn toy_run(
        g: TieredGains,
        lag_s: f64,
        bias: Bend,
        dt_s: f64,
        duration_s: f64,
        eta: f64,
    ) -> Vec<(f64, f64)> {
        let psi_d = vec![Psi {
            theta_l: THETA_0 - 0.4,
            delta: 0.3,
        }];
        let mut c = TieredController::new(g, &psi_d);
        let b_d = Bend::of_psi(psi_d[0]);
        // The plant starts where the open-loop command puts it in steady state.
        let mut b = b_d * eta + bias;
        let substeps = 20;
        let h = dt_s / substeps as f64;
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < duration_s {
            c.update(t, &psi_d, &[Some(b)]);
            out.push((t, (b_d - b).norm()));
            let cmd = Bend::of_psi(c.command(&psi_d)[0]);
            for _ in 0..substeps {
                b = b + (cmd * eta + bias - b) * (h / lag_s);
            }
            t += dt_s;
        }
        out
    }

    /// The error at time `t` interpolated from a run.
    fn error_at(run: &[(f64, f64)], t: f64) -> f64 {
        let i = run.partition_point(|(s, _)| *s <= t).max(1) - 1;
        run[i].1
    }

    /// With a fast plant and K_d = 0 the error decays as exp(−K_p·t): time constant 1/K_p.
    #[test]
    fn the_error_decays_with_time_constant_one_over_kp() {
        for kp in [2.0, 5.0] {
            let bias = Bend { x: 0.02, y: -0.01 };
            let run = toy_run(gains(kp, 0.0), 0.002, bias, 0.001, 2.0, 1.0);
            let e0 = run[0].1;
            assert!((e0 - bias.norm()).abs() < 1e-12);
            for t in [0.5 / kp, 1.0 / kp, 2.0 / kp, 3.0 / kp] {
                let want = e0 * (-kp * t).exp();
                let got = error_at(&run, t);
                assert!(
                    (got / want - 1.0).abs() < 0.03,
                    "K_p = {kp}, t = {t}: {got} against {want}"
                );
            }
        }
    }

    /// With a plant lag τ and K_d > 0, the error's slow mode is the slow root of
    /// τ·s² + (1 + K_d)·s + K_p = 0 (the loop's characteristic polynomial), which tends to
    /// −K_p/(1 + K_d) as τ → 0.
    #[test]
    fn with_kd_and_a_lag_the_decay_is_the_characteristic_polynomials_slow_root() {
        let (kp, kd, lag): (f64, f64, f64) = (4.0, 0.5, 0.02);
        let disc = ((1.0 + kd) * (1.0 + kd) - 4.0 * lag * kp).sqrt();
        let slow = (-(1.0 + kd) + disc) / (2.0 * lag);
        assert!((slow + kp / (1.0 + kd)).abs() < 0.1 * kp / (1.0 + kd));
        let run = toy_run(
            gains(kp, kd),
            lag,
            Bend { x: 0.03, y: 0.0 },
            0.0005,
            3.0,
            1.0,
        );
        // Past the fast mode (time constant ≈ τ/(1 + K_d)), the log of the error falls at the
        // slow rate.
        let (t1, t2) = (0.5, 1.5);
        let rate = (error_at(&run, t2) / error_at(&run, t1)).ln() / (t2 - t1);
        assert!((rate / slow - 1.0).abs() < 0.02, "{rate} against {slow}");
    }

    /// A plant that delivers η of the command and κ = 1/η: the same time constant 1/K_p, and
    /// no steady-state error (open loop would miss by (1 − η)·b_d).
    #[test]
    fn kappa_compensates_a_plant_that_delivers_a_fraction_of_the_motion() {
        let kp = 3.0;
        let eta = 0.8;
        let mut g = gains(kp, 0.0);
        g.kappa = 1.0 / eta;
        let run = toy_run(g, 0.002, Bend::default(), 0.001, 3.0, eta);
        // The plant starts at η·b_d, short of ψ_d ...
        let e0 = run[0].1;
        assert!(e0 > 0.05);
        // ... and decays at the rate η·κ·K_p = K_p.
        let got = error_at(&run, 1.0 / kp);
        let want = e0 * (-1.0f64).exp();
        assert!((got / want - 1.0).abs() < 0.05, "{got} against {want}");
        assert!(error_at(&run, 2.9) < 1e-3 * e0);
    }

    #[test]
    fn the_correction_saturates_and_holds_on_a_dropout() {
        let psi_d = vec![
            Psi {
                theta_l: 1.0,
                delta: 0.5,
            };
            2
        ];
        let mut g = gains(50.0, 0.0);
        g.max_correction_rad = 0.01;
        let mut c = TieredController::new(g, &psi_d);
        let b_d = Bend::of_psi(psi_d[0]);
        // A sensed bend far off, for many samples: the correction stops at the bound.
        let far = b_d + Bend { x: 0.5, y: 0.0 };
        for i in 0..100 {
            c.update(i as f64 * 0.0125, &psi_d, &[Some(far), None]);
        }
        assert!((c.correction()[0].norm() - 0.01).abs() < 1e-15);
        assert!(c.correction()[0].x < 0.0, "it corrects towards ψ_d");
        // Segment 2 was never measured: no correction, its command is ψ_d.
        assert_eq!(c.correction()[1], Bend::default());
        let cmd = c.command(&psi_d);
        assert!((Bend::of_psi(cmd[1]) - b_d).norm() < 1e-15);
        assert!((Bend::of_psi(cmd[0]) - b_d).norm() - 0.01 < 1e-15);
        // A dropout holds the correction.
        let held = c.correction()[0];
        c.update(2.0, &psi_d, &[None, None]);
        assert_eq!(c.correction()[0], held);
        // No wind-up: the correction is at the bound, not beyond it, so once the sensed bend
        // is ψ_d the error is zero and nothing moves further out.
        c.update(2.0125, &psi_d, &[Some(b_d), None]);
        assert_eq!(c.correction()[0], held);
    }

    #[test]
    fn open_loop_commands_psi_d_and_the_tiered_controller_starts_there() {
        let robot = crate::robot::Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
        let psi_d = Psi::from_deg_pairs(&[72.0, 0.0, 72.0, 0.0, 72.0, 45.0]);
        let open = ControlLoop::new(&ControllerConfig::OpenLoop, &robot, &psi_d);
        assert_eq!(open.command(&psi_d), psi_d);
        let tiered = ControlLoop::new(
            &ControllerConfig::Tiered(TieredGains::default()),
            &robot,
            &psi_d,
        );
        for (a, b) in tiered.command(&psi_d).iter().zip(&psi_d) {
            assert!((a.theta_l - b.theta_l).abs() < 1e-15);
            assert!((a.delta - b.delta).abs() < 1e-15);
        }
    }
}
