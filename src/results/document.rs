//! The results document (docs/design.md, "Results"): what a replay or one trial found, per segment.

use crate::localize::Localization;
use crate::pipeline::{read_detection_order, PipelineConfig, Reading, SegmentOutcome, SmdRecord};
use crate::robot::Robot;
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
    /// Largest μ_k with the gate open, m (how close free motion came to ε_k).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_gated_smd_m: Option<f64>,
    pub epsilon_m: f64,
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

/// The results document written by `axode replay` (and later `axode run`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Results {
    pub segments: Vec<SegmentResult>,
    pub detection_order: Vec<usize>,
    pub reading: Reading,
    pub pipeline: PipelineInfo,
    pub source: SourceInfo,
}

impl Results {
    /// Assembles the document; `records(k)` gives segment k's μ_k(t).
    pub fn new<'a>(
        robot: &Robot,
        outcomes: &[SegmentOutcome],
        records: impl Fn(usize) -> &'a [SmdRecord],
        pipeline: PipelineInfo,
        source: SourceInfo,
    ) -> Self {
        let epsilon = |o: &SegmentOutcome| {
            pipeline
                .config
                .epsilon_m
                .as_ref()
                .map_or(robot.segments[o.segment - 1].detection.epsilon_m, |e| {
                    e[o.segment - 1]
                })
        };
        let segments = outcomes
            .iter()
            .map(|o| SegmentResult {
                segment: o.segment,
                monitored: o.monitored,
                detected: o.detection.is_some(),
                window_start_s: o.detection.map(|d| d.window_start_available_s),
                detected_at_s: o.detection.map(|d| d.detected_available_s),
                localization: o.localization.clone(),
                max_gated_smd_m: records(o.segment)
                    .iter()
                    .filter(|r| r.step.gate_open)
                    .filter_map(|r| r.step.score)
                    .max_by(f64::total_cmp),
                epsilon_m: epsilon(o),
            })
            .collect();
        let reading = read_detection_order(outcomes);
        Self {
            segments,
            detection_order: reading.order.clone(),
            reading,
            pipeline,
            source,
        }
    }

    /// Pretty JSON; the same results give the same bytes.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("results are plain data");
        s.push('\n');
        s
    }
}
