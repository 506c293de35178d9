//! Algorithm 1 as a [`Detector`]: per segment, relative poses (eqs 23–24), the twist estimator,
//! and the SMD detector on every estimate.

use super::smd_stage::SmdStage;
use super::{PipelineConfig, PipelineError, PipelineEvent, RecordLog, NO_RECORDS};
use crate::detect::{Detection, SegmentDetector, SmdDetector, WindowEvent};
use crate::method::Detector;
use crate::robot::Robot;
use crate::sample::Sample;

/// Algorithm 1 on every segment of a robot.
pub struct PaperDetector {
    channels: Vec<SmdChannel>,
}

struct SmdChannel {
    stage: SmdStage,
    records: RecordLog,
}

impl PaperDetector {
    /// Algorithm 1 on every segment of `robot`, as `config` says.
    pub fn new(robot: &Robot, config: &PipelineConfig) -> Result<Self, PipelineError> {
        let channels = (1..=robot.n_segments())
            .map(|k| {
                let seg = &robot.segments[k - 1];
                let pick = |over: &Option<Vec<f64>>, own: f64| {
                    over.as_ref().map_or(own, |v: &Vec<f64>| v[k - 1])
                };
                let detector = SmdDetector::new(
                    seg.length_m,
                    pick(&config.epsilon_m, seg.detection.epsilon_m),
                    pick(&config.zeta_rad_s, seg.detection.zeta_rad_s),
                    config.window_q_s.unwrap_or(seg.detection.window_s),
                    config.gate_on_sensed,
                )
                .map_err(|source| PipelineError::Kinematics { segment: k, source })?;
                Ok(SmdChannel {
                    stage: SmdStage::new(robot, k, &config.estimator, detector)?,
                    records: RecordLog::new(),
                })
            })
            .collect::<Result<_, PipelineError>>()?;
        Ok(Self { channels })
    }

    fn channel(&self, k: usize) -> Option<&SmdChannel> {
        self.channels.get(k.wrapping_sub(1))
    }
}

impl Detector for PaperDetector {
    fn push(
        &mut self,
        sample: &Sample,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError> {
        for ch in &mut self.channels {
            ch.push(sample, events);
        }
        Ok(())
    }

    fn detection(&self, k: usize) -> Option<Detection> {
        self.channel(k)?.stage.detector().detection()
    }

    fn monitored(&self, k: usize) -> bool {
        self.channel(k)
            .is_some_and(|c| c.stage.sensors().monitored())
    }

    fn records(&self, k: usize) -> &RecordLog {
        self.channel(k).map_or(&NO_RECORDS, |c| &c.records)
    }

    fn threshold(&self, k: usize) -> Option<f64> {
        Some(self.channel(k)?.stage.detector().epsilon_m())
    }

    fn describe(&self) -> String {
        self.channels
            .first()
            .map_or_else(String::new, |c| c.stage.estimator().describe())
    }

    fn delay_s(&self, dt_s: f64) -> f64 {
        self.channels
            .first()
            .map_or(0.0, |c| c.stage.estimator().delay_s(dt_s))
    }
}

impl SmdChannel {
    fn push(&mut self, sample: &Sample, events: &mut Vec<PipelineEvent>) {
        let Some(record) = self.stage.step(sample) else {
            return;
        };
        let step = record.step;
        self.records.push(record);
        let segment = self.stage.sensors().segment;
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
                events.push(PipelineEvent::Detected { segment, detection })
            }
            None => {}
        }
    }
}
