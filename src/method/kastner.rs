//! `kastner`: Kastner et al.'s model-residual detector (seed 004, Section 4) on the continuum
//! robot. The in-line load cells give every actuation line's tension; the free-motion model is
//! the robot file's statics (`kinematics::contact_residual`: the elastic energy of the
//! constant-curvature segments and the lines' virtual work, eq 5 quasi-statically, at the
//! commanded ψ — the actuators' encoder positions, which a stiff length servo holds there).
//! The residual is mapped to a force on each segment's end disk by virtual work (eqs 6–8). Eq 10
//! projects it onto the direction the end disk is commanded to move; on a continuum robot the
//! end-disk force that stands for a contact between disks can point anywhere (a rod at disk 4
//! of segment 2 reads as a force *against* the projection, docs/methods.md), so by default the
//! criteria use its magnitude and the magnitude of its derivative (`projected = true` is eq 10
//! as written). The criterion is one of eq 11 (the force), eq 12 (its derivative through
//! λ²s/(s+λ)²) or eq 13 (the derivative times the tracking error at acceleration level along
//! the path, from the trackers), against a level.
//!
//! Each segment's criterion is divided by its calibrated free-motion scale (the largest value
//! seen in free motion on calibration seeds, `CALIBRATION`), so one level (`level`, in those
//! units) serves every segment; decisions go from the distal end as `smd-cusum`'s do, or, with
//! `attribution = fit`, to the segment whose point force best explains the whole robot's
//! residual by virtual work (`kinematics::point_force_fit`), or, with `attribution = change`,
//! to the one that best explains how the residual changed across the alarm, read a moment
//! after it (`kastner/change.rs`; `kastner-staged` is that with eq 12's alarm). With
//! `identify_stiffness` the statics' stiffness is identified from the readings before the
//! first alarm (`kastner/residual.rs`).

mod change;
mod fit;
mod localizer;
mod residual;

pub use change::ResidualHistory;
pub use residual::LineResidual;

use std::collections::VecDeque;

use super::error::calibration_for;
use super::force_filter::ForceDerivative;
use super::{
    Bound, BuildContext, Built, MethodError, MethodInfo, ParamKind, ParamSpec, Params, MAX_SPAN_S,
};
use crate::detect::{Detection, DetectorStep, WindowEvent};
use crate::kinematics::{end_disk_in_base, end_force_in_base, ConstrainedSegment};
use crate::math::Vec3;
use crate::method::Detector;
use crate::pipeline::{
    PipelineError, PipelineEvent, RecordLog, SegmentSensors, SmdRecord, NO_RECORDS,
};
use crate::robot::{Robot, Segment};
use crate::sample::{Psi, PsiDot, Sample};
use change::{ChangeAttribution, ChangeSettings};
use fit::{best_fit_segment, FitRule};
use nalgebra::Vector2;

/// The criteria, as `criterion` names them.
const CRITERIA: &[&str] = &["force", "derivative", "controller", "either"];
/// How the touched segment is chosen, as `attribution` names them.
const ATTRIBUTIONS: &[&str] = &["distal", "fit", "hybrid", "change"];
/// The force's direction at the answered disk, as `force_fit` names them.
const FORCE_FITS: &[&str] = &["free", "normal"];
/// The free-motion model's actuation lines, as `line_friction` names them.
const LINE_MODELS: &[&str] = &["off", "robot"];
/// The presliding length of the lines' friction model, mm.
pub(super) const DEFAULT_PRESLIDING_MM: f64 = 0.2;

/// Chosen on calibration seeds 101..110 of single-seg1/2/3 and localize-seg1 at 0.5, 1 and 2×
/// (docs/methods.md): criterion `force` (eq 11), level 3 free-motion maxima, distal share 0.3 —
/// of force and derivative at levels 1.5, 3, 6 and shares 1, 0.5, 0.3, 0.15, the one with the
/// fewest wrong segments and no miss on segment 1.
const DEFAULT_LEVEL: f64 = 3.0;
const DEFAULT_DISTAL_SHARE: f64 = 0.3;
const DEFAULT_LAMBDA_PER_S: f64 = 20.0;
/// 0: a segment is watched whenever it is commanded to move. Chosen on calibration seeds
/// 101..110 (single-seg1/2/3, localize-seg1 and free motion at 0.5, 1, 2×; kastner-wall-x/z at
/// 0.5, 1×): against 2 mm/s, the same detections and no false alarm on the rod scenes, and
/// every wall contact at 0.5× detected instead of none (a segment's end disk moves at about
/// 1 mm/s there, docs/methods.md).
const DEFAULT_MIN_SPEED_MM_S: f64 = 0.0;
/// Eq 13 divides by the measured speed ‖ẋ‖: below this it is taken as this, m/s (the 2 mm/s
/// its calibration was made with).
const CONTROLLER_SPEED_FLOOR_M_S: f64 = 2e-3;
const DEFAULT_WINDOW_S: f64 = 0.15;
/// 1: the best fit itself. Of 1, 3, 10, 30, 100 on the calibration seeds (docs/methods.md),
/// larger ratios trade the distal segments' right answers for segment 1's one for one.
const DEFAULT_FIT_RATIO: f64 = 1.0;
/// `attribution = change`: chosen on calibration seeds 301..303 (single-seg1/2/3 with the rod
/// at every disk and at four instants) and 301..306 (localize-seg*), at 0.5, 1 and 2×, from
/// delays 0.025–0.1 s, baselines 0.05–0.15 s and margins 4, 9, 16 (docs/methods.md): the
/// shortest delay with the touched segment first in ≥ 95 % of those trials.
const DEFAULT_CHANGE_DELAY_S: f64 = 0.075;
const DEFAULT_CHANGE_BASELINE_S: f64 = 0.1;
/// 3σ of one degree of freedom, squared.
const DEFAULT_CHANGE_MARGIN: f64 = 9.0;
const DEFAULT_CHANGE_EVIDENCE: f64 = 16.0;
const DEFAULT_FORCE_DELAY_S: f64 = 0.3;
const DEFAULT_STIFFNESS_GUARD_S: f64 = 0.5;
/// The identified stiffness's correction starts beyond this share of eq 11's free-motion scale
/// (chosen on calibration seeds, docs/methods.md "`kastner-staged`'s stiffness").
const DEFAULT_STIFFNESS_BAND_SHARE: f64 = 0.5;

/// The parameters `kastner-staged` shares.
pub(super) const PARAM_LEVEL: ParamSpec = ParamSpec {
    name: "level",
    kind: ParamKind::Float(Bound::above(0.0, 1000.0)),
    default: "3",
    help: "detection level, in units of the criterion's largest free-motion value on \
           the calibration seeds",
};

pub(super) const PARAM_CHANGE_DELAY_S: ParamSpec = ParamSpec {
    name: "change_delay_s",
    kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
    default: "0.075",
    help: "attribution = change: how long after a segment goes over the level the \
           touched segment is chosen, s (the detection comes that much later)",
};

pub(super) const PARAM_CHANGE_BASELINE_S: ParamSpec = ParamSpec {
    name: "change_baseline_s",
    kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
    default: "0.1",
    help: "attribution = change: the change is taken from this long before the alarm, \
           s (the noise calibration is for 0.1 with the delay 0.075)",
};

pub(super) const PARAM_CHANGE_EVIDENCE: ParamSpec = ParamSpec {
    name: "change_evidence",
    kind: ParamKind::Float(Bound::within(0.0, 1e9)),
    default: "16",
    help: "attribution = change: how much more of the weighed change the best contact \
           must explain than no contact does for the alarm to stand, unless eq 11's \
           force is over the level too (χ² units; 0: every alarm stands)",
};

pub(super) const PARAM_CHANGE_MARGIN: ParamSpec = ParamSpec {
    name: "change_margin",
    kind: ParamKind::Float(Bound::above(0.0, 1e9)),
    default: "9",
    help: "attribution = change: how much more of the weighed change a more proximal \
           segment's best disk may leave unexplained than the best hypothesis and still \
           be blamed (χ² units; 9: 3σ of one degree of freedom)",
};

pub(super) const PARAM_FORCE_DELAY_S: ParamSpec = ParamSpec {
    name: "force_delay_s",
    kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
    default: "0.3",
    help: "attribution = change: how long after the detection the disk's answer is given, \
           with the point force whose virtual work the newest load-cell reading's residual \
           is, s (the disk is chosen at the detection)",
};

pub(super) const PARAM_FORCE_FIT: ParamSpec = ParamSpec {
    name: "force_fit",
    kind: ParamKind::Choice(FORCE_FITS),
    default: "normal",
    help: "attribution = change: the answer's force in any direction (free) or normal to the \
           backbone at the disk (normal: a rod's push on the rim, without friction along the \
           backbone)",
};

pub(super) const PARAM_STIFFNESS_SCALE: ParamSpec = ParamSpec {
    name: "stiffness_scale",
    // A robot file ten times off is past every robustness study (30 % is docs/methods.md's);
    // at 0.01 a trial ran 65 times as long, every alarm false.
    kind: ParamKind::Float(Bound::within(0.1, 10.0)),
    default: "1",
    help: "the model's bending stiffness as a multiple of the robot file's (robustness \
           studies; the calibrated scales are for 1)",
};

pub(super) const IDENTIFY_STIFFNESS_HELP: &str =
    "identify each segment's bending stiffness from the load cells while the robot moves free \
     (least squares on the readings older than stiffness_guard_s, held from the first alarm; \
     stiffness_scale is then the prior) and correct the model by it beyond stiffness_band";

const PARAM_IDENTIFY_STIFFNESS: ParamSpec = ParamSpec {
    name: "identify_stiffness",
    kind: ParamKind::Bool,
    default: "false",
    help: IDENTIFY_STIFFNESS_HELP,
};

pub(super) const PARAM_STIFFNESS_GUARD_S: ParamSpec = ParamSpec {
    name: "stiffness_guard_s",
    kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
    default: "0.5",
    help: "identify_stiffness: how old a reading must be to be taken in, s (a contact's first \
           readings must raise the alarm before they could be explained as stiffness)",
};

pub(super) const PARAM_STIFFNESS_BAND: ParamSpec = ParamSpec {
    name: "stiffness_band",
    kind: ParamKind::Float(Bound::within(0.0, 100.0)),
    default: "0.5",
    help: "identify_stiffness: the identified stiffness's change of a segment's residual is \
           left out up to this share of eq 11's free-motion scale (as a moment over the \
           segment's length: the load cells' bias and the model's own error stay within it) \
           and taken beyond it, where a force read off the residual takes all of it (0: all, \
           always)",
};

/// The share of the identified stiffness's correction the change attribution takes as its error
/// (chosen on calibration seeds, docs/methods.md "`kastner-staged`'s stiffness").
pub(super) const DEFAULT_STIFFNESS_DOUBT: f64 = 0.1;

pub(super) const PARAM_STIFFNESS_DOUBT: ParamSpec = ParamSpec {
    name: "stiffness_doubt",
    kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
    default: "0.1",
    help: "identify_stiffness: the share of the identified stiffness's correction the change \
           attribution takes as its error when it chooses the segment (the correction's change \
           across the alarm adds that share of itself to each entry's noise; 0: none)",
};

pub(super) const PARAM_LINE_FRICTION: ParamSpec = ParamSpec {
    name: "line_friction",
    kind: ParamKind::Choice(LINE_MODELS),
    default: "off",
    help: "the free-motion model's lines: ideal (off), or rubbing where they slide with \
           the robot file's line_friction and line_viscous_n_s_m, by the capstan law with \
           the sliding direction from the commanded motion (robot; for scenes that turn \
           [physics] line_friction on)",
};

pub(super) const PARAM_PRESLIDING_MM: ParamSpec = ParamSpec {
    name: "presliding_mm",
    kind: ParamKind::Float(Bound::within(1e-3, 100.0)),
    default: "0.2",
    help: "line_friction = robot: the sliding distance over which a line's friction \
           turns after a reversal (Dahl's presliding length), mm",
};

pub static KASTNER: MethodInfo = MethodInfo {
    name: "kastner",
    summary: "Kastner et al.'s model residual: load-cell tensions against the robot file's \
              statics, projected to a force on each end disk along its commanded motion, its \
              filtered derivative, times the tracking error (needs load cells); no localization \
              but with attribution = change, beyond segment 1",
    params: &[
        ParamSpec {
            name: "criterion",
            kind: ParamKind::Choice(CRITERIA),
            default: "force",
            help: "eq 11 (force), eq 12 (its filtered derivative), eq 13 (derivative × \
                   tracking error at acceleration level), or either of eqs 11 and 12 over the \
                   level (the larger of the two normalised)",
        },
        PARAM_LEVEL,
        ParamSpec {
            name: "lambda_per_s",
            kind: ParamKind::Float(Bound::above(0.0, 1e4)),
            default: "20",
            help: "bandwidth λ of eq 12's filter, 1/s (the calibration is for 20)",
        },
        ParamSpec {
            name: "min_speed_mm_s",
            kind: ParamKind::Float(Bound::within(0.0, 1e4)),
            default: "0",
            help: "commanded end-disk speed below which the segment is not watched, mm/s (0: \
                   whenever it is commanded to move; eq 10's projection and eq 13 need a path \
                   tangent)",
        },
        ParamSpec {
            name: "window_s",
            kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
            default: "0.15",
            help: "eq 13: window of the causal quadratic fit of the end disk's positions, s",
        },
        ParamSpec {
            name: "distal_share",
            kind: ParamKind::Float(Bound::above(0.0, 1000.0)),
            default: "0.3",
            help: "when a segment is over the level, the most distal one over this share of it \
                   is blamed (a contact loads the proximal segments' lines too); 1: the most \
                   distal over the level",
        },
        ParamSpec {
            name: "attribution",
            kind: ParamKind::Choice(ATTRIBUTIONS),
            default: "hybrid",
            help: "which segment a detection blames: the most distal over distal_share of the \
                   level (distal), the segment of the disk whose point force best explains the \
                   whole robot's residual by virtual work (fit), segment 1 where distal says \
                   so and else the best fit beyond it (hybrid), or the best fit of the \
                   residual's change across the alarm, weighed by its free-motion noise, read \
                   change_delay_s after the alarm (change)",
        },
        PARAM_CHANGE_DELAY_S,
        PARAM_CHANGE_BASELINE_S,
        PARAM_CHANGE_EVIDENCE,
        PARAM_CHANGE_MARGIN,
        PARAM_FORCE_DELAY_S,
        PARAM_FORCE_FIT,
        ParamSpec {
            name: "fit_ratio",
            kind: ParamKind::Float(Bound::above(0.0, 1000.0)),
            default: "1",
            help: "attribution = fit: the most proximal segment whose best disk leaves at most \
                   this many times the best hypothesis' unexplained residual is blamed (a distal \
                   hypothesis has more freedom and fits a proximal contact's noise too)",
        },
        ParamSpec {
            name: "projected",
            kind: ParamKind::Bool,
            default: "false",
            help: "eq 10 as written: the force along the commanded motion (false: its \
                   magnitude, and the magnitude of its derivative; a contact between disks reads \
                   as an end-disk force in any direction)",
        },
        PARAM_LINE_FRICTION,
        PARAM_PRESLIDING_MM,
        PARAM_STIFFNESS_SCALE,
        PARAM_IDENTIFY_STIFFNESS,
        PARAM_STIFFNESS_GUARD_S,
        PARAM_STIFFNESS_BAND,
        PARAM_STIFFNESS_DOUBT,
        ParamSpec {
            name: "calibrated",
            kind: ParamKind::Bool,
            default: "true",
            help: "divide by the calibrated free-motion scales (false: raw values in N, N/s, \
                   N/s², what examples/calibrate_kastner.rs measures)",
        },
    ],
    threshold: Some("level"),
    needs_load_cells: true,
    build,
};

/// Each criterion's largest free-motion value per segment, with the gate open, on calibration
/// seeds: force N, derivative N/s, controller N/s². `bajo2012`: `cargo run --release
/// --no-default-features --example calibrate_kastner -- free-motion 101 130` (speeds 0.5, 1
/// and 2×, default load cells futek-lsb200, λ = 20/s, magnitudes (not projected), ideal lines).
struct Scales {
    robot: &'static str,
    force_n: &'static [f64],
    derivative_n_s: &'static [f64],
    controller: &'static [f64],
    /// `attribution = change`: the RMS of each entry of the mean residual Q_C's change over
    /// 0.175 s (the default baseline and delay), N·m/rad: the same runs of the example
    /// (2026-12-24; every scale above it printed again as the table has it, but segment 3's
    /// force on bajo2012, now 1.3738e-2: the simulator moved since, the table is kept).
    residual_change: &'static [f64],
}

// DESectBot's 0.63660 N is a measurement that happens to read like 2/π.
#[allow(clippy::approx_constant)]
const CALIBRATION: &[Scales] = &[
    Scales {
        robot: "bajo2012",
        force_n: &[3.1912e-2, 1.4646e-2, 1.3518e-2],
        derivative_n_s: &[4.4443e-2, 1.4481e-2, 6.5898e-3],
        controller: &[1.7493, 7.7875e-1, 1.4165e-1],
        residual_change: &[
            3.0045e-5, 1.9659e-5, 1.0320e-5, 6.9813e-6, 7.6852e-6, 4.5378e-6,
        ],
    },
    // `-- desectbot-free 101 130` (2026-12-24, the SCD skeleton). The controller criterion is
    // 0 throughout: with the tip sensor alone no segment's ψ_c is sensed, so eq 13's tracking
    // error is never known; an infinite scale keeps it from ever detecting.
    Scales {
        robot: "desectbot",
        force_n: &[8.4066e-1, 6.3272e-1],
        derivative_n_s: &[2.3557, 1.3258],
        controller: &[f64::INFINITY, f64::INFINITY],
        residual_change: &[5.3589e-4, 5.1716e-4, 3.1128e-4, 3.5749e-4],
    },
    // The same on desectbot-ball.toml (2026-12-17, when it was desectbot.toml).
    Scales {
        robot: "desectbot-ball",
        force_n: &[8.3782e-1, 6.3660e-1],
        derivative_n_s: &[2.2806, 1.3345],
        controller: &[f64::INFINITY, f64::INFINITY],
        residual_change: &[5.0997e-4, 5.1584e-4, 3.0740e-4, 3.6221e-4],
    },
];

/// The same with `line_friction = robot` (presliding 0.2 mm) on scenes that turn the lines'
/// friction on (`[physics] line_friction = "robot"`, the robot files' μ = 0.15):
/// `calibrate_kastner -- free-motion 101 130 robot` (2026-12-18), `-- desectbot-free 101 130
/// robot` (2026-12-24, the SCD skeleton; desectbot-ball's on 2026-12-18).
const CALIBRATION_LINE_FRICTION: &[Scales] = &[
    Scales {
        robot: "bajo2012",
        force_n: &[2.6344e-2, 1.4881e-2, 1.2526e-2],
        derivative_n_s: &[4.4991e-2, 3.0334e-2, 8.9768e-3],
        controller: &[1.7452, 1.2598, 2.9572e-1],
        residual_change: &[
            2.6507e-5, 2.5385e-5, 1.7439e-5, 1.0929e-5, 7.9997e-6, 3.5586e-6,
        ],
    },
    Scales {
        robot: "desectbot",
        force_n: &[8.9732e-1, 7.4594e-1],
        derivative_n_s: &[2.4532, 1.4717],
        controller: &[f64::INFINITY, f64::INFINITY],
        residual_change: &[5.2493e-4, 5.6355e-4, 4.5599e-4, 5.4811e-4],
    },
    Scales {
        robot: "desectbot-ball",
        force_n: &[9.1997e-1, 7.8948e-1],
        derivative_n_s: &[2.5005, 1.4752],
        controller: &[f64::INFINITY, f64::INFINITY],
        residual_change: &[5.6630e-4, 5.4446e-4, 4.8127e-4, 5.0851e-4],
    },
];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Criterion {
    Force,
    Derivative,
    Controller,
    /// Eq 11 or eq 12, each over its own scale.
    Either,
}

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    build_with(ctx, params, None)
}

/// `kastner` with, for `attribution = change`, segment 1's disk from `segment_1` (the load
/// cells cannot tell its disks apart; `kastner-staged` gives `beam`'s).
pub(super) fn build_with(
    ctx: &BuildContext<'_>,
    params: &Params,
    segment_1: Option<Box<dyn crate::method::Localizer>>,
) -> Result<Built, PipelineError> {
    let criterion = match params.choice("criterion").unwrap_or("force") {
        "derivative" => Criterion::Derivative,
        "controller" => Criterion::Controller,
        "either" => Criterion::Either,
        _ => Criterion::Force,
    };
    // The model's robot: the file's, its stiffness scaled where asked.
    let scaled;
    let robot = match params.f64("stiffness_scale") {
        Some(scale) if scale != 1.0 => {
            scaled = ctx.robot.with_stiffness_scaled(scale);
            &scaled
        }
        _ => ctx.robot,
    };
    let attribution = match params.choice("attribution").unwrap_or("hybrid") {
        "fit" => Attribution::Fit,
        "distal" => Attribution::Distal,
        "change" => Attribution::Change,
        _ => Attribution::Hybrid,
    };
    let line_friction = params.choice("line_friction") == Some("robot");
    let calibrated = params.bool("calibrated").unwrap_or(true);
    let scales = || {
        calibration_for(
            if line_friction {
                CALIBRATION_LINE_FRICTION
            } else {
                CALIBRATION
            },
            |s| s.robot,
            KASTNER.name,
            &robot.name,
            "calibrate_kastner",
        )
    };
    // The change's noise is needed whether or not the criterion is scaled.
    let change_sigma: &[f64] = if attribution == Attribution::Change {
        let sigma = scales()?.residual_change;
        if sigma.len() != 2 * robot.n_segments() {
            return Err(MethodError::Invalid {
                method: KASTNER.name.into(),
                message: format!(
                    "attribution = change: no noise calibration of the residual's change for \
                     robot {:?}; run examples/calibrate_kastner.rs",
                    robot.name
                ),
            }
            .into());
        }
        sigma
    } else {
        &[]
    };
    // (the criterion's scales, eq 11's beside eq 12's for `either`)
    let (per_segment, force_scales): (&[f64], &[f64]) = if calibrated {
        let scales = scales()?;
        match criterion {
            Criterion::Force => (scales.force_n, &[]),
            Criterion::Derivative => (scales.derivative_n_s, &[]),
            Criterion::Controller => (scales.controller, &[]),
            Criterion::Either => (scales.derivative_n_s, scales.force_n),
        }
    } else {
        (&[], &[])
    };
    let config = Config {
        criterion,
        attribution,
        change: ChangeSettings {
            baseline_s: params
                .f64("change_baseline_s")
                .unwrap_or(DEFAULT_CHANGE_BASELINE_S),
            delay_s: params
                .f64("change_delay_s")
                .unwrap_or(DEFAULT_CHANGE_DELAY_S),
            margin: params.f64("change_margin").unwrap_or(DEFAULT_CHANGE_MARGIN),
            evidence: params
                .f64("change_evidence")
                .unwrap_or(DEFAULT_CHANGE_EVIDENCE),
            stiffness_doubt: params
                .f64("stiffness_doubt")
                .unwrap_or(DEFAULT_STIFFNESS_DOUBT),
        },
        fit_ratio: params.f64("fit_ratio").unwrap_or(DEFAULT_FIT_RATIO),
        distal_share: params.f64("distal_share").unwrap_or(DEFAULT_DISTAL_SHARE),
        projected: params.bool("projected").unwrap_or(false),
        level: params.f64("level").unwrap_or(DEFAULT_LEVEL),
        lambda_per_s: params.f64("lambda_per_s").unwrap_or(DEFAULT_LAMBDA_PER_S),
        min_speed_m_s: params
            .f64("min_speed_mm_s")
            .unwrap_or(DEFAULT_MIN_SPEED_MM_S)
            * 1e-3,
        window_s: params.f64("window_s").unwrap_or(DEFAULT_WINDOW_S),
        presliding_m: line_friction
            .then(|| params.f64("presliding_mm").unwrap_or(DEFAULT_PRESLIDING_MM) * 1e-3),
        stiffness_guard_s: params.bool("identify_stiffness").unwrap_or(false).then(|| {
            params
                .f64("stiffness_guard_s")
                .unwrap_or(DEFAULT_STIFFNESS_GUARD_S)
        }),
    };
    // The identified stiffness corrects the model beyond half of eq 11's free-motion scale (as a
    // moment over the segment's length): what the file's model leaves within is the load cells'
    // bias and the model's own error, which the calibrated level already tolerates (residual.rs,
    // `StiffnessId`).
    let band_share = params
        .f64("stiffness_band")
        .unwrap_or(DEFAULT_STIFFNESS_BAND_SHARE);
    let band_n_m: Vec<f64> = match (calibrated, config.stiffness_guard_s) {
        (true, Some(_)) => scales()?
            .force_n
            .iter()
            .zip(&robot.segments)
            .map(|(f, seg)| band_share * f * seg.length_m)
            .collect(),
        _ => Vec::new(),
    };
    // The change's fit names the disk too, beyond segment 1.
    let localizer = (attribution == Attribution::Change).then(|| {
        Box::new(localizer::ChangeLocalizer::new(
            robot,
            // Its guard is the detector's and the change's delay: at the detection it has taken
            // in what the detector had at the alarm.
            config.lines(robot, config.change.delay_s, &band_n_m),
            ChangeAttribution::new(config.change, change_sigma),
            params.f64("force_delay_s").unwrap_or(DEFAULT_FORCE_DELAY_S),
            // Chosen on calibration seeds (docs/methods.md, "`kastner-staged`'s force").
            params.choice("force_fit").unwrap_or("normal") == "normal",
            segment_1,
        )) as Box<dyn crate::method::Localizer>
    });
    Ok(Built {
        detector: Box::new(Kastner::new(
            robot,
            config,
            [per_segment, force_scales],
            change_sigma,
            config.lines(robot, 0.0, &band_n_m),
        )),
        localizer,
        pipeline: None,
    })
}

/// How a detection picks its segment (`attribution`). Hybrid by default: on calibration seeds
/// 101..110 (single-seg1/2/3, localize-seg1, kastner-wall-x/-z at 0.5, 1, 2×) the touched
/// segment came first in 163 of 180 trials, against 122 for the distal rule and 131 for the fit
/// alone, which blames a distal segment for most segment-1 contacts (docs/methods.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Attribution {
    /// The most distal segment over `distal_share` of the level.
    Distal,
    /// The segment of the best-fitting point force.
    Fit,
    /// Segment 1 where the distal rule says segment 1, else the best fit among the others.
    Hybrid,
    /// The best fit of the residual's change across the alarm, read a moment after it.
    Change,
}

#[derive(Debug, Clone, Copy)]
struct Config {
    criterion: Criterion,
    attribution: Attribution,
    fit_ratio: f64,
    /// `attribution = change`.
    change: ChangeSettings,
    distal_share: f64,
    projected: bool,
    level: f64,
    lambda_per_s: f64,
    min_speed_m_s: f64,
    window_s: f64,
    /// The lines' presliding length where the model has their friction, m.
    presliding_m: Option<f64>,
    /// Where the stiffness is identified: how old a reading must be to be taken in, s.
    stiffness_guard_s: Option<f64>,
}

impl Config {
    /// The free-motion model, its stiffness identified with the guard lengthened by `lag_s` and
    /// applied beyond `band_n_m` per segment.
    fn lines(&self, robot: &Robot, lag_s: f64, band_n_m: &[f64]) -> LineResidual {
        let lines = LineResidual::new(robot, self.presliding_m);
        match self.stiffness_guard_s {
            Some(guard_s) => lines.identifying(robot, guard_s + lag_s, band_n_m),
            None => lines,
        }
    }
}

/// The criteria's raw values for one segment at one instant.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct KastnerValues {
    /// Eq 10: the force the end disk exerts along its commanded motion, N.
    force_n: f64,
    /// Eq 12: its filtered derivative, N/s.
    derivative_n_s: f64,
    /// Eq 13: the derivative times the tracking error at acceleration level along the path over
    /// the measured speed, N/s².
    controller: f64,
    /// Whether the commanded end-disk speed was enough to define the path.
    moving: bool,
}

/// The detector.
struct Kastner {
    robot: Robot,
    config: Config,
    channels: Vec<Channel>,
    /// The first sample's instant, and whether any load-cell reading has come since.
    first_t_s: Option<f64>,
    readings_seen: bool,
    /// The commanded ψ and the mean residual Q_C over the last sample's readings.
    residual: Option<(Vec<Psi>, nalgebra::DVector<f64>)>,
    /// The free-motion model: the robot file's statics over ideal or rubbing lines.
    lines: LineResidual,
    /// `attribution = change`: the residual's recent past.
    change: Option<ChangeAttribution>,
    /// When a segment went over the level with no segment chosen since, s.
    armed_at_s: Option<f64>,
}

/// How long a stream may go without a load-cell reading before the method says it cannot run:
/// longer than any preset's period and latency.
const NO_READINGS_S: f64 = 0.5;

struct Channel {
    segment: Segment,
    sensors: SegmentSensors,
    /// Free-motion scale of the criterion, in its units (`either`: eq 12's).
    scale: f64,
    /// `either`: eq 11's, N.
    force_scale: f64,
    /// Eq 11's largest normalised value over the sample's readings (`either`; else 0).
    force_now: f64,
    /// Eq 12 on the projected force, or on each component of the end-disk force in {B}.
    filter: ForceDerivative,
    filters: [ForceDerivative; 3],
    /// (instant, measured end-disk position, the model's for the commanded ψ), in {B}.
    positions: VecDeque<(f64, Vec3, Vec3)>,
    values: KastnerValues,
    /// The normalised score the last sample ended with, and whether it was fresh.
    score: f64,
    detection: Option<Detection>,
    records: RecordLog,
}

impl Kastner {
    /// `scales`: the criterion's free-motion scale per segment, and eq 11's for `either`.
    fn new(
        robot: &Robot,
        config: Config,
        scales: [&[f64]; 2],
        change_sigma: &[f64],
        lines: LineResidual,
    ) -> Self {
        let change = (config.attribution == Attribution::Change)
            .then(|| ChangeAttribution::new(config.change, change_sigma));
        let channels = (1..=robot.n_segments())
            .map(|k| Channel {
                segment: robot.segments[k - 1].clone(),
                sensors: SegmentSensors::of(robot, k),
                scale: scales[0].get(k - 1).copied().unwrap_or(1.0),
                force_scale: scales[1].get(k - 1).copied().unwrap_or(1.0),
                force_now: 0.0,
                filter: ForceDerivative::new(config.lambda_per_s),
                filters: std::array::from_fn(|_| ForceDerivative::new(config.lambda_per_s)),
                positions: VecDeque::new(),
                values: KastnerValues::default(),
                score: 0.0,
                detection: None,
                records: RecordLog::new(),
            })
            .collect();
        Self {
            robot: robot.clone(),
            config,
            channels,
            first_t_s: None,
            readings_seen: false,
            residual: None,
            lines,
            change,
            armed_at_s: None,
        }
    }

    /// Takes the sample's load-cell readings and tracker poses into every channel's values;
    /// returns each segment's largest normalised score over the sample (None: not watched).
    fn update(&mut self, sample: &Sample) -> Result<Vec<Option<f64>>, PipelineError> {
        let n = self.robot.n_segments();
        let first = *self.first_t_s.get_or_insert(sample.t_s);
        self.readings_seen |= !sample.load_cells.is_empty();
        if !self.readings_seen && sample.t_s - first > NO_READINGS_S {
            return Err(MethodError::Invalid {
                method: KASTNER.name.into(),
                message: format!(
                    "no load-cell reading in the first {NO_READINGS_S} s of the stream: it needs \
                     the tensions of the actuation lines (a scene's [sensors] load_cells; \
                     replayed logs carry none)"
                ),
            }
            .into());
        }
        let mut best: Vec<Option<f64>> = vec![None; n];
        let mut readings = Vec::with_capacity(sample.load_cells.len());
        let mut corrections = Vec::new();
        for ch in &mut self.channels {
            ch.force_now = 0.0;
        }
        for reading in &sample.load_cells {
            let (psi, q_c) = self.lines.at(&self.robot, sample, reading);
            for (i, ch) in self.channels.iter_mut().enumerate() {
                let (f_in_base, along, moving) = ch.end_force(
                    psi[i],
                    sample.psi_dot[i],
                    Vector2::new(q_c[2 * i], q_c[2 * i + 1]),
                    self.config.min_speed_m_s,
                )?;
                let t = reading.t_s;
                let (force_n, derivative_n_s) = if self.config.projected {
                    (along, ch.filter.push(t, along))
                } else {
                    let d = Vec3::from_fn(|c, _| ch.filters[c].push(t, f_in_base[c]));
                    (f_in_base.norm(), d.norm())
                };
                ch.values.force_n = force_n;
                ch.values.moving = moving;
                ch.values.derivative_n_s = derivative_n_s;
                let s = match self.config.criterion {
                    Criterion::Force => force_n / ch.scale,
                    Criterion::Derivative => derivative_n_s / ch.scale,
                    Criterion::Either => (derivative_n_s / ch.scale).max(force_n / ch.force_scale),
                    Criterion::Controller => continue,
                };
                if moving {
                    if self.config.criterion == Criterion::Either {
                        ch.force_now = ch.force_now.max(force_n / ch.force_scale);
                    }
                    best[i] = Some(best[i].map_or(s, |b: f64| b.max(s)));
                }
            }
            readings.push(q_c);
            corrections.extend(self.lines.correction());
        }
        if self.config.attribution != Attribution::Distal {
            if let Some(mean) = residual::mean_of(readings.iter()) {
                if let Some(change) = &mut self.change {
                    let correction = residual::mean_of(corrections.iter());
                    change.push(sample.t_s, &mean, correction.as_ref());
                }
                self.residual = Some((sample.psi.clone(), mean));
            }
        }
        for (i, ch) in self.channels.iter_mut().enumerate() {
            ch.values.controller =
                ch.controller(sample, i, self.config.window_s, self.config.min_speed_m_s);
            if self.config.criterion == Criterion::Controller && ch.values.moving {
                best[i] = Some(ch.values.controller / ch.scale);
            }
        }
        Ok(best)
    }
}

impl Channel {
    /// Eq 8: the residual as the force the end disk exerts on its surroundings, in {B}, and
    /// eq 10: its component along the commanded motion (a contact that resists the motion reads
    /// positive); whether the commanded motion is fast enough to define that direction.
    fn end_force(
        &self,
        psi: Psi,
        psi_dot: PsiDot,
        q_c: Vector2<f64>,
        min_speed_m_s: f64,
    ) -> Result<(Vec3, f64, bool), PipelineError> {
        let seg = &self.segment;
        let length_m = seg.length_m;
        let kin_err = |source| PipelineError::Kinematics { segment: 0, source };
        let j = ConstrainedSegment::free(length_m)
            .map_err(kin_err)?
            .jacobian_v(psi);
        let v_d = j * Vector2::new(psi_dot.theta_l_dot, psi_dot.delta_dot);
        let f_by_robot =
            -end_force_in_base(length_m, psi, q_c, 1e-3 * length_m).map_err(kin_err)?;
        let speed = v_d.norm();
        if speed < min_speed_m_s.max(1e-12) {
            return Ok((f_by_robot, 0.0, false));
        }
        Ok((f_by_robot, f_by_robot.dot(&(v_d / speed)), true))
    }

    /// Eq 13 at this sample: the latest force derivative times (ẍ_d − ẍ)·t_d / ‖ẋ‖, from causal
    /// quadratic fits of the measured and the model's end-disk positions over `window_s`
    /// (the same fit on both, so the fit's lag cancels in the difference).
    fn controller(&mut self, sample: &Sample, i: usize, window_s: f64, min_speed_m_s: f64) -> f64 {
        let Some((_, measured)) = self.sensors.relative(sample) else {
            return 0.0;
        };
        let model = end_disk_in_base(&self.segment, sample.psi[i])
            .translation
            .vector;
        let t = sample.t_s;
        self.positions.push_back((t, measured.p_g_in_b, model));
        while self
            .positions
            .front()
            .is_some_and(|(t0, _, _)| t - t0 > window_s + 1e-9)
        {
            self.positions.pop_front();
        }
        let (Some((v, a)), Some((v_d, a_d))) = (
            quadratic_rates(self.positions.iter().map(|(t, p, _)| (*t, *p)), t),
            quadratic_rates(self.positions.iter().map(|(t, _, m)| (*t, *m)), t),
        ) else {
            return 0.0;
        };
        let speed_d = v_d.norm();
        let floor = min_speed_m_s.max(CONTROLLER_SPEED_FLOOR_M_S);
        if speed_d < floor {
            return 0.0;
        }
        let t_d = v_d / speed_d;
        let speed = v.norm().max(floor);
        self.values.derivative_n_s * ((a_d - a).dot(&t_d) / speed)
    }
}

/// Velocity and acceleration at `t_now` of a least-squares quadratic through `points`
/// (instant, position); `None` with fewer than four points or a degenerate spread.
fn quadratic_rates(points: impl Iterator<Item = (f64, Vec3)>, t_now: f64) -> Option<(Vec3, Vec3)> {
    let mut m = nalgebra::Matrix3::<f64>::zeros();
    let mut rhs = nalgebra::Matrix3::<f64>::zeros();
    let mut count = 0;
    for (t, p) in points {
        let tau = t - t_now;
        let basis = nalgebra::Vector3::new(1.0, tau, tau * tau);
        m += basis * basis.transpose();
        rhs += basis * p.transpose();
        count += 1;
    }
    if count < 4 {
        return None;
    }
    let coef = m.try_inverse()? * rhs; // rows: constant, slope, curvature; columns: x, y, z
    let v = Vec3::new(coef[(1, 0)], coef[(1, 1)], coef[(1, 2)]);
    let a = Vec3::new(coef[(2, 0)], coef[(2, 1)], coef[(2, 2)]) * 2.0;
    Some((v, a))
}

/// What `attribution = change` says once its delay has passed.
enum ChangeAnswer {
    /// The segment (1-based, detected or not) whose contact explains the change.
    Segment(usize),
    /// No contact explains the change better than noise does: the alarm is dropped.
    Nothing,
    /// No residual to read (no load-cell reading yet).
    NoResidual,
}

/// The most proximal segment the margin admits on the residual's change across the alarm at
/// `armed_at_s`, if a contact explains `evidence` more of the change than no contact does or
/// `force_over` (eq 11 over the level: a load that built up too slowly to change much) (change.rs).
fn change_answer(
    robot: &Robot,
    residual: Option<&(Vec<Psi>, nalgebra::DVector<f64>)>,
    change: &ChangeAttribution,
    armed_at_s: f64,
    force_over: bool,
) -> ChangeAnswer {
    let Some((psi, q_c)) = residual else {
        return ChangeAnswer::NoResidual;
    };
    let Some(dq) = change.change(armed_at_s, q_c) else {
        return ChangeAnswer::NoResidual;
    };
    let rule = FitRule::Margin(change.settings.margin);
    let weights = change.weights_at(armed_at_s);
    let Some((k, left)) = best_fit_segment(robot, psi, &dq, rule, Some(&weights), |_| true) else {
        return ChangeAnswer::NoResidual;
    };
    let unexplained = dq.component_mul(&weights).norm_squared();
    if force_over || unexplained - left >= change.settings.evidence {
        ChangeAnswer::Segment(k)
    } else {
        ChangeAnswer::Nothing
    }
}

impl Detector for Kastner {
    /// Scores first, then one decision: the most distal segment with evidence, when any is over
    /// the level.
    fn push(
        &mut self,
        sample: &Sample,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError> {
        let best = self.update(sample)?;
        let level = self.config.level;
        for (i, ch) in self.channels.iter_mut().enumerate() {
            ch.score = best[i].unwrap_or(0.0);
            ch.records.push(SmdRecord {
                step: DetectorStep {
                    t_s: sample.t_s,
                    available_s: sample.t_s,
                    score: best[i],
                    threshold: level,
                    gate_open: best[i].is_some(),
                    omega_model_rad_s: 0.0,
                    isa_expected: None,
                    isa_sensed: None,
                    event: None,
                },
                psi: sample.psi[i],
                psi_dot: sample.psi_dot[i],
            });
        }
        // A contact on segment k loads the lines of k and of every proximal segment, never a
        // distal one's (their shapes are held relative to their own bases): when any segment is
        // over the level, the most distal one with evidence (over `distal_share` of the level)
        // is the one touched.
        let undetected = |c: &Channel| c.detection.is_none();
        if self.armed_at_s.is_none()
            && self
                .channels
                .iter()
                .any(|c| undetected(c) && c.score > level)
        {
            self.armed_at_s = Some(sample.t_s);
            // The identified stiffness is what free motion gave before the alarm.
            self.lines.hold_at(sample.t_s);
        }
        // The segment is chosen at the crossing, or (`change`) its delay after it.
        let delay_s = self.change.as_ref().map_or(0.0, |c| c.settings.delay_s);
        let due = self
            .armed_at_s
            .filter(|t0| sample.t_s - t0 >= delay_s - 1e-9);
        if let Some(armed_at_s) = due {
            let share = self.config.distal_share.min(1.0) * level;
            let distal = (0..self.channels.len())
                .rev()
                .find(|&i| undetected(&self.channels[i]) && self.channels[i].score >= share);
            let fit = |from: usize| {
                let (psi, q_c) = self.residual.as_ref()?;
                best_fit_segment(
                    &self.robot,
                    psi,
                    q_c,
                    FitRule::Ratio(self.config.fit_ratio),
                    None,
                    |k| k >= from && undetected(&self.channels[k - 1]),
                )
                .map(|(k, _)| k - 1)
            };
            let blamed = match (&self.change, self.config.attribution) {
                (Some(change), _) => {
                    let force_over = self
                        .channels
                        .iter()
                        .any(|c| undetected(c) && c.force_now > level);
                    match change_answer(
                        &self.robot,
                        self.residual.as_ref(),
                        change,
                        armed_at_s,
                        force_over,
                    ) {
                        ChangeAnswer::Nothing => None,
                        ChangeAnswer::Segment(k) => {
                            Some(k - 1).filter(|&i| undetected(&self.channels[i]))
                        }
                        ChangeAnswer::NoResidual => distal,
                    }
                }
                (None, Attribution::Hybrid) if distal == Some(0) => distal,
                (None, Attribution::Hybrid) => fit(2).or(distal),
                (None, Attribution::Fit | Attribution::Change) => fit(1).or(distal),
                (None, Attribution::Distal) => distal,
            };
            self.armed_at_s = None;
            if blamed.is_none() && self.channels.iter().all(undetected) {
                // No contact: the robot was moving free after all.
                self.lines.resume();
            }
            // Its window runs from the alarm to the choice (one instant without a delay).
            if let Some(i) = blamed {
                let d = Detection {
                    window_start_t_s: armed_at_s,
                    window_start_available_s: armed_at_s,
                    detected_t_s: sample.t_s,
                    detected_available_s: sample.t_s,
                };
                let ch = &mut self.channels[i];
                ch.detection = Some(d);
                if let Some(r) = ch.records.last_mut() {
                    r.step.event = Some(WindowEvent::Detected(d));
                }
                events.push(PipelineEvent::Detected {
                    segment: i + 1,
                    detection: d,
                });
            }
        }
        Ok(())
    }

    fn detection(&self, k: usize) -> Option<Detection> {
        self.channels.get(k.wrapping_sub(1))?.detection
    }

    fn monitored(&self, k: usize) -> bool {
        self.channels
            .get(k.wrapping_sub(1))
            .is_some_and(|c| c.sensors.monitored())
    }

    fn records(&self, k: usize) -> &RecordLog {
        self.channels
            .get(k.wrapping_sub(1))
            .map_or(&NO_RECORDS, |c| &c.records)
    }

    fn threshold(&self, _k: usize) -> Option<f64> {
        Some(self.config.level)
    }

    fn describe(&self) -> String {
        let c = match self.config.criterion {
            Criterion::Force => "eq 11 (projected force)",
            Criterion::Derivative => "eq 12 (filtered force derivative)",
            Criterion::Controller => "eq 13 (derivative × tracking error)",
            Criterion::Either => "eq 11 or eq 12, the first over the level",
        };
        format!("load-cell residual against the robot file's statics, {c}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kinematics::disk_position_jacobian;
    use nalgebra::DVector;

    /// No contact is a hypothesis: a change the noise explains drops the alarm, unless eq 11's
    /// force is over the level; a point force's change names its segment; and a change taken
    /// from before the alarm leaves the residual's standing part out.
    #[test]
    fn the_change_names_a_contact_and_drops_what_noise_explains() {
        let (robot, psi) = fit::bent_bajo2012();
        let sigma = 1e-5;
        let settings = ChangeSettings {
            baseline_s: 0.1,
            delay_s: 0.075,
            margin: 9.0,
            evidence: 16.0,
            stiffness_doubt: 0.0,
        };
        let mut change = ChangeAttribution::new(settings, &[sigma; 6]);
        // A standing residual (the model's own error), far larger than the noise.
        let standing = DVector::from_vec(vec![3e-4, -1e-4, 2e-4, 5e-5, -8e-5, 4e-5]);
        for i in 0..40 {
            change.push(i as f64 * 0.0125, &standing, None);
        }
        let armed_at_s = 0.4;
        let answer = |q: &DVector<f64>, force_over| {
            change_answer(
                &robot,
                Some(&(psi.clone(), q.clone())),
                &change,
                armed_at_s,
                force_over,
            )
        };
        // Noise of a few σ in every entry: no contact explains it 16 better.
        let noise = DVector::from_vec(vec![1.0, -1.5, 0.5, 1.2, -0.7, 0.9]) * sigma;
        assert!(matches!(
            answer(&(&standing + &noise), false),
            ChangeAnswer::Nothing
        ));
        assert!(matches!(
            answer(&(&standing + &noise), true),
            ChangeAnswer::Segment(_)
        ));
        // A force at segment 3's disk 4 on top of the standing residual names segment 3.
        let f = disk_position_jacobian(&robot, &psi, 3, 4).transpose()
            * DVector::from_vec(vec![0.02, -0.01, 0.015]);
        assert!(matches!(
            answer(&(&standing + &f + &noise), false),
            ChangeAnswer::Segment(3)
        ));
        // Without a residual there is nothing to read.
        assert!(matches!(
            change_answer(&robot, None, &change, armed_at_s, false),
            ChangeAnswer::NoResidual
        ));
    }
}
