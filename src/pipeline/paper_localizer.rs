//! Algorithm 2 as a [`Localizer`]: per segment, its own twist estimates of the relative pose
//! (the localization window's fit), the commanded ψ, ψ̇ at each, and — for the world-anchored
//! variant — the sensed motion of the segment's base; on a detection, the candidates d_0 … d_N
//! scored over the detection window [t_c, t_f].

use super::poses::{nearest_instant, CommandHistory, SegmentSensors};
use super::{PipelineConfig, PipelineError};
use crate::detect::Detection;
use crate::estimate::{forget_before, relative_pose, TwistEstimator, TwistReplay};
use crate::localize::{
    localize_anchored, Aggregate, BaseMotion, ContactAnchor, Localization, WindowSample,
};
use crate::math::iso3;
use crate::method::Localizer;
use crate::robot::Robot;
use crate::sample::{Psi, PsiDot, Sample};
use crate::screw::isa;

/// How far back a channel keeps its estimates beyond the longest detection window, s: Algorithm 2
/// scores only a detection's window [t_c, t_f], which ends at the newest estimate, so a run
/// keeps a bounded tail rather than every estimate of an hour.
const RETAIN_S: f64 = 60.0;

/// Algorithm 2 on every segment of a robot.
pub struct PaperLocalizer {
    channels: Vec<LocChannel>,
    aggregate: Aggregate,
}

struct LocChannel {
    sensors: SegmentSensors,
    length_m: f64,
    disks: usize,
    commanded: CommandHistory,
    /// The localization fit's estimates, each with the commanded ψ, ψ̇ at its instant, worked out
    /// over a detection's window when it asks (the same bits as fitting every sample).
    twists: TwistReplay<(Psi, PsiDot)>,
    /// How far back `twists` and `base_track` reach: [`RETAIN_S`] beyond the detection window.
    retain_s: f64,
    /// For [`ContactAnchor::World`] on segments 2..n: the sensed motion of {B_k} in {B_1}, from
    /// the same estimator run on the base's pose relative to the robot's base.
    base_estimator: Option<Box<dyn TwistEstimator>>,
    base_track: Vec<(f64, BaseMotion)>,
}

impl PaperLocalizer {
    /// Algorithm 2 on every segment of `robot`, scoring the twists of `config`'s localization
    /// estimator.
    pub fn new(robot: &Robot, config: &PipelineConfig) -> Result<Self, PipelineError> {
        let estimator = config.localization_estimator();
        let channels = (1..=robot.n_segments())
            .map(|k| {
                let seg = &robot.segments[k - 1];
                let retain_s =
                    RETAIN_S + 4.0 * config.window_q_s.unwrap_or(seg.detection.window_s).max(0.0);
                Ok(LocChannel {
                    sensors: SegmentSensors::of(robot, k),
                    length_m: seg.length_m,
                    disks: seg.disks,
                    commanded: CommandHistory::for_estimator(k, &estimator),
                    twists: TwistReplay::new(&estimator, retain_s)?,
                    retain_s,
                    base_estimator: match config.contact_anchor {
                        ContactAnchor::World if k > 1 => Some(estimator.build()?),
                        _ => None,
                    },
                    base_track: Vec::new(),
                })
            })
            .collect::<Result<_, PipelineError>>()?;
        Ok(Self {
            channels,
            aggregate: config.aggregate,
        })
    }
}

impl Localizer for PaperLocalizer {
    fn push(&mut self, sample: &Sample) -> Result<(), PipelineError> {
        for ch in &mut self.channels {
            ch.push(sample);
        }
        Ok(())
    }

    fn localize(
        &mut self,
        k: usize,
        detection: &Detection,
    ) -> Result<Option<Localization>, PipelineError> {
        match self.channels.get(k.wrapping_sub(1)) {
            Some(ch) => ch.localize(detection, self.aggregate),
            None => Ok(None),
        }
    }
}

impl LocChannel {
    fn push(&mut self, sample: &Sample) {
        self.commanded.push(sample);
        let Some((base, rel)) = self.sensors.relative(sample) else {
            return;
        };
        self.track_base(sample, &base);
        let commanded = &self.commanded;
        self.twists.push(&rel, |t_s| commanded.at(t_s));
    }

    /// Feeds the base's pose relative to the robot's base to the base estimator, if any.
    fn track_base(&mut self, sample: &Sample, base: &crate::math::Iso3) {
        let Some(estimator) = &mut self.base_estimator else {
            return;
        };
        let Some(robot_base) = self.sensors.robot_base_pose(sample) else {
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
            forget_before(&mut self.base_track, |(t, _)| *t, self.retain_s);
        }
    }

    /// Algorithm 2 over the estimates of the detection window [t_c, t_f], the contact frozen at
    /// ψ(t_c).
    fn localize(
        &self,
        d: &Detection,
        aggregate: Aggregate,
    ) -> Result<Option<Localization>, PipelineError> {
        let twists = self.twists.estimates_from(d.window_start_t_s);
        let in_window = twists.iter().take_while(|(e, _)| e.t_s <= d.detected_t_s);
        let Some((_, (psi_c, _))) = twists.first().filter(|(e, _)| e.t_s <= d.detected_t_s) else {
            return Ok(None);
        };
        let window: Vec<WindowSample> = in_window
            .filter_map(|(est, (psi, psi_dot))| {
                Some(WindowSample {
                    psi: *psi,
                    psi_dot: *psi_dot,
                    sensed_isa_point: isa(&est.p_g_in_b, &est.twist)?.point,
                    base: nearest_instant(&self.base_track, est.t_s).copied(),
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
            *psi_c,
            &window,
            aggregate,
            anchor,
        )
        .map_err(|source| PipelineError::Kinematics {
            segment: self.sensors.segment,
            source,
        })
    }
}
