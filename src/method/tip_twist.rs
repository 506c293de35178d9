//! `tip-twist`: contact detection with one sensor for the whole robot, the one DESectBot has (seed
//! 001: a 6-DOF EM sensor at the tip). The tip's twist relative to the robot's base is estimated
//! from its poses (the causal quadratic fit of the paper's pipeline) and compared with what the
//! robot's kinematics give for the commanded motion, `J(ψ)·ψ̇` — the twist of the tip along the
//! commanded ψ̇, taken as a central difference of the constant-curvature forward kinematics. A
//! contact stops part of the robot, so the tip moves less than commanded: the residual grows.
//!
//! The score is the larger of the linear and angular residuals, each divided by its largest value
//! in free motion on calibration seeds ([`CALIBRATION`]); a detection needs it above `level` for
//! `hold_s` without a break (Algorithm 1's window). A single sensor cannot tell segments apart by
//! itself; the detection blames the segment whose own commanded motion best explains the missing
//! motion: over the hold, the residual Δ is fitted as −α·u_k with u_k the tip's twist from
//! segment k's ψ̇_k alone and α ∈ [0, 1] (the segment moved by a fraction 1 − α of its command),
//! and the segment with the smallest unexplained residual is named.
//!
//! Without a base sensor the tracker frame is taken as the robot's base (registered once, as a
//! lab does); with sensor 0 mounted the base's sensed pose is used.

use std::collections::VecDeque;

use super::error::calibration_for;
use super::{
    Bound, BuildContext, Built, MethodError, MethodInfo, ParamKind, ParamSpec, Params, MAX_SPAN_S,
};
use crate::detect::{Detection, DetectionWindow, DetectorStep, WindowEvent};
use crate::estimate::{relative_pose, EstimatorConfig, FitMode, TwistEstimator};
use crate::kinematics::end_disks_in_world;
use crate::math::{so3_log, Iso3, Mat3};
use crate::method::Detector;
use crate::pipeline::{
    PipelineError, PipelineEvent, RecordLog, SegmentSensors, SmdRecord, NO_RECORDS,
};
use crate::robot::Robot;
use crate::sample::{Psi, PsiDot, Sample};
use crate::screw::Twist;

const DEFAULT_LEVEL: f64 = 1.2;
const DEFAULT_WINDOW_S: f64 = 0.6;
const DEFAULT_HOLD_S: f64 = 0.2;

pub static TIP_TWIST: MethodInfo = MethodInfo {
    name: "tip-twist",
    summary: "one sensor at the tip: its sensed twist against the kinematics' J(ψ)·ψ̇ for the \
              commanded ψ̇, over a calibrated level for a hold time; blames the segment whose \
              commanded motion best explains the missing motion",
    params: &[
        ParamSpec {
            name: "level",
            kind: ParamKind::Float(Bound::above(0.0, 1000.0)),
            default: "1.2",
            help: "the score that counts as a contact: 1 is the free-motion envelope of the \
                   calibration seeds (chosen: 20 % above it)",
        },
        ParamSpec {
            name: "window_s",
            kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
            default: "0.6",
            help: "window of the causal quadratic fit of the tip's poses, s",
        },
        ParamSpec {
            name: "hold_s",
            kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
            default: "0.2",
            help: "how long the score must stay over the level, s",
        },
        ParamSpec {
            name: "component",
            kind: ParamKind::Choice(&["both", "linear", "angular"]),
            default: "both",
            help: "which residual scores: the larger of both (normalised), or one alone",
        },
        ParamSpec {
            name: "blame",
            kind: ParamKind::Choice(&["distal", "fit"]),
            default: "distal",
            help: "which segment a detection names: the most distal (the tip's own; chosen on \
                   calibration seeds, docs/methods.md), or the one whose commanded motion best \
                   explains the missing motion (fit)",
        },
        ParamSpec {
            name: "model",
            kind: ParamKind::Choice(&["fit", "instant"]),
            default: "fit",
            help: "the model twist seen through the same fit as the sensed one (fit: the fit's \
                   lag is in both), or J(ψ)·ψ̇ at the instant (instant)",
        },
        ParamSpec {
            name: "noise_mm_s",
            kind: ParamKind::Float(Bound::above(0.0, 1e6)),
            default: "1 m/s",
            help: "calibrated = false: the envelope's linear noise floor, mm/s",
        },
        ParamSpec {
            name: "noise_deg_s",
            kind: ParamKind::Float(Bound::above(0.0, 1e6)),
            default: "1 rad/s",
            help: "calibrated = false: the envelope's angular noise floor, °/s",
        },
        ParamSpec {
            name: "slope_linear",
            kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
            default: "0",
            help: "calibrated = false: the envelope's share of the model's tip speed",
        },
        ParamSpec {
            name: "slope_angular",
            kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
            default: "0",
            help: "calibrated = false: the envelope's share of the model's tip rate",
        },
        ParamSpec {
            name: "calibrated",
            kind: ParamKind::Bool,
            default: "true",
            help: "score against the calibrated free-motion envelope (false: the envelope the \
                   noise and slope parameters give, by default raw m/s and rad/s, what \
                   examples/calibrate_tip_twist.rs measures)",
        },
    ],
    threshold: Some("level"),
    needs_load_cells: false,
    build,
};

/// What a robot's free motion leaves in the residual with the default fit (0.6 s), on
/// calibration seeds: `cargo run --release --no-default-features --example calibrate_tip_twist
/// -- desectbot-free 101 130` (speeds 0.5, 1, 2×).
pub struct Scales {
    pub robot: &'static str,
    /// The largest residual while the robot is commanded still (the tracker's noise through
    /// the fit), m/s and rad/s.
    pub noise_m_s: f64,
    pub noise_rad_s: f64,
    /// How much of the model's own speed the residual reaches in free motion on top of the
    /// noise (the robot lags its command, more when it moves faster), linear and angular.
    pub slope_linear: f64,
    pub slope_angular: f64,
}

pub const CALIBRATION: &[Scales] = &[
    // `-- desectbot-free 101 130` (2026-12-24, the SCD skeleton).
    Scales {
        robot: "desectbot",
        noise_m_s: 3.8522e-3,
        noise_rad_s: 3.9303e-2,
        slope_linear: 0.6250,
        slope_angular: 7.0781,
    },
    // The same on desectbot-ball.toml (2026-12-17, when it was desectbot.toml).
    Scales {
        robot: "desectbot-ball",
        noise_m_s: 3.8539e-3,
        noise_rad_s: 3.9857e-2,
        slope_linear: 0.7031,
        slope_angular: 8.2656,
    },
];

/// How a residual becomes a score: each component against the free-motion envelope
/// `noise + slope·‖model‖` (1 is the most free motion reached on the calibration seeds); the
/// score is the larger component.
#[derive(Debug, Clone, Copy)]
struct Scoring {
    noise: [f64; 2],
    slope: [f64; 2],
    /// Which components score.
    used: [bool; 2],
}

impl Scoring {
    fn of(&self, residual: &Twist, model: &Twist) -> f64 {
        let r = [residual.v.norm(), residual.omega.norm()];
        let m = [model.v.norm(), model.omega.norm()];
        (0..2)
            .filter(|&i| self.used[i])
            .map(|i| r[i] / (self.noise[i] + self.slope[i] * m[i]))
            .fold(0.0, f64::max)
    }
}

fn scoring(robot: &Robot, params: &Params) -> Result<Scoring, MethodError> {
    let used = match params.choice("component").unwrap_or("both") {
        "linear" => [true, false],
        "angular" => [false, true],
        _ => [true, true],
    };
    if !params.bool("calibrated").unwrap_or(true) {
        // Raw m/s and rad/s, or the envelope the parameters give.
        return Ok(Scoring {
            noise: [
                params.f64("noise_mm_s").map_or(1.0, |v| v * 1e-3),
                params.f64("noise_deg_s").map_or(1.0, f64::to_radians),
            ],
            slope: [
                params.f64("slope_linear").unwrap_or(0.0),
                params.f64("slope_angular").unwrap_or(0.0),
            ],
            used,
        });
    }
    let c = calibration_for(
        CALIBRATION,
        |s| s.robot,
        TIP_TWIST.name,
        &robot.name,
        "calibrate_tip_twist",
    )?;
    Ok(Scoring {
        noise: [c.noise_m_s, c.noise_rad_s],
        slope: [c.slope_linear, c.slope_angular],
        used,
    })
}

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let robot = ctx.robot;
    let scoring = scoring(robot, params)?;
    let fit = EstimatorConfig::SavitzkyGolay {
        window_s: params.f64("window_s").unwrap_or(DEFAULT_WINDOW_S),
        order: 2,
        mode: FitMode::Causal,
    };
    let build_fit = || {
        fit.build().map_err(|e| MethodError::Invalid {
            method: TIP_TWIST.name.into(),
            message: e.to_string(),
        })
    };
    let estimator = build_fit()?;
    let model_fit = match params.choice("model").unwrap_or("fit") {
        "instant" => None,
        _ => Some(build_fit()?),
    };
    let hold_s = params.f64("hold_s").unwrap_or(DEFAULT_HOLD_S);
    let blame_fit = params.choice("blame") == Some("fit");
    Ok(Built {
        detector: Box::new(TipTwist::new(
            robot,
            estimator,
            model_fit,
            params.f64("level").unwrap_or(DEFAULT_LEVEL),
            hold_s,
            scoring,
            blame_fit,
        )),
        localizer: None,
        pipeline: None,
    })
}

/// The tip's twist along the commanded motion: `J(ψ)·ψ̇` as a central difference of the forward
/// kinematics, v of the tip's origin and ω, in the robot's base frame.
pub fn model_tip_twist(robot: &Robot, psi: &[Psi], psi_dot: &[PsiDot]) -> Twist {
    // A step of 1 µs of the motion: the kinematics are smooth, and at rates below 10 rad/s the
    // truncation (h²) and rounding (ε/h) errors stay below 1e-9 of the twist.
    const H_S: f64 = 1e-6;
    let along = |h: f64| -> Iso3 {
        let moved: Vec<Psi> = psi
            .iter()
            .zip(psi_dot)
            .map(|(p, d)| Psi {
                theta_l: p.theta_l + h * d.theta_l_dot,
                delta: p.delta + h * d.delta_dot,
            })
            .collect();
        *end_disks_in_world(robot, &moved)
            .last()
            .expect("a robot has a segment")
    };
    let (plus, minus) = (along(H_S), along(-H_S));
    let r = |t: &Iso3| -> Mat3 { t.rotation.to_rotation_matrix().into_inner() };
    Twist {
        v: (plus.translation.vector - minus.translation.vector) / (2.0 * H_S),
        omega: so3_log(&(r(&plus) * r(&minus).transpose())) / (2.0 * H_S),
    }
}

/// `psi_dot` with every segment but the one at index `k` still.
fn segment_only(psi_dot: &[PsiDot], k: usize) -> Vec<PsiDot> {
    (0..psi_dot.len())
        .map(|j| {
            if j == k {
                psi_dot[j]
            } else {
                PsiDot::default()
            }
        })
        .collect()
}

/// One estimate's residual and the tip twist of each segment's own commanded motion.
struct Entry {
    t_s: f64,
    residual: Twist,
    per_segment: Vec<Twist>,
}

struct TipTwist {
    robot: Robot,
    sensors: SegmentSensors,
    estimator: Box<dyn TwistEstimator>,
    /// The same fit over the model's tip poses for the commanded ψ at the same instants, whose
    /// twist is then the model's (`model = "fit"`): a causal fit lags a changing velocity, and
    /// the lag is then in both and cancels; `None` compares with J(ψ)·ψ̇ at the instant.
    model_fit: Option<Box<dyn TwistEstimator>>,
    /// The commands of the samples not yet described by an estimate, oldest first.
    commands: VecDeque<(f64, Vec<Psi>, Vec<PsiDot>)>,
    window: DetectionWindow,
    hold_s: f64,
    level: f64,
    scoring: Scoring,
    /// Name the segment by the fit of the missing motion (else the most distal).
    blame_fit: bool,
    /// The estimates of the last hold, for the blame.
    recent: VecDeque<Entry>,
    /// The segment a detection blamed.
    blamed: Option<usize>,
    records: RecordLog,
    /// Length of the robot, m: weighs ω against v in the blame (a rotation of the tip by ω moves
    /// a point a robot's length away by about L·ω).
    length_m: f64,
}

impl TipTwist {
    fn new(
        robot: &Robot,
        estimator: Box<dyn TwistEstimator>,
        model_fit: Option<Box<dyn TwistEstimator>>,
        level: f64,
        hold_s: f64,
        scoring: Scoring,
        blame_fit: bool,
    ) -> Self {
        Self {
            robot: robot.clone(),
            sensors: SegmentSensors::whole_robot(robot),
            estimator,
            model_fit,
            commands: VecDeque::new(),
            window: DetectionWindow::new(hold_s),
            hold_s,
            level,
            scoring,
            blame_fit,
            recent: VecDeque::new(),
            blamed: None,
            records: RecordLog::new(),
            length_m: robot.segments.iter().map(|s| s.length_m).sum(),
        }
    }

    /// The segment whose own commanded motion, partly lost, best explains the residuals since
    /// `since_s`.
    fn blame(&self, since_s: f64) -> usize {
        let w = self.length_m;
        let flat = |t: &Twist| -> [f64; 6] {
            [
                t.v.x,
                t.v.y,
                t.v.z,
                w * t.omega.x,
                w * t.omega.y,
                w * t.omega.z,
            ]
        };
        let dot = |a: &[f64; 6], b: &[f64; 6]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let entries: Vec<&Entry> = self.recent.iter().filter(|e| e.t_s >= since_s).collect();
        let n = self.robot.n_segments();
        (1..=n)
            .map(|k| {
                let (mut du, mut uu, mut dd) = (0.0, 0.0, 0.0);
                for e in &entries {
                    let d = flat(&e.residual);
                    let u = flat(&e.per_segment[k - 1]);
                    du += dot(&d, &u);
                    uu += dot(&u, &u);
                    dd += dot(&d, &d);
                }
                // Δ ≈ −α·u_k, α ∈ [0, 1]: unexplained ‖Δ + α·u‖² = dd + 2α·du + α²·uu.
                let alpha = if uu > 0.0 {
                    (-du / uu).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (k, dd + 2.0 * alpha * du + alpha * alpha * uu)
            })
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map_or(n, |(k, _)| k)
    }
}

impl Detector for TipTwist {
    fn push(
        &mut self,
        sample: &Sample,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError> {
        self.commands
            .push_back((sample.t_s, sample.psi.clone(), sample.psi_dot.clone()));
        let Some((_, pose)) = self.sensors.relative(sample) else {
            return Ok(());
        };
        let model_est = self.model_fit.as_mut().map(|f| {
            let tip = *end_disks_in_world(&self.robot, &sample.psi)
                .last()
                .expect("a robot has a segment");
            f.push(&relative_pose(sample.t_s, &Iso3::identity(), &tip))
        });
        let Some(est) = self.estimator.push(&pose) else {
            return Ok(());
        };
        // The command at the instant the estimate describes.
        while self.commands.len() > 1 && self.commands[1].0 <= est.t_s + 1e-12 {
            self.commands.pop_front();
        }
        let (_, psi, psi_dot) = self.commands.front().expect("pushed above").clone();
        let model = match model_est {
            // Both fits see the same instants, so they complete together.
            Some(Some(m)) => m.twist,
            Some(None) => return Ok(()),
            None => model_tip_twist(&self.robot, &psi, &psi_dot),
        };
        // The turn about the tip's own axis is left out: the constant-curvature frames carry a
        // torsion convention (the end frame turns by −δ about its axis as δ changes) that a real
        // disk's orientation need not follow, while bending turns the axis itself.
        let z_tip = est.r_g_in_b * nalgebra::Vector3::z();
        let d_omega = est.twist.omega - model.omega;
        let residual = Twist {
            v: est.twist.v - model.v,
            omega: d_omega - z_tip * z_tip.dot(&d_omega),
        };
        let model_perp = Twist {
            v: model.v,
            omega: model.omega - z_tip * z_tip.dot(&model.omega),
        };
        let score = self.scoring.of(&residual, &model_perp);
        let per_segment = (0..psi.len())
            .map(|k| model_tip_twist(&self.robot, &psi, &segment_only(&psi_dot, k)))
            .collect();
        self.recent.push_back(Entry {
            t_s: est.t_s,
            residual,
            per_segment,
        });
        while self
            .recent
            .front()
            .is_some_and(|e| e.t_s < est.t_s - self.hold_s - 1e-9)
        {
            self.recent.pop_front();
        }
        let event = self
            .window
            .step(est.t_s, est.available_s, Some(score > self.level));
        let last = psi.len();
        self.records.push(SmdRecord {
            step: DetectorStep {
                t_s: est.t_s,
                available_s: est.available_s,
                score: Some(score),
                threshold: self.level,
                gate_open: true,
                omega_model_rad_s: model.omega.norm(),
                isa_expected: None,
                isa_sensed: None,
                event,
            },
            psi: psi[last - 1],
            psi_dot: psi_dot[last - 1],
        });
        if let Some(WindowEvent::Detected(detection)) = event {
            let segment = if self.blame_fit {
                self.blame(detection.window_start_t_s)
            } else {
                self.robot.n_segments()
            };
            self.blamed = Some(segment);
            events.push(PipelineEvent::Detected { segment, detection });
        }
        Ok(())
    }

    fn detection(&self, k: usize) -> Option<Detection> {
        (self.blamed == Some(k))
            .then(|| self.window.detection())
            .flatten()
    }

    fn monitored(&self, k: usize) -> bool {
        (1..=self.robot.n_segments()).contains(&k) && self.sensors.end.is_some()
    }

    fn records(&self, k: usize) -> &RecordLog {
        // One score for the whole robot, shown on every segment.
        if self.monitored(k) {
            &self.records
        } else {
            &NO_RECORDS
        }
    }

    fn threshold(&self, _k: usize) -> Option<f64> {
        Some(self.level)
    }

    fn describe(&self) -> String {
        format!(
            "the tip's twist against J(ψ)·ψ̇, {}",
            self.estimator.describe()
        )
    }

    fn delay_s(&self, dt_s: f64) -> f64 {
        self.estimator.delay_s(dt_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::THETA_0;

    fn robot() -> Robot {
        Robot::load(std::path::Path::new("scenes/robots/desectbot.toml")).unwrap()
    }

    #[test]
    fn the_model_twist_is_the_derivative_of_the_tip_pose_along_the_motion() {
        let robot = robot();
        let psi = Psi::from_deg_pairs(&[70.0, 20.0, 60.0, 110.0]);
        let psi_dot = vec![
            PsiDot {
                theta_l_dot: -0.3,
                delta_dot: 0.2,
            },
            PsiDot {
                theta_l_dot: 0.1,
                delta_dot: -0.4,
            },
        ];
        let twist = model_tip_twist(&robot, &psi, &psi_dot);
        // An independent route: the poses 1 ms apart along the motion, a forward difference.
        let at = |t: f64| {
            let p: Vec<Psi> = psi
                .iter()
                .zip(&psi_dot)
                .map(|(p, d)| Psi {
                    theta_l: p.theta_l + t * d.theta_l_dot,
                    delta: p.delta + t * d.delta_dot,
                })
                .collect();
            *end_disks_in_world(&robot, &p).last().unwrap()
        };
        let dt = 1e-3;
        let (a, b) = (at(0.0), at(dt));
        let v = (b.translation.vector - a.translation.vector) / dt;
        let ra = a.rotation.to_rotation_matrix().into_inner();
        let rb = b.rotation.to_rotation_matrix().into_inner();
        let omega = so3_log(&(rb * ra.transpose())) / dt;
        assert!(
            (v - twist.v).norm() < 2e-3 * twist.v.norm(),
            "{v} {}",
            twist.v
        );
        assert!((omega - twist.omega).norm() < 2e-3 * twist.omega.norm());
        // Linear in ψ̇: the segments' own twists add up to the whole.
        let only = |k: usize| model_tip_twist(&robot, &psi, &segment_only(&psi_dot, k));
        let (u1, u2) = (only(0), only(1));
        assert!((u1.v + u2.v - twist.v).norm() < 1e-6 * twist.v.norm());
        assert!((u1.omega + u2.omega - twist.omega).norm() < 1e-6 * twist.omega.norm());
    }

    #[test]
    fn a_still_robot_has_no_model_twist_and_a_straight_one_is_finite() {
        let robot = robot();
        let straight = vec![
            Psi {
                theta_l: THETA_0,
                delta: 0.0
            };
            2
        ];
        let still = vec![PsiDot::default(); 2];
        let t = model_tip_twist(&robot, &straight, &still);
        assert_eq!((t.v.norm(), t.omega.norm()), (0.0, 0.0));
        let moving = vec![
            PsiDot {
                theta_l_dot: -0.5,
                delta_dot: 0.0,
            };
            2
        ];
        let t = model_tip_twist(&robot, &straight, &moving);
        assert!(t.v.norm().is_finite() && t.v.norm() > 0.0);
        // Straight, bending both segments in one plane at 0.5 rad/s: the tip turns at 1 rad/s.
        assert!((t.omega.norm() - 1.0).abs() < 1e-6, "{}", t.omega.norm());
    }
}
