//! `smd-cusum` and `smd-glr`: sequential tests (Page's CUSUM, a generalized likelihood ratio) on
//! the paper's screw motion deviation μ_k.
//! Algorithm 1 waits for μ_k to stay over ε_k for Q seconds; a CUSUM instead accumulates the
//! evidence of every estimate, z = (μ_k − m(‖ω‖)) / s(‖ω‖), normalised by μ_k's free-motion mean
//! and spread at the model's ‖ω‖ (read from a calibration file, never from the trial scored):
//! S ← max(0, S + z − drift), a detection when S > h. A large deviation crosses h in a few
//! samples, a small one in more; free-motion noise, whose z has mean 0 and spread 1, drifts S
//! back to 0. The gate (model ‖ω‖ > ζ_k) is the paper's, and S restarts when it closes.
//!
//! It assumes the free-motion z is roughly stationary given ‖ω‖ (binned), and that calibration
//! runs (free-motion seeds 101..130, trakSTAR) represent the scored motion. h and the drift were
//! chosen on calibration seeds (docs/methods.md).

use super::calibration::{SegmentStats, SmdCalibration};
use super::{
    Bound, BuildContext, Built, MethodError, MethodInfo, ParamKind, ParamSpec, Params, MAX_SPAN_S,
};
use crate::detect::{Detection, SmdDetector};
use crate::estimate::{EstimatorConfig, FitMode};
use crate::method::Detector;
use crate::pipeline::{PipelineError, PipelineEvent, RecordLog, SmdRecord, SmdStage, NO_RECORDS};
use crate::robot::Robot;
use crate::sample::Sample;

const DEFAULT_WINDOW_S: f64 = 0.3;
/// Chosen on calibration seeds 101..115 (docs/methods.md): free motion raised no alarm from
/// h = 20 at this drift; twice that for margin.
const DEFAULT_DRIFT: f64 = 2.0;
const DEFAULT_H: f64 = 40.0;

/// The fit both tests take their twists from (its calibration must exist).
const WINDOW_S: ParamSpec = ParamSpec {
    name: "window_s",
    kind: ParamKind::Float(Bound::above(0.0, MAX_SPAN_S)),
    default: "0.3",
    help: "causal Savitzky–Golay window of the twists, s (needs a calibration for it)",
};

pub static SMD_CUSUM: MethodInfo = MethodInfo {
    name: "smd-cusum",
    summary: "Page's CUSUM on the SMD μ_k, normalised by its free-motion statistics at the \
              model's ‖ω‖ (a calibration file); no localization",
    params: &[
        ParamSpec {
            name: "h",
            kind: ParamKind::Float(Bound::above(0.0, 1e9)),
            default: "40",
            help: "decision threshold on the cumulative sum (in free-motion standard deviations)",
        },
        ParamSpec {
            name: "drift",
            kind: ParamKind::Float(Bound::within(0.0, 1e9)),
            default: "2",
            help: "what each estimate must exceed the free-motion mean by, in standard deviations",
        },
        WINDOW_S,
    ],
    threshold: Some("h"),
    needs_load_cells: false,
    build,
};

/// Chosen on calibration seeds 101..160 at speeds 0.5×, 1×, 2× (docs/methods.md): the smallest
/// h of the grid with no alarm in those 180 free-motion trials.
const DEFAULT_GLR_H: f64 = 200.0;
const DEFAULT_GLR_WINDOW: u64 = 20;

pub static SMD_GLR: MethodInfo = MethodInfo {
    name: "smd-glr",
    summary: "a generalized likelihood ratio test for a rise of the normalised SMD μ_k (unknown \
              size and onset, over the last samples); no localization",
    params: &[
        ParamSpec {
            name: "h",
            kind: ParamKind::Float(Bound::above(0.0, 1e9)),
            default: "200",
            help: "decision threshold on the log-likelihood ratio",
        },
        ParamSpec {
            name: "samples",
            kind: ParamKind::Int { min: 2, max: 1000 },
            default: "20",
            help: "how many recent estimates an onset may lie back",
        },
        WINDOW_S,
    ],
    threshold: Some("h"),
    needs_load_cells: false,
    build: build_glr,
};

/// The sequential test a channel runs on z.
#[derive(Debug, Clone, Copy)]
enum Test {
    /// Page's CUSUM with this drift.
    Cusum { drift: f64 },
    /// The GLR of a positive mean shift of unit-variance Gaussian z, its onset within the last
    /// `samples` estimates: max over onsets j of (Σ_{i≥j} z_i)² / (2 n_j), for positive sums.
    Glr { samples: usize },
}

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let test = Test::Cusum {
        drift: params.f64("drift").unwrap_or(DEFAULT_DRIFT),
    };
    build_test(
        ctx,
        params,
        &SMD_CUSUM,
        test,
        params.f64("h").unwrap_or(DEFAULT_H),
    )
}

fn build_glr(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let test = Test::Glr {
        samples: params.u64("samples").unwrap_or(DEFAULT_GLR_WINDOW) as usize,
    };
    build_test(
        ctx,
        params,
        &SMD_GLR,
        test,
        params.f64("h").unwrap_or(DEFAULT_GLR_H),
    )
}

fn build_test(
    ctx: &BuildContext<'_>,
    params: &Params,
    info: &MethodInfo,
    test: Test,
    h: f64,
) -> Result<Built, PipelineError> {
    let window_s = params.f64("window_s").unwrap_or(DEFAULT_WINDOW_S);
    let calibration = SmdCalibration::embedded(&ctx.robot.name, window_s).ok_or_else(|| {
        MethodError::Invalid {
            method: info.name.to_string(),
            message: format!(
                "no free-motion calibration of robot {} for a {window_s} s fit (scenes/calibration/; \
                 make one with `cargo run --release --example calibrate_smd`)",
                ctx.robot.name
            ),
        }
    })?;
    let detector = SmdCusum::new(ctx.robot, &calibration, info, window_s, test, h)?;
    Ok(Built {
        detector: Box::new(detector),
        localizer: None,
        pipeline: None,
    })
}

struct SmdCusum {
    channels: Vec<Channel>,
    test: Test,
    h: f64,
}

struct Channel {
    /// Algorithm 1's μ_k and gate, with a threshold it never crosses.
    stage: SmdStage,
    stats: SegmentStats,
    /// The test's statistic (CUSUM's sum, the GLR's maximum).
    sum: f64,
    /// The GLR's recent (instant, availability, z).
    recent: std::collections::VecDeque<(f64, f64, f64)>,
    /// Where the evidence starts: where the sum last left 0, or the GLR's best onset
    /// (estimate instant, when it was available).
    start: Option<(f64, f64)>,
    detection: Option<Detection>,
    records: RecordLog,
    /// The last sample gave an estimate (a record).
    fresh: bool,
}

impl SmdCusum {
    fn new(
        robot: &Robot,
        calibration: &SmdCalibration,
        info: &MethodInfo,
        window_s: f64,
        test: Test,
        h: f64,
    ) -> Result<Self, PipelineError> {
        let estimator = EstimatorConfig::SavitzkyGolay {
            window_s,
            order: 2,
            mode: FitMode::Causal,
        };
        let channels = (1..=robot.n_segments())
            .map(|k| {
                let seg = &robot.segments[k - 1];
                let stats = calibration
                    .segments
                    .iter()
                    .find(|s| s.segment == k)
                    .cloned()
                    .ok_or_else(|| MethodError::Invalid {
                        method: info.name.to_string(),
                        message: format!("the calibration has no segment {k}"),
                    })?;
                let smd = SmdDetector::new(
                    seg.length_m,
                    f64::INFINITY,
                    seg.detection.zeta_rad_s,
                    0.0,
                    false,
                )
                .map_err(|source| PipelineError::Kinematics { segment: k, source })?;
                Ok(Channel {
                    stage: SmdStage::new(robot, k, &estimator, smd)?,
                    stats,
                    sum: 0.0,
                    recent: std::collections::VecDeque::new(),
                    start: None,
                    detection: None,
                    records: RecordLog::new(),
                    fresh: false,
                })
            })
            .collect::<Result<_, PipelineError>>()?;
        Ok(Self { channels, test, h })
    }
}

impl Detector for SmdCusum {
    /// Every segment's sum first, then the decisions from the distal end: a segment over h
    /// waits while a more distal one not yet detected holds a larger sum, since a contact
    /// bends the proximal segments too (the paper's A3) and the most deviating segment is the
    /// one touched. It detects on a later sample if its own sum stays over h.
    fn push(
        &mut self,
        sample: &Sample,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError> {
        for ch in &mut self.channels {
            ch.update(sample, self.test, self.h);
        }
        for i in (0..self.channels.len()).rev() {
            let ch = &self.channels[i];
            let Some(last) = ch.records.last().filter(|_| ch.fresh) else {
                continue;
            };
            if ch.detection.is_some() || ch.sum <= self.h {
                continue;
            }
            let blamed_elsewhere = self.channels[i + 1..]
                .iter()
                .any(|d| d.detection.is_none() && d.sum >= ch.sum);
            if blamed_elsewhere {
                continue;
            }
            let (t_c, avail_c) = ch.start.unwrap_or((last.step.t_s, last.step.available_s));
            let d = Detection {
                window_start_t_s: t_c,
                window_start_available_s: avail_c,
                detected_t_s: last.step.t_s,
                detected_available_s: last.step.available_s,
            };
            self.channels[i].detection = Some(d);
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
        self.channels
            .get(k.wrapping_sub(1))
            .is_some_and(|c| c.stage.sensors().monitored())
    }

    fn records(&self, k: usize) -> &RecordLog {
        self.channels
            .get(k.wrapping_sub(1))
            .map_or(&NO_RECORDS, |c| &c.records)
    }

    fn threshold(&self, _k: usize) -> Option<f64> {
        Some(self.h)
    }

    fn describe(&self) -> String {
        self.channels
            .first()
            .map_or_else(String::new, |c| c.stage.estimator().describe())
    }
}

impl Channel {
    /// Takes the sample into the sum; `fresh` says whether it gave a new estimate.
    fn update(&mut self, sample: &Sample, test: Test, h: f64) {
        self.fresh = false;
        let Some(SmdRecord {
            mut step,
            psi,
            psi_dot,
        }) = self.stage.step(sample)
        else {
            return;
        };
        match step.score.filter(|_| step.gate_open) {
            Some(mu) => {
                let (mean, std) = self.stats.at(step.omega_model_rad_s);
                let z = (mu - mean) / std.max(1e-6);
                match test {
                    Test::Cusum { drift } => {
                        self.sum = (self.sum + z - drift).max(0.0);
                        if self.sum == 0.0 {
                            self.start = None;
                        } else if self.start.is_none() {
                            self.start = Some((step.t_s, step.available_s));
                        }
                    }
                    Test::Glr { samples } => {
                        self.recent.push_back((step.t_s, step.available_s, z));
                        while self.recent.len() > samples {
                            self.recent.pop_front();
                        }
                        let (g, onset) = glr(&self.recent);
                        self.sum = g;
                        self.start = onset.map(|j| (self.recent[j].0, self.recent[j].1));
                    }
                }
            }
            None => {
                self.sum = 0.0;
                self.recent.clear();
                self.start = None;
            }
        }
        step.score = Some(self.sum);
        step.threshold = h;
        step.event = None;
        self.records.push(SmdRecord { step, psi, psi_dot });
        self.fresh = true;
    }
}

/// The GLR statistic of `recent` z's and the onset that maximises it (`None` when no suffix sum
/// is positive).
fn glr(recent: &std::collections::VecDeque<(f64, f64, f64)>) -> (f64, Option<usize>) {
    let (mut sum, mut best, mut onset) = (0.0, 0.0, None);
    for (n, j) in (0..recent.len()).rev().enumerate() {
        sum += recent[j].2;
        let g = if sum > 0.0 {
            sum * sum / (2.0 * (n + 1) as f64)
        } else {
            0.0
        };
        if g > best {
            (best, onset) = (g, Some(j));
        }
    }
    (best, onset)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zs(v: &[f64]) -> std::collections::VecDeque<(f64, f64, f64)> {
        v.iter()
            .enumerate()
            .map(|(i, &z)| (i as f64, i as f64, z))
            .collect()
    }

    #[test]
    fn the_glr_is_the_best_suffix_of_a_gaussian_mean_shift() {
        // A shift of size d over the last n samples gives n·d²/2 (the closed form), from its onset.
        let (g, onset) = glr(&zs(&[0.0, -1.0, 0.0, 2.0, 2.0, 2.0]));
        assert!((g - 3.0 * 4.0 / 2.0).abs() < 1e-12, "{g}");
        assert_eq!(onset, Some(3));
        // Only rises count.
        assert_eq!(glr(&zs(&[-1.0, -2.0])), (0.0, None));
        // Brute force over every onset agrees on a mixed sequence.
        let v = [0.3, -0.2, 1.1, 0.4, -0.9, 2.5, 0.1];
        let brute = (0..v.len())
            .map(|j| {
                let s: f64 = v[j..].iter().sum();
                if s > 0.0 {
                    s * s / (2.0 * (v.len() - j) as f64)
                } else {
                    0.0
                }
            })
            .fold(0.0, f64::max);
        assert!((glr(&zs(&v)).0 - brute).abs() < 1e-12);
    }
}
