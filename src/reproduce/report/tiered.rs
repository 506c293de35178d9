//! The section "With the tiered controller": Figs 7–11 and Tables III–V run again with the
//! paper's tiered controller (Section VII), beside the open-loop runs of the sections above.
//! Numbers and facts only, like `view.rs`; `templates/tiered.md` says them.

use super::super::figures::{Repeatability, SegmentInstants};
use super::super::paper;
use super::super::runs::{Runs, Variant};
use super::super::tables::{self, OurTable, TableSummary};
use super::figure_views::{detections, DetectionView};
use super::view::{LocalizerLine, TieredInputs};
use super::{fig11_stem, FigureSummary};
use crate::control::ControllerConfig;
use serde::Serialize;

/// The section, as data.
#[derive(Debug, Clone, Serialize)]
pub struct TieredView {
    /// K_p (1/s), K_d, κ and the bound on the correction (°) the runs had.
    pub kp_per_s: f64,
    pub kd: f64,
    pub kappa: f64,
    pub max_correction_deg: f64,
    pub figures: Vec<TieredFigure>,
    pub fig11: TieredFig11,
    pub tables: Vec<TieredTable>,
}

/// One of Figs 7–10, open loop and tiered.
#[derive(Debug, Clone, Serialize)]
pub struct TieredFigure {
    pub figure: String,
    pub scenario: String,
    pub paper_order: Vec<usize>,
    pub open_loop: Vec<DetectionView>,
    pub open_loop_agrees: bool,
    pub tiered: Vec<DetectionView>,
    pub tiered_agrees: bool,
    /// The tiered run's figure (PNG, SVG).
    pub images: Vec<String>,
    /// The tiered run's segments, and the open-loop ones' largest gated μ_k beside them.
    pub segments: Vec<SegmentInstants>,
    pub open_loop_max_gated_mu_mm: Vec<Option<f64>>,
}

/// Fig 11, open loop and tiered.
#[derive(Debug, Clone, Serialize)]
pub struct TieredFig11 {
    pub paper_spread_s: f64,
    pub open_loop: Repeatability,
    pub tiered: Repeatability,
    pub images: Vec<String>,
}

/// One of Tables III–V: the paper's, ours open loop, ours tiered (with its table).
#[derive(Debug, Clone, Serialize)]
pub struct TieredTable {
    pub number: &'static str,
    pub segment: usize,
    pub paper: TableSummary,
    pub open_loop: Option<TableSummary>,
    pub tiered: Option<TableSummary>,
    /// The tiered runs' table and summary line.
    pub markdown: Option<String>,
    pub summary_line: Option<String>,
    /// Every localizer on the same tiered trials.
    pub localizers: Vec<LocalizerLine>,
}

/// The controller the tiered runs had (the first one's: `runs::with_tiered` gives every scene
/// the defaults unless it names its own gains).
pub fn controller_of(runs: &Runs) -> ControllerConfig {
    runs.runs
        .iter()
        .find(|r| r.variant == Variant::Tiered)
        .and_then(|r| r.trial.controller)
        .unwrap_or_default()
}

/// The section from the open-loop numbers and the tiered ones.
pub fn view(
    runs: &Runs,
    open_figures: &[FigureSummary],
    open_repeatability: &Repeatability,
    open_tables: &[OurTable],
    t: &TieredInputs<'_>,
) -> TieredView {
    let gains = controller_of(runs).tiered().copied().unwrap_or_default();
    let figures = open_figures
        .iter()
        .zip(t.figures)
        .zip(paper::SMD_FIGURES.iter())
        .map(|((open, tiered), pf)| TieredFigure {
            figure: tiered.figure.clone(),
            scenario: tiered.scenario.clone(),
            paper_order: pf.detections.iter().map(|d| d.0).collect(),
            open_loop: detections(&open.detection_order, &open.segments),
            open_loop_agrees: open.agrees_with_paper,
            tiered: detections(&tiered.detection_order, &tiered.segments),
            tiered_agrees: tiered.agrees_with_paper,
            images: tiered.images.clone(),
            open_loop_max_gated_mu_mm: tiered
                .segments
                .iter()
                .map(|s| {
                    open.segments
                        .iter()
                        .find(|o| o.segment == s.segment)
                        .and_then(|o| o.max_gated_mu_mm)
                })
                .collect(),
            segments: tiered.segments.clone(),
        })
        .collect();
    let find = |ours: &[OurTable], k: usize| ours.iter().find(|o| o.segment == k).cloned();
    let tables = paper::TABLES
        .iter()
        .map(|pt| {
            let tiered = find(t.ours, pt.segment);
            TieredTable {
                number: pt.number,
                segment: pt.segment,
                paper: tables::paper_summary(pt),
                open_loop: find(open_tables, pt.segment).map(|o| o.summary),
                tiered: tiered.as_ref().map(|o| o.summary.clone()),
                markdown: tiered.as_ref().map(tables::our_markdown),
                summary_line: tiered.as_ref().map(|o| tables::summary_line(&o.summary)),
                localizers: tiered.as_ref().map_or(Vec::new(), LocalizerLine::of),
            }
        })
        .collect();
    TieredView {
        kp_per_s: gains.kp_per_s,
        kd: gains.kd,
        kappa: gains.kappa,
        max_correction_deg: gains.max_correction_rad.to_degrees(),
        figures,
        fig11: TieredFig11 {
            paper_spread_s: paper::FIG_11_SPREAD_S,
            open_loop: open_repeatability.clone(),
            tiered: t.repeatability.clone(),
            images: ["png", "svg"]
                .iter()
                .map(|ext| format!("{}.{ext}", fig11_stem(Variant::Tiered)))
                .collect(),
        },
        tables,
    }
}
