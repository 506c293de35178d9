//! `fused`: the trackers' evidence and the load cells' together. `smd-cusum` (kinematics: the
//! SMD's sequential test) and `kastner` (statics: the lines' tension residual) run side by side;
//! each segment's fused score is the sum of their scores over their own thresholds, so either
//! cue alone over its threshold detects, and two cues each half-way there detect too. Decisions
//! go from the distal end, as in both parts.

use super::{Bound, BuildContext, Built, MethodConfig, MethodInfo, ParamKind, ParamSpec, Params};
use crate::detect::{Detection, DetectorStep, WindowEvent};
use crate::method::Detector;
use crate::pipeline::{PipelineError, PipelineEvent, RecordLog, SmdRecord, NO_RECORDS};
use crate::sample::Sample;

pub static FUSED: MethodInfo = MethodInfo {
    name: "fused",
    summary: "smd-cusum (trackers) and kastner (load cells) together: the sum of their scores \
              over their thresholds against a level (needs load cells); no localization",
    params: &[
        ParamSpec {
            name: "level",
            kind: ParamKind::Float(Bound::above(0.0, 1000.0)),
            default: "1",
            help: "detection level on the sum of the two normalised scores (1: either alone at \
                   its threshold)",
        },
        ParamSpec {
            name: "cusum_h",
            kind: ParamKind::Float(Bound::above(0.0, 1e9)),
            default: "40",
            help: "smd-cusum's threshold h, the unit of its score",
        },
        ParamSpec {
            name: "kastner_level",
            kind: ParamKind::Float(Bound::above(0.0, 1000.0)),
            default: "3",
            help: "kastner's level, the unit of its score",
        },
        ParamSpec {
            name: "criterion",
            kind: ParamKind::Choice(&["force", "derivative", "controller"]),
            default: "force",
            help: "kastner's criterion",
        },
        ParamSpec {
            name: "line_friction",
            kind: ParamKind::Choice(&["off", "robot"]),
            default: "off",
            help: "kastner's model of the lines: ideal (off) or rubbing by the robot file's \
                   friction (robot)",
        },
    ],
    threshold: Some("level"),
    needs_load_cells: true,
    build,
};

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let part = |text: String| -> Result<Box<dyn Detector>, PipelineError> {
        let config = MethodConfig::parse(&text)?;
        Ok((config.info.build)(ctx, &config.params)?.detector)
    };
    let cusum = part(format!(
        "smd-cusum:h={}",
        params.f64("cusum_h").unwrap_or(40.0)
    ))?;
    let kastner = part(format!(
        "kastner:level={},criterion={},line_friction={}",
        params.f64("kastner_level").unwrap_or(3.0),
        params.choice("criterion").unwrap_or("force"),
        params.choice("line_friction").unwrap_or("off")
    ))?;
    let n = ctx.robot.n_segments();
    Ok(Built {
        detector: Box::new(Fused {
            parts: [cusum, kastner],
            level: params.f64("level").unwrap_or(1.0),
            channels: (0..n).map(|_| Channel::default()).collect(),
        }),
        localizer: None,
        pipeline: None,
    })
}

struct Fused {
    parts: [Box<dyn Detector>; 2],
    level: f64,
    channels: Vec<Channel>,
}

#[derive(Default)]
struct Channel {
    score: f64,
    detection: Option<Detection>,
    records: RecordLog,
}

impl Fused {
    /// Part p's score for segment k over its threshold, if it scored since it had `before`
    /// records (pushed: [`RecordLog::total`]).
    fn normalised(&self, p: usize, k: usize, before: usize) -> Option<(f64, SmdRecord)> {
        let part = &self.parts[p];
        let r = part
            .records(k)
            .last()
            .filter(|_| part.records(k).total() > before)?;
        let score = r.step.score.filter(|_| r.step.gate_open)?;
        let threshold = part.threshold(k)?;
        Some((score / threshold, *r))
    }
}

impl Detector for Fused {
    fn push(
        &mut self,
        sample: &Sample,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError> {
        let n = self.channels.len();
        let before: Vec<[usize; 2]> = (1..=n)
            .map(|k| {
                [
                    self.parts[0].records(k).total(),
                    self.parts[1].records(k).total(),
                ]
            })
            .collect();
        let mut ignored = Vec::new();
        for part in &mut self.parts {
            part.push(sample, &mut ignored)?;
        }
        for k in 1..=n {
            let a = self.normalised(0, k, before[k - 1][0]);
            let b = self.normalised(1, k, before[k - 1][1]);
            let score = match (&a, &b) {
                (None, None) => None,
                _ => Some(a.as_ref().map_or(0.0, |x| x.0) + b.as_ref().map_or(0.0, |x| x.0)),
            };
            let ch = &mut self.channels[k - 1];
            ch.score = score.unwrap_or(0.0);
            // The kinematic part's record carries the time its estimate describes and when it
            // was available (its fit looks back); the load cells' is the sample's.
            let (t_s, available_s) = a.as_ref().map_or((sample.t_s, sample.t_s), |(_, r)| {
                (r.step.t_s, r.step.available_s)
            });
            ch.records.push(SmdRecord {
                step: DetectorStep {
                    t_s,
                    available_s,
                    score,
                    threshold: self.level,
                    gate_open: score.is_some(),
                    omega_model_rad_s: a.as_ref().map_or(0.0, |(_, r)| r.step.omega_model_rad_s),
                    isa_expected: None,
                    isa_sensed: None,
                    event: None,
                },
                psi: sample.psi[k - 1],
                psi_dot: sample.psi_dot[k - 1],
            });
        }
        for i in (0..self.channels.len()).rev() {
            let ch = &self.channels[i];
            if ch.detection.is_some() || ch.score <= self.level {
                continue;
            }
            if self.channels[i + 1..]
                .iter()
                .any(|d| d.detection.is_none() && d.score >= ch.score)
            {
                continue;
            }
            let ch = &mut self.channels[i];
            let last = ch.records.last_mut().expect("pushed above");
            let d = Detection {
                window_start_t_s: last.step.t_s,
                window_start_available_s: last.step.available_s,
                detected_t_s: last.step.t_s,
                detected_available_s: last.step.available_s,
            };
            last.step.event = Some(WindowEvent::Detected(d));
            ch.detection = Some(d);
            events.push(PipelineEvent::Detected {
                segment: i + 1,
                detection: d,
            });
        }
        Ok(())
    }

    fn detection(&self, k: usize) -> Option<Detection> {
        self.channels.get(k.wrapping_sub(1))?.detection
    }

    fn monitored(&self, k: usize) -> bool {
        self.parts.iter().any(|p| p.monitored(k))
    }

    fn records(&self, k: usize) -> &RecordLog {
        self.channels
            .get(k.wrapping_sub(1))
            .map_or(&NO_RECORDS, |c| &c.records)
    }

    fn threshold(&self, _k: usize) -> Option<f64> {
        Some(self.level)
    }

    fn describe(&self) -> String {
        format!(
            "{} + {}",
            self.parts[0].describe(),
            self.parts[1].describe()
        )
    }
}
