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
//! contact on a more distal segment whose load reaches this segment's end disk (A3).

use std::collections::VecDeque;

use super::{
    kastner, Bound, BuildContext, Built, MethodConfig, MethodInfo, ParamKind, ParamSpec, Params,
};
use crate::detect::Detection;
use crate::kinematics::{
    contact_residual, disk_in_base, disk_in_world, elastic_gradient, point_force_fit,
    point_force_log_bayes_factor, stationarity_cost, BeamSegment, Bend, CapstanLines, FitScales,
};
use crate::localize::Localization;
use crate::math::{Iso3, Mat3, Rot3, Vec3};
use crate::method::Localizer;
use crate::pipeline::{PipelineError, SegmentSensors};
use crate::robot::{Robot, Segment};
use crate::sample::{Psi, Sample};
use nalgebra::DVector;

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
        kind: ParamKind::Float(Bound::Positive),
        default: "0.6",
        help: "how long after a detection the posterior gathers samples before it answers, s",
    },
    ParamSpec {
        name: "evidence_mm",
        kind: ParamKind::Float(Bound::NonNegative),
        default: "0",
        help: "the posterior answers sooner once the commanded robot has moved the segment's end \
               disk this far since the detection (0: after evidence_s only), mm",
    },
    ParamSpec {
        name: "position_mm",
        kind: ParamKind::FloatPerSegment(Bound::Positive),
        default: "0.2/0.2/0.5",
        help: "scale of the end disk's sensed position relative to its base, per segment (by \
               default a segment beyond the third takes the third's), mm",
    },
    ParamSpec {
        name: "angle_deg",
        kind: ParamKind::FloatPerSegment(Bound::Positive),
        default: "0.2/0.2/0.5",
        help: "scale of the end disk's sensed tilt relative to its base, per segment (by default \
               a segment beyond the third takes the third's), °",
    },
    ParamSpec {
        name: "bend_deg",
        kind: ParamKind::Float(Bound::Positive),
        default: "1",
        help: "prior on the segment's total bending away from the commanded, °",
    },
    ParamSpec {
        name: "force_n",
        kind: ParamKind::Float(Bound::Positive),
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
        kind: ParamKind::FloatPerSegment(Bound::Positive),
        default: "0.5/0.5/1",
        help: "the span before the detection the normals' motion is taken over, per segment (by \
               default a segment beyond the third takes the third's), s",
    },
    ParamSpec {
        name: "slack_mm",
        kind: ParamKind::Float(Bound::Positive),
        default: "0.1",
        help: "how far the touching disk may roll or sink across the obstacle's plane, mm",
    },
    ParamSpec {
        name: "correlation_s",
        kind: ParamKind::Float(Bound::Positive),
        default: "0.05",
        help: "samples closer than this count as one piece of evidence, s",
    },
    ParamSpec {
        name: "fit_weight",
        kind: ParamKind::Float(Bound::NonNegative),
        default: "0",
        help: "weight of the fits' own cost in the posterior beside the disk's stationarity",
    },
    ParamSpec {
        name: "load_cells_nm",
        kind: ParamKind::Float(Bound::NonNegative),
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
        kind: ParamKind::Float(Bound::NonNegative),
        default: "1",
        help: "a more distal segment detected before this one, still gathering or answered at \
               most this long before this segment's evidence began, is a hypothesis too: its \
               contact loads this segment's end disk, which is then no contact of its own (0: \
               not weighed), s",
    },
    ParamSpec {
        name: "reference_s",
        kind: ParamKind::Float(Bound::NonNegative),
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
        kind: ParamKind::Float(Bound::Positive),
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
        correlation_s: params.f64("correlation_s").unwrap_or(0.05),
        reference_s: params.f64("reference_s").unwrap_or(0.0),
        fit_weight: params.f64("fit_weight").unwrap_or(0.0),
        load_cells_nm: params.f64("load_cells_nm").unwrap_or(0.0),
        distal_s: params.f64("distal_s").unwrap_or(1.0),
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
    correlation_s: f64,
    reference_s: f64,
    fit_weight: f64,
    /// The statics' error per entry of the load cells' residual, N·m/rad (0: not weighed).
    load_cells_nm: f64,
    no_contact: NoContact,
    /// How long a distal segment's answer counts as a hypothesis of this segment's (0: never).
    distal_s: f64,
    stiffness_scale: f64,
    force_from_load_cells: bool,
    normal_from_sensed_base: bool,
    /// The statics' lines rub (`line_friction = robot`).
    rubbing: bool,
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
}

/// The beam localizer on every segment of a robot.
pub struct BeamLocalizer {
    config: Config,
    robot: Robot,
    channels: Vec<Channel>,
    /// The lines' friction for the load cells' force, moved along by every sample's command.
    lines: Option<CapstanLines>,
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
    /// The load cells' log Bayes factor of a force at each disk against none so far, and how
    /// many readings it has weighed.
    load_cell_log_bf: Vec<f64>,
    readings: usize,
    positions: Vec<Vec<(Vec3, Mat3)>>,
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
                }
            })
            .collect();
        Self {
            config,
            robot: robot.clone(),
            channels,
            lines: (config.rubbing && config.force_from_load_cells)
                .then(|| CapstanLines::new(robot, kastner::DEFAULT_PRESLIDING_MM * 1e-3)),
        }
    }

    /// The load cells' residual Q_C (eq 5) of one reading at the sample's commanded ψ: the
    /// ideal lines' statics, or with the lines' friction as it stands after this sample.
    fn residual(&self, sample: &Sample, tension_n: &[f64]) -> DVector<f64> {
        match &self.lines {
            None => contact_residual(&self.robot, &sample.psi, tension_n, &[]),
            Some(lines) => {
                elastic_gradient(&self.robot, &sample.psi, &[])
                    + lines.generalized_force(&self.robot, &sample.psi, &sample.psi_dot, tension_n)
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

impl Localizer for BeamLocalizer {
    fn push(&mut self, sample: &Sample) -> Result<(), PipelineError> {
        let config = self.config;
        if let Some(lines) = self.lines.as_mut() {
            lines.slide_to(&self.robot, &sample.psi);
        }
        let gathering = self.channels.iter().any(|c| c.evidence.is_some());
        let weigh_load_cells = config.load_cells_nm > 0.0;
        let residuals: Vec<(f64, DVector<f64>)> =
            if (config.force_from_load_cells || weigh_load_cells) && gathering {
                sample
                    .load_cells
                    .iter()
                    .map(|r| (r.t_s, self.residual(sample, &r.tension_n)))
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
            let psi = sample.psi[i];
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
            let Some(ev) = ch.evidence.as_mut() else {
                continue;
            };
            ev.now_s = sample.t_s;
            if ev.moved_enough || sample.t_s > ev.started_s + config.evidence_s {
                continue;
            }
            if let Some(start) = ev
                .end_commanded_at_start
                .filter(|_| config.evidence_m > 0.0)
            {
                let end_commanded =
                    disk_in_world(&self.robot, &sample.psi, i + 1, ch.segment.disks)
                        .translation
                        .vector;
                if (end_commanded - start).norm() > config.evidence_m {
                    ev.moved_enough = true;
                    continue;
                }
            }
            let end_in_b = end_in_b * ev.bias_removal;
            let rot = base.rotation.to_rotation_matrix();
            let free = ch
                .beam
                .fit_point_load(&end_in_b, Bend::of_psi(psi), None, &ch.own.scales);
            ev.free_log_evidence += free.log_evidence;
            let free_shape = ch.beam.shape(free.bend, None);
            let robot_base = ch
                .sensors
                .robot_base_pose(sample)
                .unwrap_or(Iso3::identity());
            for j in 1..=ch.segment.disks {
                let fit =
                    ch.beam
                        .fit_point_load(&end_in_b, Bend::of_psi(psi), Some(j), &ch.own.scales);
                ev.fit_cost[j - 1] += fit.cost;
                ev.log_evidence[j - 1] += fit.log_evidence;
                let y = base * nalgebra::Point3::from(fit.disk_in_b);
                let cov = rot * fit.disk_cov_in_b * rot.transpose();
                ev.positions[j - 1].push((y.coords, cov));
                ev.forces_in_b[j - 1] = fit.force_in_b;
                let y_free = base * free_shape.disks_in_b[j];
                let commanded = robot_base * disk_in_world(&self.robot, &sample.psi, i + 1, j);
                ev.free_offsets[j - 1].push((
                    y_free.translation.vector - commanded.translation.vector,
                    cov,
                ));
            }
            if weigh_load_cells {
                for (_, q) in &residuals {
                    for j in 1..=ch.segment.disks {
                        ev.load_cell_log_bf[j - 1] += point_force_log_bayes_factor(
                            &self.robot,
                            &sample.psi,
                            q,
                            i + 1,
                            j,
                            config.load_cells_nm,
                            ch.own.scales.force_n,
                        );
                    }
                }
                ev.readings += residuals.len();
            }
            if config.force_from_load_cells {
                ev.residuals.extend(residuals.iter().cloned());
                while ev
                    .residuals
                    .front()
                    .is_some_and(|(t, _)| *t < sample.t_s - config.correlation_s)
                {
                    ev.residuals.pop_front();
                }
            }
            if let Some(robot_base) = ch.sensors.robot_base_pose(sample) {
                ev.r_bk_in_b1 = (robot_base.inverse() * base).rotation.to_rotation_matrix();
            }
            ev.psi.clone_from(&sample.psi);
            ev.samples += 1;
            ev.last_t_s = sample.t_s;
        }
        Ok(())
    }

    fn localize(
        &mut self,
        k: usize,
        detection: &Detection,
    ) -> Result<Option<Localization>, PipelineError> {
        let Some(ch) = self.channels.get_mut(k.wrapping_sub(1)) else {
            return Ok(None);
        };
        let normals = ch.normals(
            &self.robot,
            k,
            ch.own.normal_span_s,
            self.config.normal_from_sensed_base,
        );
        let Some(normals) = normals else {
            return Ok(None);
        };
        let n = ch.segment.disks;
        let t_s = detection.detected_available_s;
        let scales = ch.own.scales;
        let bias_removal = ch.bias_removal(t_s, self.config.reference_s, &scales);
        let end_commanded_at_start = ch.recent.back().map(|r| {
            disk_in_world(&self.robot, &r.psi_all, k, n)
                .translation
                .vector
        });
        ch.evidence = Some(Evidence {
            bias_removal,
            started_s: detection.detected_available_s,
            end_commanded_at_start,
            moved_enough: false,
            normals,
            fit_cost: vec![0.0; n],
            log_evidence: vec![0.0; n],
            free_log_evidence: 0.0,
            free_offsets: vec![Vec::new(); n],
            load_cell_log_bf: vec![0.0; n],
            readings: 0,
            positions: vec![Vec::new(); n],
            forces_in_b: vec![Vec3::zeros(); n],
            residuals: VecDeque::new(),
            r_bk_in_b1: Rot3::identity(),
            psi: Vec::new(),
            samples: 0,
            last_t_s: detection.detected_available_s,
            now_s: detection.detected_available_s,
        });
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
        let Some(odds) = ev.odds(&config) else {
            return Ok(None);
        };
        // The more distal segments' contacts beyond their disk 1, as their evidence stands now
        // or as they last answered.
        let distal: Vec<DistalClaim> = match config.distal_s > 0.0 {
            true => self.channels[k..]
                .iter()
                .filter_map(|c| {
                    c.evidence
                        .as_ref()
                        .and_then(|e| Some(e.distal_claim(&e.odds(&config)?)))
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
        let given_contact = normalized(&odds.given_contact);
        let best = (0..given_contact.len())
            .max_by(|a, b| given_contact[*a].total_cmp(&given_contact[*b]))
            .expect("a segment has disks");
        let posterior: Vec<f64> = given_contact
            .iter()
            .map(|p| p * (1.0 - no_contact))
            .collect();
        let disk = best + 1;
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
        let answered = ev.distal_claim(&odds);
        let sigma_m = ch.segment.sigma_of_disk_m(disk);
        let ch = &mut self.channels[k - 1];
        ch.answered = Some(answered);
        ch.evidence = None;
        Ok(Some(Localization {
            probability: Some(posterior[best]),
            force_n: Some([force.x, force.y, force.z]),
            posterior,
            no_contact: Some(no_contact),
            ..Localization::at_disk(disk, sigma_m)
        }))
    }
}

/// A detection's hypotheses weighed on the evidence so far, in logs.
struct Odds {
    /// Per disk, given a contact (unnormalized).
    given_contact: Vec<f64>,
    /// Per disk, the Bayes factor of a contact there against none.
    contact: Vec<f64>,
}

impl Odds {
    /// The log Bayes factor against none of a contact beyond disk 1 (each disk a prior 1/N). A
    /// contact at disk 1, by the base, holds the proximal segment's end disk as a contact there
    /// does: the trackers cannot tell the two apart, so the proximal segment keeps it.
    fn beyond_disk_1(&self) -> f64 {
        log_sum_exp(self.contact[1..].iter().copied()) - (self.contact.len() as f64).ln()
    }
}

impl Evidence {
    /// This detection's contact as a proximal segment weighs it, on `odds` (its own).
    fn distal_claim(&self, odds: &Odds) -> DistalClaim {
        DistalClaim {
            detected_s: self.started_s,
            t_s: self.now_s,
            log_bf: odds.beyond_disk_1(),
        }
    }

    /// The hypotheses' odds on the evidence so far (none before two samples).
    fn odds(&self, config: &Config) -> Option<Odds> {
        if self.samples < 2 {
            return None;
        }
        // Samples closer than the correlation time say the same thing: weigh each by dt/τ.
        let span_s = (self.last_t_s - self.started_s).max(f64::EPSILON);
        let per_sample = (span_s / self.samples as f64 / config.correlation_s).min(1.0);
        let per_reading = match self.readings {
            0 => 0.0,
            n => (span_s / n as f64 / config.correlation_s).min(1.0),
        };
        let load_cells = |i: usize| self.load_cell_log_bf[i] * per_reading;
        let disks = self.fit_cost.len();
        // Which disk, given a contact: its stationarity (and the fits' cost, by `fit_weight`),
        // and what the load cells say.
        let given_contact = (0..disks)
            .map(|i| {
                let cost = config.fit_weight * self.fit_cost[i]
                    + stationarity_cost(&self.positions[i], &self.normals[i], config.slack_m);
                -cost * per_sample + load_cells(i)
            })
            .collect();
        // Contact or none, even odds before the evidence, a disk's contact uniform over the
        // disks: against no contact, where the disk would move as commanded (its contact-free
        // fit's offset from the command stays on one plane), a contact holds it on one plane
        // itself; and the fits' evidence of a force at the disk against none, and the load
        // cells'.
        let contact = (0..disks)
            .map(|i| {
                let moves =
                    stationarity_cost(&self.free_offsets[i], &self.normals[i], config.slack_m);
                let stays = stationarity_cost(&self.positions[i], &self.normals[i], config.slack_m);
                let motion = match config.no_contact {
                    NoContact::Fit => 0.0,
                    _ => moves - stays,
                };
                let fit = match config.no_contact {
                    NoContact::Motion => 0.0,
                    _ => self.log_evidence[i] - self.free_log_evidence,
                };
                (motion + fit) * per_sample + load_cells(i)
            })
            .collect();
        Some(Odds {
            given_contact,
            contact,
        })
    }
}

/// exp(l_i) over their sum, computed from the largest l.
fn normalized(log_weights: &[f64]) -> Vec<f64> {
    let top = log_weights
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let weights: Vec<f64> = log_weights.iter().map(|l| (l - top).exp()).collect();
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| w / total).collect()
}

/// ln((1/n) Σ exp(l_i)).
fn log_mean_exp(log_weights: impl Iterator<Item = f64>) -> f64 {
    let l: Vec<f64> = log_weights.collect();
    log_sum_exp(l.iter().copied()) - (l.len() as f64).ln()
}

/// ln Σ exp(l_i), computed from the largest l.
fn log_sum_exp(log_weights: impl Iterator<Item = f64>) -> f64 {
    let l: Vec<f64> = log_weights.collect();
    let top = l.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    top + l.iter().map(|x| (x - top).exp()).sum::<f64>().ln()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_log_sums_are_the_sums_of_their_exponentials_even_past_overflow() {
        let l = [-1.5, 0.25, 2.0];
        let sum: f64 = l.iter().map(|x: &f64| x.exp()).sum();
        assert!((log_sum_exp(l.iter().copied()) - sum.ln()).abs() < 1e-12);
        assert!((log_mean_exp(l.iter().copied()) - (sum / 3.0).ln()).abs() < 1e-12);
        // Shifted by 1000, where exp overflows: the same less the shift.
        let shifted = l.map(|x| x + 1000.0);
        assert!((log_sum_exp(shifted.iter().copied()) - 1000.0 - sum.ln()).abs() < 1e-9);
        let p = normalized(&shifted);
        assert!(
            (p.iter().sum::<f64>() - 1.0).abs() < 1e-12 && (p[2] - 2f64.exp() / sum).abs() < 1e-12
        );
        // Beyond disk 1: disks 2..N at a prior of 1/N each; a single disk has nothing beyond.
        let odds = |contact: &[f64]| Odds {
            given_contact: Vec::new(),
            contact: contact.to_vec(),
        };
        let beyond = odds(&l).beyond_disk_1();
        assert!((beyond - ((0.25f64.exp() + 2f64.exp()) / 3.0).ln()).abs() < 1e-12);
        assert_eq!(odds(&[3.0]).beyond_disk_1(), f64::NEG_INFINITY);
    }
}
