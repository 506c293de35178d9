//! `pose-residual`: the example of docs/methods.md, a whole method in one file. Each segment's
//! end disk is measured in its base frame (eqs 23–24) and compared with where the
//! constant-curvature model puts it for the commanded ψ_k; a contact holds the segment off its
//! commanded shape, so the distance grows. A detection needs the distance over the threshold
//! for `hold_s` without a break (Algorithm 1's window logic).
//!
//! Its threshold was chosen on calibration seeds (docs/methods.md): free motion stays within
//! a few millimetres of the model in axode's physics, but a contact on a distal segment bends
//! the proximal ones off it too (which the paper's reading, A3, explains).
//!
//! Unlike the methods that read relative motion over a window, it compares absolute poses, so
//! a sensor that comes back from a fault with another offset (reseated: a jump) would read as
//! a deflection for the rest of the run. After a stretch of at least [`REREGISTER_GAP_S`]
//! without its sensors (the guard masks a fault for 0.75 s or more; single dropouts are one
//! sample), a segment takes the change of its residual across the stretch as a change of the
//! sensors' registration and subtracts it from then on: the robot moved on under the command
//! while unwatched, so the change is the sensors' (or a contact that began while unwatched,
//! which the results report as `contact_unmonitored`).

use super::{Bound, BuildContext, Built, MethodInfo, ParamKind, ParamSpec, Params, MAX_SPAN_S};
use crate::detect::{Detection, DetectionWindow, DetectorStep, WindowEvent};
use crate::kinematics::end_disk_in_base;
use crate::math::Vec3;
use crate::method::Detector;
use crate::pipeline::{
    PipelineError, PipelineEvent, RecordLog, SegmentSensors, SmdRecord, NO_RECORDS,
};
use crate::robot::{Robot, Segment};
use crate::sample::{PsiDot, Sample};

/// Chosen on calibration seeds 101..110 of free-motion and single-seg1/2/3 (docs/methods.md):
/// the smallest threshold without a false alarm there, and the shortest hold tried.
const DEFAULT_THRESHOLD_MM: f64 = 4.0;
const DEFAULT_HOLD_S: f64 = 0.05;

/// A stretch without the segment's sensors this long re-registers them, s: longer than any
/// run of single dropouts, shorter than the guard's shortest masked fault (its 0.75 s resume).
pub const REREGISTER_GAP_S: f64 = 0.5;

pub static POSE_RESIDUAL: MethodInfo = MethodInfo {
    name: "pose-residual",
    summary: "example: the end disk's distance from the constant-curvature model's pose for the \
              commanded ψ, over a threshold for a hold time (no localization)",
    params: &[
        ParamSpec {
            name: "threshold_mm",
            kind: ParamKind::Float(Bound::above(0.0, 1e4)),
            default: "4",
            help: "distance from the model's end-disk position that counts as a contact, mm",
        },
        ParamSpec {
            name: "hold_s",
            kind: ParamKind::Float(Bound::within(0.0, MAX_SPAN_S)),
            default: "0.05",
            help: "how long the distance must stay over the threshold, s",
        },
    ],
    threshold: Some("threshold_mm"),
    needs_load_cells: false,
    build,
};

fn build(ctx: &BuildContext<'_>, params: &Params) -> Result<Built, PipelineError> {
    let threshold_m = params.f64("threshold_mm").unwrap_or(DEFAULT_THRESHOLD_MM) * 1e-3;
    let hold_s = params.f64("hold_s").unwrap_or(DEFAULT_HOLD_S);
    Ok(Built {
        detector: Box::new(PoseResidual::new(ctx.robot, threshold_m, hold_s)),
        localizer: None,
        pipeline: None,
    })
}

struct PoseResidual {
    segments: Vec<Channel>,
    threshold_m: f64,
}

struct Channel {
    segment: Segment,
    sensors: SegmentSensors,
    window: DetectionWindow,
    records: RecordLog,
    /// The last measured residual (before the registration's correction) and its time.
    last: Option<(f64, Vec3)>,
    /// The registration's correction, subtracted from every residual, m ({B_k}).
    registration_m: Vec3,
}

impl PoseResidual {
    fn new(robot: &Robot, threshold_m: f64, hold_s: f64) -> Self {
        let segments = (1..=robot.n_segments())
            .map(|k| Channel {
                segment: robot.segments[k - 1].clone(),
                sensors: SegmentSensors::of(robot, k),
                window: DetectionWindow::new(hold_s),
                records: RecordLog::new(),
                last: None,
                registration_m: Vec3::zeros(),
            })
            .collect();
        Self {
            segments,
            threshold_m,
        }
    }
}

impl Detector for PoseResidual {
    fn push(
        &mut self,
        sample: &Sample,
        events: &mut Vec<PipelineEvent>,
    ) -> Result<(), PipelineError> {
        for (i, ch) in self.segments.iter_mut().enumerate() {
            let Some((_, measured)) = ch.sensors.relative(sample) else {
                continue;
            };
            let psi = sample.psi[i];
            let model = end_disk_in_base(&ch.segment, psi);
            let residual = measured.p_g_in_b - model.translation.vector;
            let t = sample.t_s;
            if let Some((t_last, last)) = ch.last {
                if t - t_last >= REREGISTER_GAP_S {
                    ch.registration_m += residual - last;
                }
            }
            ch.last = Some((t, residual));
            let residual_m = (residual - ch.registration_m).norm();
            let event = ch.window.step(t, t, Some(residual_m > self.threshold_m));
            ch.records.push(SmdRecord {
                step: DetectorStep {
                    t_s: t,
                    available_s: t,
                    score: Some(residual_m),
                    threshold: self.threshold_m,
                    gate_open: true,
                    omega_model_rad_s: 0.0,
                    isa_expected: None,
                    isa_sensed: None,
                    event,
                },
                psi,
                psi_dot: sample.psi_dot.get(i).copied().unwrap_or(PsiDot::default()),
            });
            let segment = i + 1;
            if let Some(WindowEvent::Detected(detection)) = event {
                events.push(PipelineEvent::Detected { segment, detection });
            }
        }
        Ok(())
    }

    fn detection(&self, k: usize) -> Option<Detection> {
        self.segments.get(k.wrapping_sub(1))?.window.detection()
    }

    fn monitored(&self, k: usize) -> bool {
        self.segments
            .get(k.wrapping_sub(1))
            .is_some_and(|c| c.sensors.monitored())
    }

    fn records(&self, k: usize) -> &RecordLog {
        self.segments
            .get(k.wrapping_sub(1))
            .map_or(&NO_RECORDS, |c| &c.records)
    }

    fn threshold(&self, _k: usize) -> Option<f64> {
        Some(self.threshold_m)
    }

    fn describe(&self) -> String {
        "end-disk position against the constant-curvature model".to_string()
    }
}
