//! What the report says, as data: [`ReportView`] gathers the numbers of every section and the
//! facts that decide which sentences the templates write (does an order agree with the paper,
//! which segments exist, which scene stands for which). Nothing here is prose; the templates
//! in `src/reproduce/templates/` are, and `render.rs` formats the numbers.

use super::super::a3a4::{A3A4Row, A4Verdict, Instant};
use super::super::figures::{AxodeStats, Repeatability};
use super::super::paper;
use super::super::runs::{self, Runs, Variant};
use super::super::tables::{self, OurTable, TableSummary};
use super::assumptions::{self, AssumptionsView};
use super::figure_views::{self, Fig11View, Fig4View, FigureView, OrderView};
use super::notes::{self, TableNote};
use super::tiered::{self, TieredView};
use super::{FigureSummary, Options};
use crate::reproduce::kastner_wall::WallSummary;
use crate::scenario::{ObstacleSpec, Scenario, Trajectory};
use crate::sim::SimConfig;
use serde::Serialize;

/// Everything the templates read.
#[derive(Debug, Clone, Serialize)]
pub struct ReportView {
    pub header: Header,
    pub glance: Glance,
    pub fig4: Fig4View,
    pub figures: Vec<FigureView>,
    pub order: OrderView,
    pub fig11: Fig11View,
    pub tables: Vec<TableView>,
    pub assumptions: AssumptionsView,
    /// Figs 7–11 and Tables III–V with the tiered controller, when they were run.
    pub tiered: Option<TieredView>,
    /// Kastner et al.'s wall experiment, when it was run.
    pub kastner_wall: Option<WallSummary>,
    /// DESectBot's decoupling test and trajectory following beside seed 001's, when run.
    pub desectbot: Option<crate::reproduce::desectbot::DesectbotSummary>,
    /// Every image written, relative to the output directory.
    pub images: Vec<String>,
    pub runs: usize,
}

/// The top of the report: how it was made and from what.
#[derive(Debug, Clone, Serialize)]
pub struct Header {
    /// `--trials N` as given.
    pub trials_flag: Option<usize>,
    pub robot_file: String,
    /// The scenes' trajectories, each once.
    pub trajectories: Vec<TrajectoryView>,
    /// From the earliest start to the latest end of the commanded motion, s.
    pub motion_span_s: Option<Span>,
    /// The physics steps in use, ms, ascending, each once.
    pub physics_steps_ms: Vec<f64>,
    /// The pipeline of trial 0 of the first run.
    pub pipeline: Option<PipelineView>,
    pub scenes: Vec<SceneView>,
    pub free_runs: usize,
    /// Runs with the tiered controller (0 when they were not made).
    pub tiered_runs: usize,
    pub axode_scene: &'static str,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum TrajectoryView {
    Quintic {
        psi_start_deg: Vec<f64>,
        psi_end_deg: Vec<f64>,
        t_start_s: f64,
        duration_s: f64,
        /// The paper's ψ_s → ψ_f in its 5 s.
        papers: bool,
    },
    Waypoints {
        points: usize,
    },
}

#[derive(Debug, Clone, Serialize)]
pub struct PipelineView {
    pub estimator: String,
    pub estimator_delay_s: f64,
    /// "mean" or "median".
    pub aggregate: &'static str,
}

#[derive(Debug, Clone, Serialize)]
pub struct SceneView {
    pub name: String,
    pub obstacles: Vec<ObstacleView>,
    pub sensor: SensorView,
    pub trials: usize,
    pub seed: u64,
}

#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum ObstacleView {
    /// `hit = { segment, disk, at_s }`.
    Rod {
        segment: usize,
        disk: usize,
        at_s: f64,
    },
    Named {
        name: String,
    },
}

/// A scene's tracker: its preset and what the scene overrides.
#[derive(Debug, Clone, Serialize)]
pub struct SensorView {
    pub preset: String,
    pub jitter_position_mm: Option<f64>,
    pub jitter_rotation_deg: Option<f64>,
    pub rate_hz: Option<f64>,
}

/// The "at a glance" table's rows beyond the figures (which it reads from `figures`).
#[derive(Debug, Clone, Serialize)]
pub struct Glance {
    pub repeatability_scene: &'static str,
    pub paper_spread_s: f64,
    pub paper_trials: usize,
    pub tables: Vec<GlanceTable>,
    pub headline_pct_of_l: f64,
    pub paper_mean_pct_of_l: Option<f64>,
    pub our_mean_pct_of_l: Option<f64>,
    /// Our mean localization error is below the abstract's headline.
    pub headline_met: Option<bool>,
    /// Contacts at detection where A4 is judged, and those where it holds.
    pub a4_judged: usize,
    pub a4_holds: usize,
}

#[derive(Debug, Clone, Serialize)]
pub struct GlanceTable {
    pub number: &'static str,
    pub segment: usize,
    pub paper: TableSummary,
    pub ours: Option<TableSummary>,
    /// Every row of ours detected and within one disk (None without a localize scene).
    pub all_within_one: Option<bool>,
}

/// A range of values, lowest and highest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Span {
    pub lo: f64,
    pub hi: f64,
}

impl Span {
    pub fn of(v: &[f64]) -> Option<Span> {
        (!v.is_empty()).then(|| Span {
            lo: v.iter().cloned().fold(f64::MAX, f64::min),
            hi: v.iter().cloned().fold(f64::MIN, f64::max),
        })
    }
}

/// One of Tables III–V.
#[derive(Debug, Clone, Serialize)]
pub struct TableView {
    pub number: &'static str,
    pub segment: usize,
    pub ours: Option<OurTableView>,
    pub localize_prefix: &'static str,
    /// Table II's disks of the segment, and the columns the paper printed (d_0 … d_7).
    pub paper_disks: usize,
    pub printed_disks: usize,
    pub paper_markdown: String,
    pub paper_summary_line: String,
    pub notes: Vec<TableNote>,
}

#[derive(Debug, Clone, Serialize)]
pub struct OurTableView {
    pub scenes: Vec<String>,
    pub disks: usize,
    pub markdown: String,
    pub summary_line: String,
    /// Every localizer on the same trials, each with its summary line.
    pub localizers: Vec<LocalizerLine>,
}

/// One localizer's summary line under a table.
#[derive(Debug, Clone, Serialize)]
pub struct LocalizerLine {
    pub label: String,
    pub line: String,
}

impl LocalizerLine {
    pub fn of(t: &OurTable) -> Vec<Self> {
        t.localizers
            .iter()
            .map(|l| LocalizerLine {
                label: l.label.clone(),
                line: tables::summary_line(&l.summary),
            })
            .collect()
    }
}

/// What the report is made of: the runs, what was read off them, and the options.
pub struct Inputs<'a> {
    pub runs: &'a Runs,
    pub options: &'a Options,
    pub figures: &'a [FigureSummary],
    pub repeatability: &'a Repeatability,
    pub axode_stats: &'a [AxodeStats],
    pub ours: &'a [OurTable],
    pub a3a4: &'a [A3A4Row],
    pub groups: &'a [(String, Vec<String>)],
    pub images: &'a [String],
    pub tiered: Option<TieredInputs<'a>>,
    pub kastner_wall: Option<&'a WallSummary>,
    pub desectbot: Option<&'a crate::reproduce::desectbot::DesectbotSummary>,
}

/// What was read off the tiered runs.
pub struct TieredInputs<'a> {
    pub figures: &'a [FigureSummary],
    pub repeatability: &'a Repeatability,
    pub ours: &'a [OurTable],
}

impl ReportView {
    pub fn new(i: &Inputs) -> ReportView {
        let figures: Vec<FigureView> = i
            .figures
            .iter()
            .zip(paper::SMD_FIGURES.iter())
            .map(|(f, pf)| figure_views::figure_view(f, pf, i))
            .collect();
        ReportView {
            header: header(i.runs, i.options),
            glance: glance(i.ours, i.a3a4),
            fig4: figure_views::fig4(i.runs, i.axode_stats),
            order: figure_views::order(&figures, i.repeatability, i.runs),
            figures,
            fig11: figure_views::fig11(i.repeatability, i.runs),
            tables: paper::TABLES
                .iter()
                .map(|pt| table_view(pt, i.ours.iter().find(|t| t.segment == pt.segment), i))
                .collect(),
            assumptions: assumptions::view(i.runs, i.a3a4, i.groups, i.ours, i.figures),
            tiered: i
                .tiered
                .as_ref()
                .map(|t| tiered::view(i.runs, i.figures, i.repeatability, i.ours, t)),
            kastner_wall: i.kastner_wall.cloned(),
            desectbot: i.desectbot.cloned(),
            images: i.images.to_vec(),
            runs: i.runs.runs.len(),
        }
    }
}

pub fn sensor(s: &Scenario) -> SensorView {
    let o = &s.sensors.overrides;
    SensorView {
        preset: s.sensors.preset.clone(),
        jitter_position_mm: o.jitter_position_m.map(|j| j * 1e3),
        jitter_rotation_deg: o.jitter_rotation_rad.map(f64::to_degrees),
        rate_hz: o.rate_hz,
    }
}

fn obstacles(s: &Scenario) -> Vec<ObstacleView> {
    s.obstacles
        .iter()
        .map(|o| match o {
            ObstacleSpec::Hit {
                segment,
                disk,
                at_s,
                ..
            } => ObstacleView::Rod {
                segment: *segment,
                disk: *disk,
                at_s: *at_s,
            },
            ObstacleSpec::Explicit(o) => ObstacleView::Named {
                name: o.name.clone(),
            },
        })
        .collect()
}

fn trajectory(t: &Trajectory) -> TrajectoryView {
    let deg = |v: &[crate::sample::Psi]| -> Vec<f64> {
        v.iter()
            .flat_map(|p| [p.theta_l.to_degrees(), p.delta.to_degrees()])
            .collect()
    };
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6)
    };
    match t {
        Trajectory::Quintic(crate::synth::QuinticTrajectory {
            psi_start,
            psi_end,
            t_start_s,
            duration_s,
        }) => {
            let (start, end) = (deg(psi_start), deg(psi_end));
            TrajectoryView::Quintic {
                papers: same(&start, &paper::PSI_START_DEG)
                    && same(&end, &paper::PSI_END_DEG)
                    && (duration_s - paper::TRAJECTORY_DURATION_S).abs() < 1e-9,
                psi_start_deg: start,
                psi_end_deg: end,
                t_start_s: *t_start_s,
                duration_s: *duration_s,
            }
        }
        Trajectory::Waypoints { points } => TrajectoryView::Waypoints {
            points: points.len(),
        },
        Trajectory::TaskSpace(path) => TrajectoryView::Waypoints {
            points: path.points.len(),
        },
    }
}

/// When the commanded motion starts, s.
fn start_s(t: &Trajectory) -> f64 {
    match t {
        Trajectory::Quintic(q) => q.t_start_s,
        Trajectory::Waypoints { points } => points.first().map_or(0.0, |(t, _)| *t),
        Trajectory::TaskSpace(path) => path.points.first().map_or(0.0, |(t, _)| *t),
    }
}

fn header(runs: &Runs, options: &Options) -> Header {
    let any = runs.scenes.values().next().expect("scenes loaded");
    let mut steps: Vec<f64> = runs
        .scenes
        .values()
        .map(|s| s.physics.apply(SimConfig::default()).dt_s * 1e3)
        .collect();
    steps.sort_by(f64::total_cmp);
    steps.dedup();
    let mut trajectories: Vec<TrajectoryView> = Vec::new();
    for s in runs.scenes.values() {
        let t = trajectory(&s.trajectory);
        if !trajectories.contains(&t) {
            trajectories.push(t);
        }
    }
    let first = runs.runs.first().map(|r| &r.trial.results);
    let starts: Vec<f64> = runs
        .scenes
        .values()
        .map(|s| start_s(&s.trajectory))
        .collect();
    let ends: Vec<f64> = runs.scenes.values().map(|s| s.trajectory.end_s()).collect();
    Header {
        motion_span_s: Span::of(&starts)
            .zip(Span::of(&ends))
            .map(|(a, b)| Span { lo: a.lo, hi: b.hi }),
        trials_flag: options.trials,
        robot_file: any
            .robot_file
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
        trajectories,
        physics_steps_ms: steps,
        pipeline: first
            .and_then(|r| r.pipeline.as_ref())
            .map(|p| PipelineView {
                estimator: p.estimator_name.clone(),
                estimator_delay_s: p.estimator_delay_s,
                aggregate: match p.config.aggregate {
                    crate::localize::Aggregate::Mean => "mean",
                    crate::localize::Aggregate::Median => "median",
                },
            }),
        scenes: runs
            .scenes
            .iter()
            .map(|(name, s)| SceneView {
                name: name.clone(),
                obstacles: obstacles(s),
                sensor: sensor(s),
                trials: runs.of(name, Variant::AsScene).len(),
                seed: s.seed,
            })
            .collect(),
        free_runs: runs
            .runs
            .iter()
            .filter(|r| r.variant == Variant::Free)
            .count(),
        tiered_runs: runs
            .runs
            .iter()
            .filter(|r| r.variant == Variant::Tiered)
            .count(),
        axode_scene: runs::AXODE_SCENE,
    }
}

/// The mean localization error over the detected rows of several tables, % of L.
fn mean_pct(it: impl Iterator<Item = TableSummary>) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    for s in it {
        if let Some(m) = s.mean_abs_error_disks {
            let scored = s.detected;
            sum += 100.0 * m / s.disks as f64 * scored as f64;
            n += scored;
        }
    }
    (n > 0).then(|| sum / n as f64)
}

fn glance(ours: &[OurTable], a3a4_rows: &[A3A4Row]) -> Glance {
    let tables = paper::TABLES
        .iter()
        .map(|pt| {
            let mine = ours.iter().find(|t| t.segment == pt.segment);
            GlanceTable {
                number: pt.number,
                segment: pt.segment,
                paper: tables::paper_summary(pt),
                ours: mine.map(|t| t.summary.clone()),
                all_within_one: mine.map(|t| {
                    t.summary.detected == t.summary.rows && t.summary.within_one == t.summary.rows
                }),
            }
        })
        .collect();
    let our_mean = mean_pct(ours.iter().map(|t| t.summary.clone()));
    let headline_pct = 100.0 * paper::HEADLINE_ERROR_FRACTION_OF_L;
    let judged: Vec<&A3A4Row> = a3a4_rows
        .iter()
        .filter(|r| r.instant == Instant::AtDetection && r.a4() != A4Verdict::NotJudged)
        .collect();
    Glance {
        repeatability_scene: runs::REPEATABILITY_SCENE,
        paper_spread_s: paper::FIG_11_SPREAD_S,
        paper_trials: paper::FIG_11_TRIALS,
        tables,
        headline_pct_of_l: headline_pct,
        paper_mean_pct_of_l: mean_pct(paper::TABLES.iter().map(tables::paper_summary)),
        our_mean_pct_of_l: our_mean,
        headline_met: our_mean.map(|m| m < headline_pct),
        a4_judged: judged.len(),
        a4_holds: judged.iter().filter(|r| r.a4() == A4Verdict::Holds).count(),
    }
}

fn table_view(pt: &paper::PaperTable, mine: Option<&OurTable>, i: &Inputs) -> TableView {
    TableView {
        number: pt.number,
        segment: pt.segment,
        ours: mine.map(|t| {
            let mut scenes: Vec<String> = t.rows.iter().map(|r| r.scene.clone()).collect();
            scenes.dedup();
            OurTableView {
                scenes,
                disks: t.disks,
                markdown: tables::our_markdown(t),
                summary_line: tables::summary_line(&t.summary),
                localizers: LocalizerLine::of(t),
            }
        }),
        localize_prefix: runs::LOCALIZE_PREFIX,
        paper_disks: pt.disks,
        printed_disks: PRINTED_DISKS,
        paper_markdown: tables::paper_markdown(pt),
        paper_summary_line: tables::summary_line(&tables::paper_summary(pt)),
        notes: mine.map_or(Vec::new(), |t| notes::table_notes(pt, t, i.runs, i.a3a4)),
    }
}

/// The paper printed d_0 … d_7 for every segment.
const PRINTED_DISKS: usize = 7;
