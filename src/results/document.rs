//! The results document (docs/design.md, "Results"): what a replay or one trial found, per segment.

use super::trial::GroundTruth;
use crate::localize::Localization;
use crate::method::MethodId;
use crate::pipeline::{read_detection_order, Pipeline, PipelineConfig, Reading, SensorFault};
use serde::Serialize;

/// One segment's row of the results document.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SegmentResult {
    pub segment: usize,
    pub monitored: bool,
    pub detected: bool,
    /// When the first over-threshold estimate of the window was available, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub window_start_s: Option<f64>,
    /// When the detection was known (the newest sample behind it), s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub detected_at_s: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub localization: Option<Localization>,
    /// Detected, but the stream ended while the localizer was gathering: its posterior on the
    /// evidence so far (a localizer that keeps one; not an answer, and not scored).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pending_localization: Option<Localization>,
    /// Largest score with the gate open, in the score's units (for the paper's method μ_k in
    /// m: how close free motion came to ε_k).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_gated_smd_m: Option<f64>,
    /// The detector's threshold, in the score's units (the paper's ε_k, m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub epsilon_m: Option<f64>,
    /// When a sensor fault kept the segment unwatched, s ([start, end] each).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub unmonitored_s: Vec<[f64; 2]>,
}

/// How the pipeline ran, so a result can be reproduced.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PipelineInfo {
    #[serde(flatten)]
    pub config: PipelineConfig,
    pub estimator_name: String,
    /// The estimator's look-ahead at the log's median sample period, s.
    pub estimator_delay_s: f64,
}

/// Where the data came from.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SourceInfo {
    pub robot: String,
    pub robot_file: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub log_file: Option<String>,
    pub samples: usize,
    pub dropouts: usize,
    /// Median sample period, s.
    pub sample_period_s: f64,
}

/// The results document of one method on one stream (`axode replay`, one trial of `axode run`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Results {
    pub segments: Vec<SegmentResult>,
    pub detection_order: Vec<usize>,
    pub reading: Reading,
    pub method: MethodId,
    /// How the paper's pipeline ran (the `paper` method only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pipeline: Option<PipelineInfo>,
    pub source: SourceInfo,
    /// The sensor faults the guard found (and masked) instead of contacts.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub sensor_faults: Vec<SensorFault>,
}

impl SegmentResult {
    /// Whether the segment was unwatched (a sensor fault masked it) at any time from `from_s`
    /// to `until_s`.
    pub fn unwatched_between(&self, from_s: f64, until_s: f64) -> bool {
        self.unmonitored_s
            .iter()
            .any(|[a, b]| *a <= until_s && *b >= from_s)
    }
}

impl Results {
    /// Whether segment `k`'s detection at `detected_s` is a more distal contact's effect (A3),
    /// not a contact of its own: the paper's reading puts it after a distal segment's detection,
    /// or a distal contact of `truth` began before it while its own segment was unwatched (a
    /// sensor fault masked it from the contact to this detection), so that this segment was the
    /// first that could feel its load.
    pub fn distal_effect(&self, k: usize, detected_s: f64, truth: &[GroundTruth]) -> bool {
        self.reading.affected.iter().any(|a| a.segment == k)
            || truth
                .iter()
                .filter(|g| g.segment > k && g.first_contact_s <= detected_s)
                .any(|g| {
                    self.segments.iter().any(|s| {
                        s.segment == g.segment && s.unwatched_between(g.first_contact_s, detected_s)
                    })
                })
    }

    /// The document of what `pipeline` found on the stream `source` describes.
    pub fn of_pipeline(pipeline: &Pipeline, source: SourceInfo) -> Self {
        let outcomes = pipeline.outcomes();
        let segments = outcomes
            .iter()
            .map(|o| SegmentResult {
                segment: o.segment,
                monitored: o.monitored,
                detected: o.detection.is_some(),
                window_start_s: o.detection.map(|d| d.window_start_available_s),
                detected_at_s: o.detection.map(|d| d.detected_available_s),
                localization: o.localization.clone(),
                pending_localization: o.pending.clone(),
                max_gated_smd_m: pipeline.records(o.segment).max_gated_score(),
                epsilon_m: o.threshold,
                unmonitored_s: o.unmonitored_s.clone(),
            })
            .collect();
        let reading = read_detection_order(&outcomes);
        let info = pipeline.config().map(|config| PipelineInfo {
            config: config.clone(),
            estimator_name: pipeline.estimator_name(),
            estimator_delay_s: pipeline.estimator_delay_s(source.sample_period_s),
        });
        Self {
            segments,
            detection_order: reading.order.clone(),
            reading,
            method: pipeline.method().clone(),
            pipeline: info,
            source,
            sensor_faults: pipeline.sensor_faults().to_vec(),
        }
    }

    /// Pretty JSON; the same results give the same bytes.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("results are plain data");
        s.push('\n');
        s
    }
}
