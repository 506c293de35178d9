//! `beam`: a localizer that models the touched segment as an elastic beam pushed at one disk
//! (docs/methods.md "`beam`", `kinematics::BeamSegment`), with a detector borrowed from another
//! method (`kastner` by default).
//!
//! When a segment detects, every disk j of it is a hypothesis. For each tracker sample of the
//! next `evidence_s`, each hypothesis fits the force on disk j and the total bending that put
//! the sensed end disk where it is, relative to the sensed base (so the proximal segments move
//! as their sensors say), and places disk j in the tracker frame with the fit's uncertainty. A
//! contact holds its disk against the obstacle, which does not move: the hypothesis whose disk
//! stays on one plane across the way it was moving is the likely one. Each hypothesis's log
//! posterior falls by its fit cost and by its disk's stationarity cost (both halves of sums of
//! squares, `kinematics::stationarity_cost`), scaled by the samples' correlation time; the
//! answer is the most probable disk, its probability, the posterior, and the mean fitted force.
//! Beside the disks, two hypotheses say "no contact on this segment": none at all, and a
//! contact on a more distal segment whose load reaches this segment's end disk (A3). Over one
//! window from the first detection on, every segment's hypotheses together give the arm's
//! posterior: which segment the one contact is on, or none (`segment_posterior`).

use std::collections::VecDeque;

use super::{
    kastner, Bound, BuildContext, Built, MethodConfig, MethodInfo, ParamKind, ParamSpec, Params,
    MAX_SPAN_S,
};
use crate::detect::Detection;
use crate::kinematics::{
    contact_residual, disk_in_base, disk_in_world, elastic_gradient, point_force_fit,
    point_force_log_bayes_factor, BeamSegment, Bend, CapstanLines, FitScales,
};
use crate::localize::Localization;
use crate::math::{Iso3, Mat3, Rot3, Vec3};
use crate::method::Localizer;
use crate::pipeline::{PipelineError, SegmentSensors};
use crate::robot::{Robot, Segment};
use crate::sample::{LoadCellReading, Psi, Sample};
use nalgebra::DVector;
use posterior::{arm_posterior, log_mean_exp, log_sum_exp, normalized, Odds, Weighed};

mod posterior;

pub static BEAM: MethodInfo = MethodInfo {
    name: "beam",
    summary: "a detector's detections localized by an elastic-beam model of the segment pushed \
              at each disk: the disk that stays still against the obstacle, a posterior over \
              the disks and the fitted force",
    params: PARAMS,
    threshold: None,
    needs_load_cells: true,
    build,
};

const DETECTORS: &[&str] = &["kastner", "smd-cusum", "paper"];
const FORCES: &[&str] = &["load-cells", "beam"];

static PARAMS: &[ParamSpec] = &[
    ParamSpec {
        name: "detector",
        kind: ParamKind::Choice(DETECTORS),
        default: "kastner",
        help: "the method whose detections are localized (with its default parameters)",
    },
    ParamSpec {
        name: "evidence_s",
        kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
        default: "0.6",
        help: "how long after a detection the posterior gathers samples before it answers, s",
    },
    ParamSpec {
        name: "evidence_mm",
        kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
        default: "0",
        help: "the posterior answers sooner once the commanded robot has moved the segment's end \
               disk this far since the detection (0: after evidence_s only), without the arm's \
               posterior if its window is still open, mm",
    },
    ParamSpec {
        name: "position_mm",
        kind: ParamKind::FloatPerSegment(Bound::within(1e-3, 100.0)),
        default: "0.2/0.2/0.5",
        help: "scale of the end disk's sensed position relative to its base, per segment (by \
               default a segment beyond the third takes the third's), mm",
    },
    ParamSpec {
        name: "angle_deg",
        kind: ParamKind::FloatPerSegment(Bound::within(1e-3, 90.0)),
        default: "0.2/0.2/0.5",
        help: "scale of the end disk's sensed tilt relative to its base, per segment (by default \
               a segment beyond the third takes the third's), °",
    },
    ParamSpec {
        name: "bend_deg",
        kind: ParamKind::Float(Bound::within(1e-3, 90.0)),
        default: "1",
        help: "prior on the segment's total bending away from the commanded, °",
    },
    ParamSpec {
        name: "force_n",
        kind: ParamKind::Float(Bound::within(1e-3, 100.0)),
        default: "1",
        help: "prior on each component of the contact force, N",
    },
    ParamSpec {
        name: "normal",
        kind: ParamKind::Choice(&["commanded", "sensed-base"]),
        default: "commanded",
        help: "each disk's normal: its motion on the commanded robot, or on the segment's sensed \
               base carrying its commanded arc",
    },
    ParamSpec {
        name: "normal_span_s",
        kind: ParamKind::FloatPerSegment(Bound::above(0.0, MAX_SPAN_S)),
        default: "0.5/0.5/1",
        help: "the span before the detection the normals' motion is taken over, per segment (by \
               default a segment beyond the third takes the third's), s",
    },
    ParamSpec {
        name: "slack_mm",
        kind: ParamKind::Float(Bound::within(1e-3, 100.0)),
        default: "0.1",
        help: "how far the touching disk may roll or sink across the obstacle's plane, mm",
    },
    ParamSpec {
        name: "compliance_mm_n",
        kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
        default: "0",
        help: "the obstacle's compliance the touching disk may sink by in proportion to its \
               force, a half-normal prior's scale (0: a rigid obstacle), mm/N",
    },
    ParamSpec {
        name: "temperature",
        kind: ParamKind::FloatPerSegment(Bound::within(1e-3, 1000.0)),
        default: "0.25/0.7/1",
        help: "the disk posterior's log weights over this before they are normalized, per \
               segment (below 1 sharpens it; the answered disk is the same at any temperature; \
               by default a segment beyond the third takes the third's)",
    },
    ParamSpec {
        name: "correlation_s",
        kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
        default: "0.05",
        help: "samples closer than this count as one piece of evidence, s",
    },
    ParamSpec {
        name: "fit_weight",
        kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
        default: "0",
        help: "weight of the fits' own cost in the posterior beside the disk's stationarity",
    },
    ParamSpec {
        name: "load_cells_nm",
        kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
        default: "0",
        help: "the free-motion statics' error in each entry of the load cells' residual, which \
               then weighs every disk and no contact by how a point force there explains it \
               (0: the load cells give only the force), N·m/rad",
    },
    ParamSpec {
        name: "no_contact",
        kind: ParamKind::Choice(&["motion", "fit", "both"]),
        default: "both",
        help: "what weighs no contact: the disks' motion, the fits' evidence, or both",
    },
    ParamSpec {
        name: "distal_s",
        kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
        default: "1",
        help: "a more distal segment detected before this one, still gathering or answered at \
               most this long before this segment's evidence began, is a hypothesis too: its \
               contact loads this segment's end disk, which is then no contact of its own (0: \
               not weighed), s",
    },
    ParamSpec {
        name: "arm_proximal",
        kind: ParamKind::Choice(&["held", "held-or-none", "load", "load-or-none"]),
        default: "load-or-none",
        help: "in the arm's posterior (segment_posterior), what a contact does to a more proximal \
               segment's end disk: holds it (a contact there), loads it (a force there), either \
               or nothing seen (…-or-none)",
    },
    ParamSpec {
        name: "arm_mm",
        kind: ParamKind::Float(Bound::within(0.0, 1000.0)),
        default: "15",
        help: "the arm's window (segment_posterior) gathers until the commanded robot has moved \
               its tip this far since the window began (or has stopped), and at least \
               evidence_s; the answers wait for it (0: evidence_s), mm",
    },
    ParamSpec {
        name: "gather",
        kind: ParamKind::Choice(&["window", "evidence"]),
        default: "window",
        help: "how long a segment's disks and force gather: until the answer, over the arm's \
               whole window (window), or for evidence_s (evidence)",
    },
    ParamSpec {
        name: "arm_max_s",
        kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
        default: "3",
        help: "the arm's window's longest span, however little the command moved, s",
    },
    ParamSpec {
        name: "reference_s",
        kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
        default: "0",
        help: "how long before a detection the sensed end pose is taken as contact-free, to \
               remove the trackers' slowly varying bias (0: not removed), s",
    },
    ParamSpec {
        name: "line_friction",
        kind: ParamKind::Choice(&["off", "robot"]),
        default: "off",
        help: "the statics' lines, for the load cells' force and the kastner detector: ideal \
               (off) or rubbing by the robot file's friction (robot, kastner's capstan model)",
    },
    ParamSpec {
        name: "force",
        kind: ParamKind::Choice(FORCES),
        default: "load-cells",
        help: "the contact force reported: from the load cells through the statics (the beam's \
               fit where none are mounted) or the beam's fit",
    },
    ParamSpec {
        name: "stiffness_scale",
        // A robot file ten times off is past every robustness study (30 % is docs/methods.md's);
        // at 0.01 a trial ran 65 times as long, every alarm false.
        kind: ParamKind::Float(Bound::within(0.1, 10.0)),
        default: "1",
        help: "the model's EI over the robot file's (to measure a wrong stiffness)",
    },
];

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let detector_name = params.choice("detector").unwrap_or("kastner");
    let rubbing = params.choice("line_friction") == Some("robot");
    let detector = if rubbing && detector_name == "kastner" {
        let config = MethodConfig::parse("kastner:line_friction=robot")?;
        (config.info.build)(ctx, &config.params)?
    } else {
        (MethodConfig::parse(detector_name)?.info.build)(ctx, &Params::default())?
    };
    let mm = 1e-3;
    let config = Config {
        evidence_s: params.f64("evidence_s").unwrap_or(0.6),
        evidence_m: params.f64("evidence_mm").unwrap_or(0.0) * mm,
        slack_m: params.f64("slack_mm").unwrap_or(0.1) * mm,
        compliance_m_per_n: params.f64("compliance_mm_n").unwrap_or(0.0) * mm,
        correlation_s: params.f64("correlation_s").unwrap_or(0.05),
        reference_s: params.f64("reference_s").unwrap_or(0.0),
        fit_weight: params.f64("fit_weight").unwrap_or(0.0),
        load_cells_nm: params.f64("load_cells_nm").unwrap_or(0.0),
        distal_s: params.f64("distal_s").unwrap_or(1.0),
        arm_m: params.f64("arm_mm").unwrap_or(15.0) * mm,
        arm_max_s: params.f64("arm_max_s").unwrap_or(3.0),
        gather_to_answer: params.choice("gather").unwrap_or("window") == "window",
        arm_proximal: match params.choice("arm_proximal").unwrap_or("load-or-none") {
            "held" => ArmProximal::Held,
            "held-or-none" => ArmProximal::HeldOrNone,
            "load" => ArmProximal::Load,
            _ => ArmProximal::LoadOrNone,
        },
        no_contact: match params.choice("no_contact").unwrap_or("both") {
            "motion" => NoContact::Motion,
            "fit" => NoContact::Fit,
            _ => NoContact::Both,
        },
        stiffness_scale: params.f64("stiffness_scale").unwrap_or(1.0),
        force_from_load_cells: params.choice("force").unwrap_or("load-cells") == "load-cells",
        normal_from_sensed_base: params.choice("normal").unwrap_or("commanded") == "sensed-base",
        rubbing,
    };
    let n_segments = ctx.robot.n_segments();
    // Given: one for all, or one per segment. The defaults are bajo2012's three; a robot with
    // more segments gives the others the last.
    let per_segment =
        |key: &'static str, default: &[f64]| match params.f64_per_segment(key, n_segments) {
            Some(v) if v.len() == n_segments => Ok(v),
            Some(v) => Err(PipelineError::PerSegmentCount {
                what: key,
                given: v.len(),
                segments: n_segments,
            }),
            None => Ok((0..n_segments)
                .map(|i| default[i.min(default.len() - 1)])
                .collect()),
        };
    let position_mm = per_segment("position_mm", &[0.2, 0.2, 0.5])?;
    let angle_deg = per_segment("angle_deg", &[0.2, 0.2, 0.5])?;
    let normal_span_s = per_segment("normal_span_s", &[0.5, 0.5, 1.0])?;
    let temperature = per_segment("temperature", &TEMPERATURE)?;
    let bend_rad = params.f64("bend_deg").unwrap_or(1.0).to_radians();
    let force_n = params.f64("force_n").unwrap_or(1.0);
    let per_channel = (0..n_segments)
        .map(|i| PerSegment {
            scales: FitScales {
                position_m: position_mm[i] * mm,
                angle_rad: angle_deg[i].to_radians(),
                bend_rad,
                force_n,
            },
            normal_span_s: normal_span_s[i],
            temperature: temperature[i],
        })
        .collect();
    Ok(Built {
        detector: detector.detector,
        localizer: Some(Box::new(BeamLocalizer::new(ctx.robot, config, per_channel))),
        pipeline: None,
    })
}

#[derive(Debug, Clone, Copy)]
struct Config {
    evidence_s: f64,
    /// The commanded motion of the end disk after which the evidence is complete (0: none).
    evidence_m: f64,
    slack_m: f64,
    /// The prior scale of the obstacle's compliance, m/N (0: rigid).
    compliance_m_per_n: f64,
    correlation_s: f64,
    reference_s: f64,
    fit_weight: f64,
    /// The statics' error per entry of the load cells' residual, N·m/rad (0: not weighed).
    load_cells_nm: f64,
    no_contact: NoContact,
    /// How long a distal segment's answer counts as a hypothesis of this segment's (0: never).
    distal_s: f64,
    /// What the arm's posterior weighs on a segment proximal to the contact.
    arm_proximal: ArmProximal,
    /// The commanded motion of the tip after which the arm's window is complete (0: at
    /// `evidence_s`), and the window's longest span.
    arm_m: f64,
    arm_max_s: f64,
    /// A segment's disks gather until its answer (the arm's window closes), not `evidence_s`.
    gather_to_answer: bool,
    stiffness_scale: f64,
    force_from_load_cells: bool,
    normal_from_sensed_base: bool,
    /// The statics' lines rub (`line_friction = robot`).
    rubbing: bool,
}

/// A contact's load on a more proximal segment's end disk, in the arm's posterior: held there
/// (as a contact at the end disk) or pushed there (the fits' evidence of a force only); either
/// of them or else not seen (a mixture with none, so a load too small to see costs ln 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum ArmProximal {
    Held,
    HeldOrNone,
    Load,
    LoadOrNone,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum NoContact {
    Motion,
    Fit,
    Both,
}

/// What is chosen per segment: the fit's scales of the sensed end pose, and the normals' span.
#[derive(Debug, Clone, Copy)]
struct PerSegment {
    scales: FitScales,
    normal_span_s: f64,
    /// The disk posterior's log weights are divided by it before they are normalized.
    temperature: f64,
}

/// The beam localizer on every segment of a robot.
pub struct BeamLocalizer {
    config: Config,
    robot: Robot,
    channels: Vec<Channel>,
    /// The lines' friction for the load cells' force, moved along by every sample's command.
    lines: Option<CapstanLines>,
    /// Every segment's `stiffness_scale`, for the load cells' statics.
    stiffness_scale: Vec<f64>,
    /// The arm's windows, oldest first (one per detection that found none gathering).
    arm_windows: Vec<ArmWindow>,
}

struct Channel {
    sensors: SegmentSensors,
    segment: Segment,
    beam: BeamSegment,
    own: PerSegment,
    /// (t, base pose, end disk in the base, commanded ψ) over the last `own.normal_span_s` and
    /// the reference time.
    recent: VecDeque<Recent>,
    evidence: Option<Evidence>,
    /// The newest answer, as a proximal segment weighs it.
    answered: Option<DistalClaim>,
    /// This segment's evidence in the arm's gathering window (`ArmWindow`).
    arm: Option<Evidence>,
}

/// Below this commanded speed of the tip the command has stopped, m/s (the rod scenes' slowest
/// command moves it about 12 mm/s after the contact).
const ARM_STOPPED_M_S: f64 = 1e-3;

/// The disk posterior's temperature per segment (`temperature`; a segment beyond the third
/// takes the third's), chosen on calibration seeds by the true disk's mean log-loss
/// (docs/decisions.md, "`beam`").
const TEMPERATURE: [f64; 3] = [0.25, 0.7, 1.0];

/// Every segment's evidence over the same span, from a detection on: one contact on the arm,
/// on some segment at some disk, or none.
#[derive(Debug, Clone)]
struct ArmWindow {
    started_s: f64,
    /// The commanded robot's tip when it began (none without a sample before it), and at the
    /// newest sample.
    tip_at_start: Option<Vec3>,
    tip_last: Option<(f64, Vec3)>,
    /// Once complete: no contact on the arm (index 0) and a contact on segment m (index m).
    posterior: Option<Vec<f64>>,
}

/// A segment's contact as a more proximal segment weighs it (`distal_s`).
#[derive(Debug, Clone, Copy)]
struct DistalClaim {
    /// When its evidence began (the detection) and as of when it stands.
    detected_s: f64,
    t_s: f64,
    /// Its log Bayes factor against none of a contact beyond its disk 1.
    log_bf: f64,
}

#[derive(Debug, Clone)]
struct Recent {
    t_s: f64,
    base: Iso3,
    end_in_b: Iso3,
    /// Every segment's commanded ψ and the robot's base in the tracker frame.
    psi_all: Vec<Psi>,
    robot_base: Iso3,
}

/// What a detection's hypotheses have gathered so far.
struct Evidence {
    /// Gathers until its owner closes it (the arm's window), not by `evidence_s`.
    open_ended: bool,
    /// What the sensed end pose in {B_k} is multiplied by on the right to remove the trackers'
    /// bias: the contact-free model's pose at the reference over the sensed one there.
    bias_removal: Iso3,
    started_s: f64,
    /// The segment's end disk on the commanded robot at the detection (none without a sample
    /// before it), and whether it has since moved `evidence_m` (the evidence is then complete).
    end_commanded_at_start: Option<Vec3>,
    moved_enough: bool,
    /// Disk j's normal (index j − 1), in the tracker frame.
    normals: Vec<Vec3>,
    /// Per disk: fit cost so far, and (position, covariance) in the tracker frame per sample.
    fit_cost: Vec<f64>,
    /// The trackers' log evidence so far: per disk, and of no contact.
    log_evidence: Vec<f64>,
    free_log_evidence: f64,
    /// Per disk and sample, the contact-free fit's disk less the commanded robot's, with the
    /// contact fit's covariance, in the tracker frame: without a contact it stays on one plane
    /// across the way the command moves the disk.
    free_offsets: Vec<Vec<(Vec3, Mat3)>>,
    /// The same against the commanded arc on the segment's sensed base: without a contact of
    /// its own, whatever holds its base.
    free_offsets_on_base: Vec<Vec<(Vec3, Mat3)>>,
    /// The load cells' log Bayes factor of a force at each disk against none so far, and how
    /// many readings it has weighed.
    load_cell_log_bf: Vec<f64>,
    readings: usize,
    positions: Vec<Vec<(Vec3, Mat3)>>,
    /// Per disk and sample, the contact fit's force on the disk, N, in the tracker frame (how
    /// hard it pushes into a soft obstacle).
    pushes: Vec<Vec<Vec3>>,
    /// Per disk, the newest sample's fitted force, N, in {B_k}.
    forces_in_b: Vec<Vec3>,
    /// The load cells' residual Q_C (eq 5) over the last `correlation_s`: (t, Q_C).
    residuals: VecDeque<(f64, DVector<f64>)>,
    /// {B_k} in the robot's base at the newest sample, from the trackers.
    r_bk_in_b1: Rot3,
    /// The newest sample's commanded ψ of every segment.
    psi: Vec<Psi>,
    samples: usize,
    /// The newest gathered sample's time, and the newest sample's.
    last_t_s: f64,
    now_s: f64,
}

impl BeamLocalizer {
    fn new(robot: &Robot, config: Config, per_segment: Vec<PerSegment>) -> Self {
        let channels = (1..=robot.n_segments())
            .zip(per_segment)
            .map(|(k, own)| {
                let segment = robot.segments[k - 1].clone();
                Channel {
                    own,
                    sensors: SegmentSensors::of(robot, k),
                    beam: BeamSegment::of(&segment).with_stiffness_scaled(config.stiffness_scale),
                    segment,
                    recent: VecDeque::new(),
                    evidence: None,
                    answered: None,
                    arm: None,
                }
            })
            .collect();
        Self {
            config,
            robot: robot.clone(),
            channels,
            lines: (config.rubbing && config.force_from_load_cells)
                .then(|| CapstanLines::new(robot, kastner::DEFAULT_PRESLIDING_MM * 1e-3)),
            stiffness_scale: vec![config.stiffness_scale; robot.n_segments()],
            arm_windows: Vec::new(),
        }
    }

    /// The commanded robot's tip (the last segment's end disk) in the robot's base.
    fn tip_commanded(&self, psi: &[Psi]) -> Vec3 {
        let k = self.robot.n_segments();
        disk_in_world(&self.robot, psi, k, self.robot.segments[k - 1].disks)
            .translation
            .vector
    }

    /// The newest kept sample's commanded ψ of every segment.
    fn latest_psi(&self) -> Option<Vec<Psi>> {
        self.channels
            .iter()
            .filter_map(|c| c.recent.back())
            .max_by(|a, b| a.t_s.total_cmp(&b.t_s))
            .map(|r| r.psi_all.clone())
    }

    /// The load cells' residual Q_C (eq 5) of one reading at the sample's commanded ψ (the
    /// reading's own where a controller corrected it): the ideal lines' statics, or with the
    /// lines' friction as it stands after this sample.
    fn residual(&self, sample: &Sample, reading: &LoadCellReading) -> DVector<f64> {
        // The model's stiffness, as off as `stiffness_scale` makes the beam's.
        let scale = &self.stiffness_scale;
        let psi = match reading.psi_actuated.is_empty() {
            true => &sample.psi,
            false => &reading.psi_actuated,
        };
        let tension_n = &reading.tension_n;
        match &self.lines {
            None => contact_residual(&self.robot, psi, tension_n, scale),
            Some(lines) => {
                elastic_gradient(&self.robot, psi, scale)
                    + lines.generalized_force(&self.robot, psi, &sample.psi_dot, tension_n)
            }
        }
    }
}

impl Channel {
    /// Each disk's direction of motion on the free model over the last `span_s`, in the
    /// tracker frame: the whole robot's commanded arcs on the sensed robot base, or the sensed
    /// base of the segment carrying its commanded arc.
    fn normals(
        &self,
        robot: &Robot,
        k: usize,
        span_s: f64,
        sensed_base: bool,
    ) -> Option<Vec<Vec3>> {
        let now = self.recent.back()?;
        let then = self.before(now.t_s - span_s)?;
        let at = |r: &Recent, j: usize| {
            let pose = if sensed_base {
                r.base * disk_in_base(&self.segment, self.own_psi(r), j)
            } else {
                r.robot_base * disk_in_world(robot, &r.psi_all, k, j)
            };
            pose.translation.vector
        };
        Some(
            (1..=self.segment.disks)
                .map(|j| {
                    (at(now, j) - at(then, j))
                        .try_normalize(1e-12)
                        .unwrap_or_else(Vec3::z)
                })
                .collect(),
        )
    }
}

impl Channel {
    /// This segment's commanded ψ at a kept sample.
    fn own_psi(&self, r: &Recent) -> Psi {
        r.psi_all[self.sensors.segment - 1]
    }

    /// The newest kept sample at or before `t_s`, or the oldest kept.
    fn before(&self, t_s: f64) -> Option<&Recent> {
        self.recent
            .iter()
            .rev()
            .find(|r| r.t_s <= t_s)
            .or(self.recent.front())
    }

    /// The right factor that takes the sensed end pose at `reference_s` before `t_s` to the
    /// contact-free beam's best fit there (identity without a reference).
    fn bias_removal(&self, t_s: f64, reference_s: f64, scales: &FitScales) -> Iso3 {
        if reference_s <= 0.0 {
            return Iso3::identity();
        }
        let Some(r) = self.before(t_s - reference_s) else {
            return Iso3::identity();
        };
        let free =
            self.beam
                .fit_point_load(&r.end_in_b, Bend::of_psi(self.own_psi(r)), None, scales);
        let model = self.beam.shape(free.bend, None).disks_in_b[self.segment.disks];
        r.end_in_b.inverse() * model
    }
}

/// One sample's fits of a segment under every hypothesis, with one bias removal: what each
/// evidence gathering it adds (the own and the arm's evidence share them when their bias
/// removal is the same, as it is by default).
struct SampleFits {
    bias_removal: Iso3,
    free_log_evidence: f64,
    /// Per disk: the contact fit and, in the tracker frame, its disk and covariance, the
    /// contact-free fit's disk less the commanded robot's and less the arc on the sensed base.
    disks: Vec<DiskFit>,
    /// Per load-cell reading of this sample and disk, the readings' log Bayes factor (none
    /// unless `load_cells_nm` weighs them).
    load_cell_log_bf: Vec<Vec<f64>>,
}

struct DiskFit {
    cost: f64,
    log_evidence: f64,
    position: Vec3,
    cov: Mat3,
    push: Vec3,
    force_in_b: Vec3,
    free_offset: Vec3,
    free_offset_on_base: Vec3,
}

impl Channel {
    /// Whether `ev` gathers this sample (segment i + 1's), its clock moved to it.
    fn gathers(
        &self,
        ev: &mut Evidence,
        robot: &Robot,
        config: &Config,
        sample: &Sample,
        i: usize,
    ) -> bool {
        ev.now_s = sample.t_s;
        // Until the answer, the own evidence gathers as long as the arm's window does (which
        // spans at least evidence_s): `poll` then takes it whole.
        let to_answer = config.gather_to_answer && config.evidence_m <= 0.0;
        if !ev.open_ended
            && !to_answer
            && (ev.moved_enough || sample.t_s > ev.started_s + config.evidence_s)
        {
            return false;
        }
        if let Some(start) = ev
            .end_commanded_at_start
            .filter(|_| config.evidence_m > 0.0 && !ev.open_ended)
        {
            let end_commanded = disk_in_world(robot, &sample.psi, i + 1, self.segment.disks)
                .translation
                .vector;
            if (end_commanded - start).norm() > config.evidence_m {
                ev.moved_enough = true;
                return false;
            }
        }
        true
    }

    /// Segment i + 1's fits of one sample (its base and end disk in it), the sensed end pose
    /// multiplied on the right by `bias_removal`.
    #[allow(clippy::too_many_arguments)]
    fn sample_fits(
        &self,
        robot: &Robot,
        config: &Config,
        sample: &Sample,
        i: usize,
        (base, end_in_b): (Iso3, Iso3),
        bias_removal: Iso3,
        residuals: &[(f64, DVector<f64>)],
    ) -> SampleFits {
        let psi = sample.psi[i];
        let end_in_b = end_in_b * bias_removal;
        let rot = base.rotation.to_rotation_matrix();
        let free = self
            .beam
            .fit_point_load(&end_in_b, Bend::of_psi(psi), None, &self.own.scales);
        let free_shape = self.beam.shape(free.bend, None);
        let robot_base = self
            .sensors
            .robot_base_pose(sample)
            .unwrap_or(Iso3::identity());
        let disks = (1..=self.segment.disks)
            .map(|j| {
                let fit = self.beam.fit_point_load(
                    &end_in_b,
                    Bend::of_psi(psi),
                    Some(j),
                    &self.own.scales,
                );
                let y_free = base * free_shape.disks_in_b[j];
                let commanded = robot_base * disk_in_world(robot, &sample.psi, i + 1, j);
                let on_base = base * disk_in_base(&self.segment, psi, j);
                DiskFit {
                    cost: fit.cost,
                    log_evidence: fit.log_evidence,
                    position: (base * nalgebra::Point3::from(fit.disk_in_b)).coords,
                    cov: rot * fit.disk_cov_in_b * rot.transpose(),
                    push: rot * fit.force_in_b,
                    force_in_b: fit.force_in_b,
                    free_offset: y_free.translation.vector - commanded.translation.vector,
                    free_offset_on_base: y_free.translation.vector - on_base.translation.vector,
                }
            })
            .collect();
        let weighed = if config.load_cells_nm > 0.0 {
            residuals
        } else {
            &[]
        };
        let load_cell_log_bf = weighed
            .iter()
            .map(|(_, q)| {
                (1..=self.segment.disks)
                    .map(|j| {
                        point_force_log_bayes_factor(
                            robot,
                            &sample.psi,
                            q,
                            i + 1,
                            j,
                            config.load_cells_nm,
                            self.own.scales.force_n,
                        )
                    })
                    .collect()
            })
            .collect();
        SampleFits {
            bias_removal,
            free_log_evidence: free.log_evidence,
            disks,
            load_cell_log_bf,
        }
    }
}

impl Evidence {
    /// Adds one sample's fits (and its load cells' readings) to the hypotheses.
    fn add(
        &mut self,
        fits: &SampleFits,
        config: &Config,
        sample: &Sample,
        robot_base_to_base: Option<Rot3>,
        residuals: &[(f64, DVector<f64>)],
    ) {
        self.free_log_evidence += fits.free_log_evidence;
        for (j, d) in fits.disks.iter().enumerate() {
            self.fit_cost[j] += d.cost;
            self.log_evidence[j] += d.log_evidence;
            self.positions[j].push((d.position, d.cov));
            self.pushes[j].push(d.push);
            self.forces_in_b[j] = d.force_in_b;
            self.free_offsets[j].push((d.free_offset, d.cov));
            self.free_offsets_on_base[j].push((d.free_offset_on_base, d.cov));
        }
        // One entry per reading where `load_cells_nm` weighs them, none otherwise.
        for reading in &fits.load_cell_log_bf {
            for (sum, bf) in self.load_cell_log_bf.iter_mut().zip(reading) {
                *sum += bf;
            }
        }
        self.readings += fits.load_cell_log_bf.len();
        if config.force_from_load_cells {
            self.residuals.extend(residuals.iter().cloned());
            while self
                .residuals
                .front()
                .is_some_and(|(t, _)| *t < sample.t_s - config.correlation_s)
            {
                self.residuals.pop_front();
            }
        }
        if let Some(r) = robot_base_to_base {
            self.r_bk_in_b1 = r;
        }
        self.psi.clone_from(&sample.psi);
        self.samples += 1;
        self.last_t_s = sample.t_s;
    }
}

impl Channel {
    /// A detection's hypotheses at `t_s` before any sample (none without the normals' span).
    fn start_evidence(
        &self,
        robot: &Robot,
        config: &Config,
        t_s: f64,
        open_ended: bool,
    ) -> Option<Evidence> {
        let k = self.sensors.segment;
        let normals = self.normals(
            robot,
            k,
            self.own.normal_span_s,
            config.normal_from_sensed_base,
        )?;
        let n = self.segment.disks;
        let end_commanded_at_start = self
            .recent
            .back()
            .map(|r| disk_in_world(robot, &r.psi_all, k, n).translation.vector);
        Some(Evidence {
            open_ended,
            bias_removal: self.bias_removal(t_s, config.reference_s, &self.own.scales),
            started_s: t_s,
            end_commanded_at_start,
            moved_enough: false,
            normals,
            fit_cost: vec![0.0; n],
            log_evidence: vec![0.0; n],
            free_log_evidence: 0.0,
            free_offsets: vec![Vec::new(); n],
            free_offsets_on_base: vec![Vec::new(); n],
            load_cell_log_bf: vec![0.0; n],
            readings: 0,
            positions: vec![Vec::new(); n],
            pushes: vec![Vec::new(); n],
            forces_in_b: vec![Vec3::zeros(); n],
            residuals: VecDeque::new(),
            r_bk_in_b1: Rot3::identity(),
            psi: Vec::new(),
            samples: 0,
            last_t_s: t_s,
            now_s: t_s,
        })
    }
}

impl Localizer for BeamLocalizer {
    fn push(&mut self, sample: &Sample) -> Result<(), PipelineError> {
        let config = self.config;
        if let Some(lines) = self.lines.as_mut() {
            lines.slide_to(&self.robot, &sample.psi);
        }
        let gathering = self
            .channels
            .iter()
            .any(|c| c.evidence.is_some() || c.arm.is_some());
        let weigh_load_cells = config.load_cells_nm > 0.0;
        let residuals: Vec<(f64, DVector<f64>)> =
            if (config.force_from_load_cells || weigh_load_cells) && gathering {
                sample
                    .load_cells
                    .iter()
                    .map(|r| (r.t_s, self.residual(sample, r)))
                    .collect()
            } else {
                Vec::new()
            };
        for (i, ch) in self.channels.iter_mut().enumerate() {
            let (Some(base), Some(end)) =
                (ch.sensors.base_pose(sample), ch.sensors.end_pose(sample))
            else {
                continue;
            };
            let end_in_b = base.inverse() * end;
            ch.recent.push_back(Recent {
                t_s: sample.t_s,
                base,
                end_in_b,
                psi_all: sample.psi.clone(),
                robot_base: ch
                    .sensors
                    .robot_base_pose(sample)
                    .unwrap_or(Iso3::identity()),
            });
            let keep_s = config.reference_s.max(ch.own.normal_span_s) + 0.05;
            while ch
                .recent
                .front()
                .is_some_and(|r| r.t_s < sample.t_s - keep_s)
            {
                ch.recent.pop_front();
            }
            // The own evidence and the arm's: the same fits where their bias removal is.
            let mut own = ch.evidence.take();
            let mut arm = ch.arm.take();
            let robot_base_to_base = ch
                .sensors
                .robot_base_pose(sample)
                .map(|rb| (rb.inverse() * base).rotation.to_rotation_matrix());
            let mut fits: Option<SampleFits> = None;
            for ev in [own.as_mut(), arm.as_mut()].into_iter().flatten() {
                if !ch.gathers(ev, &self.robot, &config, sample, i) {
                    continue;
                }
                if fits
                    .as_ref()
                    .is_none_or(|f| f.bias_removal != ev.bias_removal)
                {
                    fits = Some(ch.sample_fits(
                        &self.robot,
                        &config,
                        sample,
                        i,
                        (base, end_in_b),
                        ev.bias_removal,
                        &residuals,
                    ));
                }
                if let Some(f) = &fits {
                    ev.add(f, &config, sample, robot_base_to_base, &residuals);
                }
            }
            (ch.evidence, ch.arm) = (own, arm);
        }
        // The arm's window, once its span has passed: its posterior; its evidence is dropped.
        let tip = self.tip_commanded(&sample.psi);
        let closing = self.arm_windows.last_mut().is_some_and(|w| {
            let span_s = sample.t_s - w.started_s;
            let moved = w
                .tip_at_start
                .is_none_or(|start| (tip - start).norm() >= config.arm_m);
            // A command that has stopped adds no evidence: the window need not wait for it.
            let stopped = w.tip_last.is_none_or(|(t_s, last)| {
                (tip - last).norm() < ARM_STOPPED_M_S * (sample.t_s - t_s)
            });
            w.tip_last = Some((sample.t_s, tip));
            w.posterior.is_none()
                && span_s >= config.evidence_s
                && (moved || stopped || span_s >= config.arm_max_s)
        });
        if closing {
            let odds: Vec<Option<Odds>> = self
                .channels
                .iter_mut()
                .map(|c| c.arm.take().and_then(|e| e.odds(&config)))
                .collect();
            if let Some(w) = self.arm_windows.last_mut() {
                w.posterior = Some(arm_posterior(&odds, config.arm_proximal));
            }
        }
        Ok(())
    }

    fn localize(
        &mut self,
        k: usize,
        detection: &Detection,
    ) -> Result<Option<Localization>, PipelineError> {
        let t_s = detection.detected_available_s;
        let Some(ch) = self.channels.get(k.wrapping_sub(1)) else {
            return Ok(None);
        };
        let own = ch.start_evidence(&self.robot, &self.config, t_s, false);
        self.channels[k - 1].evidence = own;
        // The whole arm's window: every segment's evidence from the first detection on.
        if self
            .arm_windows
            .last()
            .is_none_or(|w| w.posterior.is_some())
        {
            let tip_at_start = self.latest_psi().map(|psi| self.tip_commanded(&psi));
            self.arm_windows.push(ArmWindow {
                started_s: t_s,
                tip_at_start,
                tip_last: tip_at_start.map(|tip| (t_s, tip)),
                posterior: None,
            });
            for ch in &mut self.channels {
                ch.arm = ch.start_evidence(&self.robot, &self.config, t_s, true);
            }
        }
        Ok(None)
    }

    fn poll(&mut self, k: usize) -> Result<Option<Localization>, PipelineError> {
        let config = self.config;
        let Some(ch) = self.channels.get(k.wrapping_sub(1)) else {
            return Ok(None);
        };
        let Some(ev) = ch.evidence.as_ref() else {
            return Ok(None);
        };
        let complete = ev.moved_enough || ev.now_s >= ev.started_s + config.evidence_s;
        if !complete {
            return Ok(None);
        }
        let Some(weighed) = self.weigh(k, ev) else {
            return Ok(None);
        };
        let best = weighed.best;
        let force = match ev.residuals.len() {
            0 => ev.forces_in_b[best],
            n_readings => {
                // The point force at the disk whose virtual work explains the lines' residual
                // (`kinematics::point_force_fit`, in {B_1}), averaged over the last readings.
                let mean = ev
                    .residuals
                    .iter()
                    .fold(DVector::zeros(ev.residuals[0].1.len()), |acc, (_, q)| {
                        acc + q
                    })
                    / n_readings as f64;
                let (f_in_b1, _) = point_force_fit(&self.robot, &ev.psi, &mean, k, best + 1);
                ev.r_bk_in_b1.inverse() * f_in_b1
            }
        };
        // The arm's window this detection fell in; the answer waits until it is complete.
        let segment_posterior = match self.window_of(ev).map(|w| &w.posterior) {
            Some(Some(p)) => p.clone(),
            // `evidence_mm` answers as soon as it can, without the arm's posterior then.
            Some(None) if config.evidence_m <= 0.0 => return Ok(None),
            _ => Vec::new(),
        };
        let answered = ev.distal_claim(&weighed.odds);
        let sigma_m = ch.segment.sigma_of_disk_m(best + 1);
        let ch = &mut self.channels[k - 1];
        ch.answered = Some(answered);
        ch.evidence = None;
        Ok(Some(Localization {
            force_n: Some([force.x, force.y, force.z]),
            ..weighed.joined(k, segment_posterior, sigma_m)
        }))
    }

    fn belief(&self, k: usize) -> Result<Option<Localization>, PipelineError> {
        let Some(ch) = self.channels.get(k.wrapping_sub(1)) else {
            return Ok(None);
        };
        let Some(ev) = ch.evidence.as_ref() else {
            return Ok(None);
        };
        let Some(weighed) = self.weigh(k, ev) else {
            return Ok(None);
        };
        // The arm's posterior as it will be answered, or on its window's evidence so far.
        let segment_posterior = match self.window_of(ev).map(|w| &w.posterior) {
            Some(Some(p)) => p.clone(),
            Some(None) => {
                let odds: Vec<Option<Odds>> = self
                    .channels
                    .iter()
                    .map(|c| c.arm.as_ref().and_then(|e| e.odds(&self.config)))
                    .collect();
                arm_posterior(&odds, self.config.arm_proximal)
            }
            None => Vec::new(),
        };
        let sigma_m = ch.segment.sigma_of_disk_m(weighed.best + 1);
        Ok(Some(weighed.joined(k, segment_posterior, sigma_m)))
    }
}

impl BeamLocalizer {
    /// The arm's window a detection's evidence fell in.
    fn window_of(&self, ev: &Evidence) -> Option<&ArmWindow> {
        self.arm_windows
            .iter()
            .rev()
            .find(|w| w.started_s <= ev.started_s)
    }

    /// Segment `k`'s hypotheses on its evidence `ev` so far (none before two samples).
    fn weigh(&self, k: usize, ev: &Evidence) -> Option<Weighed> {
        let config = &self.config;
        let ch = &self.channels[k - 1];
        let odds = ev.odds(config)?;
        // The more distal segments' contacts beyond their disk 1, as their evidence stands now
        // or as they last answered.
        let distal: Vec<DistalClaim> = match config.distal_s > 0.0 {
            true => self.channels[k..]
                .iter()
                .filter_map(|c| {
                    c.evidence
                        .as_ref()
                        .and_then(|e| Some(e.distal_claim(&e.odds(config)?)))
                        .or(c.answered)
                })
                .collect(),
            false => Vec::new(),
        };
        let log_bf_contact = log_mean_exp(odds.contact.iter().copied());
        // One contact on the arm: a contact on a more distal segment m (its own odds B_m)
        // loads this segment at its end disk d_N, which this segment's evidence weighs as a
        // force there; against a contact here, and none anywhere (weight 1).
        let end_disk = odds.contact[ch.segment.disks - 1];
        // Only a segment detected before this one: a distal contact's load reaches the proximal
        // segments after it (A3), and a later detection's claim may be this contact's effect.
        let log_distal: Vec<f64> = distal
            .iter()
            .filter(|d| d.detected_s < ev.started_s && d.t_s >= ev.started_s - config.distal_s)
            .map(|d| d.log_bf + end_disk)
            .collect();
        let log_elsewhere = log_sum_exp(std::iter::once(0.0).chain(log_distal.iter().copied()));
        let no_contact = 1.0 / (1.0 + (log_bf_contact - log_elsewhere).exp());
        // Tempered: the discounted samples leave the posterior underconfident (docs/methods.md,
        // "How sure `probability` is"); the most probable disk is the same at any temperature.
        let tempered: Vec<f64> = odds
            .given_contact
            .iter()
            .map(|l| l / ch.own.temperature)
            .collect();
        let given_contact = normalized(&tempered);
        let best = (0..given_contact.len())
            .max_by(|a, b| given_contact[*a].total_cmp(&given_contact[*b]))
            .expect("a segment has disks");
        Some(Weighed {
            odds,
            given_contact,
            best,
            no_contact,
        })
    }
}
