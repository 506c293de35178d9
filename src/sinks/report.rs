//! The results document of DESIGN.md (JSON) and the readable per-segment report.

use crate::localize::{Aggregate, Localization};
use crate::pipeline::{read_detection_order, PipelineConfig, Reading, SegmentOutcome, SmdRecord};
use crate::robot::Robot;
use serde::Serialize;
use std::fmt::Write as _;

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

    /// The readable report: per segment, detection, window, localization and the candidate row
    /// (mm) with its minimum marked, as in the paper's Tables III–V.
    pub fn to_text(&self) -> String {
        let mut out = String::new();
        let src = &self.source;
        let _ = writeln!(
            out,
            "robot {} ({}), {} samples every {:.1} ms, {} sensor dropouts{}",
            src.robot,
            src.robot_file,
            src.samples,
            src.sample_period_s * 1e3,
            src.dropouts,
            src.log_file
                .as_ref()
                .map_or(String::new(), |l| format!(", log {l}"))
        );
        let p = &self.pipeline;
        let _ = writeln!(
            out,
            "twist estimator {} (look-ahead {:.3} s), localization by the {} SMD",
            p.estimator_name,
            p.estimator_delay_s,
            match p.config.aggregate {
                Aggregate::Mean => "mean",
                Aggregate::Median => "median",
            }
        );
        for s in &self.segments {
            let eps_mm = s.epsilon_m * 1e3;
            if !s.monitored {
                let _ = writeln!(
                    out,
                    "segment {}: not monitored (its base or end disk has no sensor)",
                    s.segment
                );
                continue;
            }
            let peak = s
                .max_gated_smd_m
                .map_or("no gated sample".to_string(), |m| {
                    format!("max μ {:.1} mm", m * 1e3)
                });
            match (s.window_start_s, s.detected_at_s) {
                (Some(w), Some(d)) => {
                    let _ = writeln!(
                        out,
                        "segment {}: DETECTED at {d:.3} s (window from {w:.3} s; ε {eps_mm:.1} mm, {peak})",
                        s.segment
                    );
                }
                _ => {
                    let _ = writeln!(
                        out,
                        "segment {}: no detection (ε {eps_mm:.1} mm, {peak})",
                        s.segment
                    );
                }
            }
            if let Some(loc) = &s.localization {
                let _ = writeln!(
                    out,
                    "  localized at disk {} (σ = {:.1} mm)",
                    loc.disk,
                    loc.sigma_m * 1e3
                );
                out.push_str(&candidate_table(loc));
            }
        }
        let _ = writeln!(out, "reading: {}", self.reading.text);
        out
    }
}

/// The candidates d_0 … d_N as two aligned rows, the minimum in brackets.
pub fn candidate_table(loc: &Localization) -> String {
    let mut head = String::from("  disk     ");
    let mut row = String::from("  SMD [mm] ");
    for c in &loc.candidates {
        let cell = match c.score(loc.aggregate) {
            Some(v) if c.disk == loc.disk => format!("[{:.1}]", v * 1e3),
            Some(v) => format!("{:.1}", v * 1e3),
            None => "-".to_string(),
        };
        let _ = write!(head, "{:>8}", format!("d{}", c.disk));
        let _ = write!(row, "{cell:>8}");
    }
    format!("{head}\n{row}\n")
}
