//! One segment's share of the pipeline: relative poses, twist estimates, Algorithm 1 on every
//! sample, Algorithm 2 over the detection window.

use super::{PipelineConfig, PipelineError, PipelineEvent, SegmentOutcome, SmdRecord};
use crate::detect::{Detection, Detector, SegmentObservation, SmdDetector, WindowEvent};
use crate::estimate::{disk_pose_from_sensor, relative_pose, TwistEstimator};
use crate::localize::{
    localize_anchored, Aggregate, BaseMotion, ContactAnchor, Localization, WindowSample,
};
use crate::math::{iso3, Iso3, Vec3};
use crate::robot::Robot;
use crate::sample::{Psi, PsiDot, Sample};
use crate::screw::isa;
use std::collections::VecDeque;

pub(super) struct Channel {
    segment: usize,
    length_m: f64,
    disks: usize,
    base_sensor: Option<(usize, Iso3)>,
    end_sensor: Option<(usize, Iso3)>,
    estimator: Box<dyn TwistEstimator>,
    /// When Algorithm 2 scores other twists than the detector's: their estimator, and the sensed
    /// ISA point it gives at each instant.
    loc_estimator: Option<Box<dyn TwistEstimator>>,
    loc_isa: Vec<(f64, Vec3)>,
    /// For [`ContactAnchor::World`] on segments 2..n: the sensed motion of {B_k} in {B_1}, from
    /// the localization estimator run on the base's pose relative to the robot's base.
    base_estimator: Option<Box<dyn TwistEstimator>>,
    robot_base_sensor: Option<(usize, Iso3)>,
    base_track: Vec<(f64, BaseMotion)>,
    detector: SmdDetector,
    /// Recent commanded (t, ψ, ψ̇), to read them at the instant an estimate describes.
    commanded: VecDeque<(f64, Psi, PsiDot)>,
    records: Vec<SmdRecord>,
    localization: Option<Localization>,
}

impl Channel {
    /// Segment `k`'s channel: its sensors, estimators and detector.
    pub(super) fn new(
        robot: &Robot,
        k: usize,
        config: &PipelineConfig,
    ) -> Result<Self, PipelineError> {
        let seg = &robot.segments[k - 1];
        let mount = |id: usize| robot.sensor(id).map(|m| (id, m.offset));
        let epsilon = config
            .epsilon_m
            .as_ref()
            .map_or(seg.detection.epsilon_m, |e| e[k - 1]);
        let q_s = config.window_q_s.unwrap_or(seg.detection.window_s);
        let detector = SmdDetector::new(
            seg.length_m,
            epsilon,
            seg.detection.zeta_rad_s,
            q_s,
            config.gate_on_sensed,
        )
        .map_err(|source| PipelineError::Kinematics { segment: k, source })?;
        let loc_config = config.localization_estimator();
        Ok(Self {
            segment: k,
            length_m: seg.length_m,
            disks: seg.disks,
            base_sensor: mount(k - 1),
            end_sensor: mount(k),
            estimator: config.estimator.build()?,
            loc_estimator: if loc_config == config.estimator {
                None
            } else {
                Some(loc_config.build()?)
            },
            loc_isa: Vec::new(),
            base_estimator: match config.contact_anchor {
                ContactAnchor::World if k > 1 => Some(loc_config.build()?),
                _ => None,
            },
            robot_base_sensor: mount(0),
            base_track: Vec::new(),
            detector,
            commanded: VecDeque::new(),
            records: Vec::new(),
            localization: None,
        })
    }

    fn monitored(&self) -> bool {
        self.end_sensor.is_some() && (self.segment == 1 || self.base_sensor.is_some())
    }

    /// μ_k(t) so far.
    pub(super) fn records(&self) -> &[SmdRecord] {
        &self.records
    }

    pub(super) fn outcome(&self) -> SegmentOutcome {
        SegmentOutcome {
            segment: self.segment,
            monitored: self.monitored(),
            detection: self.detector.detection(),
            localization: self.localization.clone(),
        }
    }

    /// The detector's estimator's declared look-ahead at sample period `dt_s`.
    pub(super) fn estimator_delay_s(&self, dt_s: f64) -> f64 {
        self.estimator.delay_s(dt_s)
    }

    /// The detector's estimator, and Algorithm 2's when it scores another one.
    pub(super) fn estimator_name(&self) -> String {
        match &self.loc_estimator {
            None => self.estimator.describe(),
            Some(loc) => format!(
                "{} for detection, {} for localization",
                self.estimator.describe(),
                loc.describe()
            ),
        }
    }

    /// The base disk's pose in the tracker frame, or `None` on a dropout. Segment 1 without a
    /// base sensor takes the tracker frame as its base.
    fn base_pose(&self, sample: &Sample) -> Option<Iso3> {
        match self.base_sensor {
            None if self.segment > 1 => None,
            mount => mounted_pose_or_origin(sample, mount),
        }
    }

    pub(super) fn push(
        &mut self,
        sample: &Sample,
        aggregate: Aggregate,
        history_s: f64,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError> {
        let i = self.segment - 1;
        self.commanded
            .push_back((sample.t_s, sample.psi[i], sample.psi_dot[i]));
        while self
            .commanded
            .front()
            .is_some_and(|c| c.0 < sample.t_s - history_s)
        {
            self.commanded.pop_front();
        }
        let Some((end_id, end_offset)) = self.end_sensor else {
            return Ok(());
        };
        let (Some(base), Some(end)) = (
            self.base_pose(sample),
            sensor_disk_pose(sample, end_id, &end_offset),
        ) else {
            return Ok(());
        };
        self.track_base(sample, &base);
        let rel = relative_pose(sample.t_s, &base, &end);
        if let Some(loc) = self.loc_estimator.as_mut().and_then(|e| e.push(&rel)) {
            if let Some(s) = isa(&loc.p_g_in_b, &loc.twist) {
                self.loc_isa.push((loc.t_s, s.point));
            }
        }
        let Some(sensed) = self.estimator.push(&rel) else {
            return Ok(());
        };
        let Some((psi, psi_dot)) = interpolate(&self.commanded, sensed.t_s) else {
            return Ok(());
        };
        let step = self.detector.observe(&SegmentObservation {
            psi,
            psi_dot,
            sensed,
        });
        self.records.push(SmdRecord { step, psi, psi_dot });
        let segment = self.segment;
        match step.event {
            Some(WindowEvent::Started) => events.push(PipelineEvent::WindowStarted {
                segment,
                t_s: step.available_s,
            }),
            Some(WindowEvent::Reset) => events.push(PipelineEvent::WindowReset {
                segment,
                t_s: step.available_s,
            }),
            Some(WindowEvent::Detected(detection)) => {
                events.push(PipelineEvent::Detected { segment, detection });
                if let Some(loc) = self.localize(&detection, aggregate)? {
                    events.push(PipelineEvent::Localized {
                        segment,
                        localization: loc.clone(),
                    });
                    self.localization = Some(loc);
                }
            }
            None => {}
        }
        Ok(())
    }

    /// Algorithm 2 over the records of the detection window [t_c, t_f].
    fn localize(
        &self,
        d: &Detection,
        aggregate: Aggregate,
    ) -> Result<Option<Localization>, PipelineError> {
        let in_window: Vec<&SmdRecord> = self
            .records
            .iter()
            .filter(|r| r.step.t_s >= d.window_start_t_s && r.step.t_s <= d.detected_t_s)
            .collect();
        let Some(first) = in_window.first() else {
            return Ok(None);
        };
        let window: Vec<WindowSample> = in_window
            .iter()
            .filter_map(|r| {
                self.sensed_isa_point(r).map(|p| WindowSample {
                    psi: r.psi,
                    psi_dot: r.psi_dot,
                    sensed_isa_point: p,
                    base: self.base_at(r.step.t_s),
                })
            })
            .collect();
        // Only segments with a base estimator have base motion to take out.
        let anchor = if self.base_estimator.is_some() {
            ContactAnchor::World
        } else {
            ContactAnchor::Base
        };
        localize_anchored(
            self.length_m,
            self.disks,
            first.psi,
            &window,
            aggregate,
            anchor,
        )
        .map_err(|source| PipelineError::Kinematics {
            segment: self.segment,
            source,
        })
    }

    /// Feeds the base's pose relative to the robot's base to the base estimator, if any.
    fn track_base(&mut self, sample: &Sample, base: &Iso3) {
        let Some(estimator) = &mut self.base_estimator else {
            return;
        };
        let Some(robot_base) = mounted_pose_or_origin(sample, self.robot_base_sensor) else {
            return;
        };
        if let Some(est) = estimator.push(&relative_pose(sample.t_s, &robot_base, base)) {
            self.base_track.push((
                est.t_s,
                BaseMotion {
                    pose_in_b1: iso3(&est.p_g_in_b, &est.r_g_in_b),
                    twist_in_b1: est.twist,
                },
            ));
        }
    }

    /// The sensed ISA point Algorithm 2 scores at a record's instant: the localization
    /// estimator's nearest to that instant, or the detector's own.
    fn sensed_isa_point(&self, r: &SmdRecord) -> Option<Vec3> {
        if self.loc_estimator.is_none() {
            return r.step.isa_sensed.map(|s| s.point);
        }
        nearest_instant(&self.loc_isa, r.step.t_s).copied()
    }

    /// The base's sensed motion nearest to `t_s`.
    fn base_at(&self, t_s: f64) -> Option<BaseMotion> {
        nearest_instant(&self.base_track, t_s).copied()
    }
}

/// The entry of a time-ordered track nearest to `t_s`, if it is within half the track's local
/// sample spacing. Causal fits of any window estimate at the newest sample's instant, so their
/// tracks share instants exactly. A centred fit estimates half its window back, which for
/// another window, or irregular samples, falls between the other track's instants; the nearest
/// estimate is then at most half a sample period away. An instant outside the track (the
/// other fit not yet full, or a dropout gap) finds nothing and its record is skipped.
fn nearest_instant<T>(track: &[(f64, T)], t_s: f64) -> Option<&T> {
    const EXACT_S: f64 = 1e-9;
    let i = track.partition_point(|(t, _)| *t < t_s);
    let j = match (i.checked_sub(1), track.get(i)) {
        (Some(a), Some((tb, _))) if t_s - track[a].0 < tb - t_s => a,
        (_, Some(_)) => i,
        (Some(a), None) => a,
        (None, None) => return None,
    };
    let t_j = track[j].0;
    let spacing = [j.checked_sub(1), Some(j + 1)]
        .into_iter()
        .flatten()
        .filter_map(|n| track.get(n))
        .map(|(t, _)| (t - t_j).abs())
        .fold(f64::INFINITY, f64::min);
    let tolerance = if spacing.is_finite() {
        0.5 * spacing + EXACT_S
    } else {
        EXACT_S
    };
    ((t_j - t_s).abs() <= tolerance).then(|| &track[j].1)
}

/// The pose of the disk at `mount`, or the tracker frame's origin when nothing is mounted (the
/// robot's base, taken as the tracker frame); `None` on a dropout.
fn mounted_pose_or_origin(sample: &Sample, mount: Option<(usize, Iso3)>) -> Option<Iso3> {
    match mount {
        Some((id, offset)) => sensor_disk_pose(sample, id, &offset),
        None => Some(Iso3::identity()),
    }
}

fn sensor_disk_pose(sample: &Sample, id: usize, offset: &Iso3) -> Option<Iso3> {
    sample
        .sensors
        .get(id)
        .copied()
        .flatten()
        .map(|s| disk_pose_from_sensor(&s, offset))
}

/// Commanded ψ, ψ̇ at `t_s` by linear interpolation of the buffered samples (exact at a sample).
fn interpolate(buf: &VecDeque<(f64, Psi, PsiDot)>, t_s: f64) -> Option<(Psi, PsiDot)> {
    let after = buf.iter().position(|c| c.0 >= t_s)?;
    let (t1, p1, d1) = buf[after];
    if t1 == t_s || after == 0 {
        return (t1 - t_s <= 1e-12).then_some((p1, d1));
    }
    let (t0, p0, d0) = buf[after - 1];
    let a = (t_s - t0) / (t1 - t0);
    let lerp = |x: f64, y: f64| x + a * (y - x);
    Some((
        Psi {
            theta_l: lerp(p0.theta_l, p1.theta_l),
            delta: lerp(p0.delta, p1.delta),
        },
        PsiDot {
            theta_l_dot: lerp(d0.theta_l_dot, d1.theta_l_dot),
            delta_dot: lerp(d0.delta_dot, d1.delta_dot),
        },
    ))
}
