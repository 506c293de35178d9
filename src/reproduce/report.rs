//! The report: runs everything, draws the figures, and writes `report.md` with the paper's
//! numbers beside ours, `summary.json` (the same numbers for machines), and each run's results
//! document under `runs/`. Nothing in the report depends on the machine, the number of cores
//! or the output directory: the same scenes give the same bytes.
//!
//! - `view.rs`: what the report says, as data ([`view::ReportView`]);
//! - `figure_views.rs`: the same for Figs 4, 7–11 and the detection order;
//! - `notes.rs`: the differences from the paper found in the numbers;
//! - `assumptions.rs`: the A3/A4 section's numbers and readings;
//! - `tiered.rs`: the figures and tables again with the tiered controller, beside open loop;
//! - `render.rs`: the templates (`src/reproduce/templates/`) and their filters.

mod assumptions;
mod figure_views;
mod notes;
mod render;
mod tiered;
mod view;

use super::a3a4::{self, A3A4Row};
use super::figures::{self, sub, AxodeStats, Repeatability, SegmentInstants};
use super::paper;
use super::plot;
use super::runs::{self, Runs, Variant};
use super::tables::{self, TableSummary};
use super::ReproduceError;
use crate::control::ControllerConfig;
use crate::scenario::{ObstacleSpec, Reaction, Scenario};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What to run and where to write.
#[derive(Debug, Clone)]
pub struct Options {
    /// Directory for report.md, the figures, summary.json and runs/ (created).
    pub out_dir: PathBuf,
    /// Where the scenes are (the embedded catalogue, or a directory).
    pub scenes: crate::scenario::Catalogue,
    /// Trials of the repeating scenes (Fig 11, Tables III–V); default: each scene's own.
    pub trials: Option<usize>,
    /// Also run Figs 7–11 and Tables III–V with the paper's tiered controller on (Section VII),
    /// beside the open-loop runs (the same trials and seeds).
    pub tiered: bool,
    /// Also run Kastner et al.'s wall experiment (seed 004, `sweeps/kastner-wall.toml`) with
    /// every method, `trials` seeds per cell (default its ten).
    pub kastner_wall: bool,
    /// Also run DESectBot's decoupling test and trajectory following (seed 001).
    pub desectbot: bool,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Ctrl-C (`axode reproduce`): once set, no further run starts and [`reproduce`] ends with
    /// [`ReproduceError::Interrupted`] before writing the report.
    pub stop: Option<std::sync::Arc<std::sync::atomic::AtomicBool>>,
}

impl Options {
    /// Whether the run was told to stop; an error to return if so.
    fn check_stop(&self) -> Result<(), ReproduceError> {
        match &self.stop {
            Some(flag) if flag.load(std::sync::atomic::Ordering::Relaxed) => {
                Err(ReproduceError::Interrupted)
            }
            _ => Ok(()),
        }
    }
}

/// One of Figs 7–10, in numbers.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FigureSummary {
    pub figure: String,
    pub scenario: String,
    pub duration_s: f64,
    pub segments: Vec<SegmentInstants>,
    pub detection_order: Vec<usize>,
    pub reading: String,
    pub agrees_with_paper: bool,
    pub images: Vec<String>,
}

/// One of Tables III–V: ours (if a localize scene constrains that segment) and the paper's.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TableComparison {
    pub table: String,
    pub segment: usize,
    pub ours: Option<TableSummary>,
    pub paper: TableSummary,
    /// Every localizer on our trials (the paper's Algorithm 2 first: `ours`).
    pub localizers: Vec<tables::LocalizerSummary>,
}

/// Everything the report states, for machines (`summary.json`).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    pub figures: Vec<FigureSummary>,
    pub repeatability: Repeatability,
    pub axode: Vec<AxodeStats>,
    pub tables: Vec<TableComparison>,
    pub a3a4: Vec<A3A4Row>,
    /// Every image written, relative to the output directory.
    pub images: Vec<String>,
    /// Trials run of each repeating scene.
    pub trials: BTreeMap<String, usize>,
    /// Runs made in all.
    pub runs: usize,
    /// Figs 7–11 and Tables III–V with the tiered controller, when they were run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tiered: Option<TieredSummary>,
    /// Kastner et al.'s wall experiment, when it was run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kastner_wall: Option<super::kastner_wall::WallSummary>,
    /// DESectBot's decoupling test and trajectory following (seed 001), when they were run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub desectbot: Option<super::desectbot::DesectbotSummary>,
}

/// Figs 7–11 and Tables III–V run with the tiered controller (Section VII).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TieredSummary {
    /// The controller as the runs had it.
    pub controller: ControllerConfig,
    pub figures: Vec<FigureSummary>,
    pub repeatability: Repeatability,
    pub tables: Vec<TableComparison>,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> ReproduceError + '_ {
    move |source| ReproduceError::Io {
        path: path.display().to_string(),
        source,
    }
}

/// The cells of Kastner's wall experiment, in the report directory.
const WALL_CSV: &str = "kastner_wall.csv";

/// The segment Fig 4 draws: segment 1 turns its bending plane (δ 0 → 45°) while it bends, so
/// its axode is a surface rather than a sheet of parallel axes.
const AXODE_SEGMENT: usize = 1;

/// Runs the scenes, writes the report into `options.out_dir`, and returns its numbers.
pub fn reproduce(options: &Options) -> Result<Summary, ReproduceError> {
    let out = &options.out_dir;
    std::fs::create_dir_all(out.join("runs")).map_err(io(out))?;
    let runs = runs::run_all(
        &options.scenes,
        options.trials,
        options.tiered,
        options.progress,
        options.stop.as_deref(),
    )?;
    options.check_stop()?;
    let mut images = Vec::new();
    let figs = smd_figures(&runs, Variant::AsScene, out, &mut images)?;
    let repeatability = fig11(&runs, Variant::AsScene, out, &mut images)?;
    let axode_stats = fig4(&runs, out, &mut images)?;
    let ours = tables::our_tables(&runs, Variant::AsScene);
    let tiered = if runs.has_tiered() {
        let figures = smd_figures(&runs, Variant::Tiered, out, &mut images)?;
        let repeatability = fig11(&runs, Variant::Tiered, out, &mut images)?;
        Some((
            figures,
            repeatability,
            tables::our_tables(&runs, Variant::Tiered),
        ))
    } else {
        None
    };
    let wall = if options.kastner_wall {
        let w = super::kastner_wall::run_wall(&options.scenes, options.trials, options.progress)?;
        options.check_stop()?;
        write_file(&out.join(WALL_CSV), &super::kastner_wall::cells_csv(&w))?;
        Some(w)
    } else {
        None
    };
    let desectbot = if options.desectbot {
        Some(super::desectbot::run_desectbot(&options.scenes)?)
    } else {
        None
    };
    options.check_stop()?;
    let groups = contact_scene_groups(&runs);
    let leaders: Vec<String> = groups.iter().map(|(n, _)| n.clone()).collect();
    let a3a4_rows = a3a4::measure_all(&runs, &leaders);

    let report_view = view::ReportView::new(&view::Inputs {
        runs: &runs,
        options,
        figures: &figs,
        repeatability: &repeatability,
        axode_stats: &axode_stats,
        ours: &ours,
        a3a4: &a3a4_rows,
        groups: &groups,
        images: &images,
        tiered: tiered.as_ref().map(|(f, r, t)| view::TieredInputs {
            figures: f,
            repeatability: r,
            ours: t,
        }),
        kastner_wall: wall.as_ref(),
        desectbot: desectbot.as_ref(),
    });
    let report = out.join("report.md");
    write_file(&report, &render::render(&report_view))?;
    write_runs(&runs, out)?;
    let summary = Summary {
        figures: figs,
        repeatability,
        axode: axode_stats,
        tables: table_comparisons(&ours),
        a3a4: a3a4_rows,
        images,
        trials: runs.trials.clone(),
        runs: runs.runs.len(),
        tiered: tiered.map(|(figures, repeatability, ours)| TieredSummary {
            controller: tiered::controller_of(&runs),
            figures,
            repeatability,
            tables: table_comparisons(&ours),
        }),
        kastner_wall: wall,
        desectbot,
    };
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).expect("plain data") + "\n";
    write_file(&path, &text)?;
    Ok(summary)
}

/// Ours beside the paper's, per table.
fn table_comparisons(ours: &[tables::OurTable]) -> Vec<TableComparison> {
    paper::TABLES
        .iter()
        .map(|pt| TableComparison {
            table: pt.number.to_string(),
            segment: pt.segment,
            ours: ours
                .iter()
                .find(|t| t.segment == pt.segment)
                .map(|t| t.summary.clone()),
            paper: tables::paper_summary(pt),
            localizers: ours
                .iter()
                .find(|t| t.segment == pt.segment)
                .map_or(Vec::new(), |t| t.localizers.clone()),
        })
        .collect()
}

/// What a variant's figure files and titles add: nothing open loop, `-tiered` and the
/// controller's name with the tiered controller.
fn figure_tag(variant: Variant) -> (&'static str, &'static str) {
    match variant {
        Variant::Tiered => ("-tiered", ", tiered controller"),
        _ => ("", ""),
    }
}

/// The file stem of Fig 11 of `variant`.
fn fig11_stem(variant: Variant) -> String {
    format!("fig11-repeatability-seg2{}", figure_tag(variant).0)
}

/// Figs 7–10 of `variant`: draws each and reads its numbers off trial 0.
fn smd_figures(
    runs: &Runs,
    variant: Variant,
    out: &Path,
    images: &mut Vec<String>,
) -> Result<Vec<FigureSummary>, ReproduceError> {
    let mut figs = Vec::new();
    let (file_tag, title_tag) = figure_tag(variant);
    for (pf, name) in paper::SMD_FIGURES.iter().zip(runs::SMD_FIGURE_SCENES) {
        let run = runs.first_of(name, variant).expect("planned");
        let s = &runs.scenes[name];
        let number = pf
            .figure
            .trim_start_matches("Fig. ")
            .parse::<u32>()
            .unwrap_or(0);
        let stem = format!("fig{number:02}-{name}{file_tag}");
        let fig = figures::smd_figure(
            &format!(
                "{} — {name}: μ₁, μ₂, μ₃ (trial 0, seed {}{title_tag})",
                pf.figure, run.trial.seed
            ),
            &run.trial,
            s.duration_s,
        );
        plot::write_time_figure(&fig, out, &stem)?;
        let files = vec![format!("{stem}.png"), format!("{stem}.svg")];
        images.extend(files.iter().cloned());
        figs.push(FigureSummary {
            figure: pf.figure.to_string(),
            scenario: name.to_string(),
            duration_s: s.duration_s,
            segments: figures::instants(&run.trial),
            detection_order: run.trial.results.detection_order.clone(),
            reading: run.trial.results.reading.text.clone(),
            agrees_with_paper: pf.agrees_with(&run.trial.results.detection_order),
            images: files,
        });
    }
    Ok(figs)
}

/// Fig 11 of `variant`: the repeating scene's trials overlaid.
fn fig11(
    runs: &Runs,
    variant: Variant,
    out: &Path,
    images: &mut Vec<String>,
) -> Result<Repeatability, ReproduceError> {
    let (_, title_tag) = figure_tag(variant);
    let repeat_runs = runs.of(runs::REPEATABILITY_SCENE, variant);
    let trials: Vec<&crate::run::TrialResult> = repeat_runs.iter().map(|r| &r.trial).collect();
    let scene = &runs.scenes[runs::REPEATABILITY_SCENE];
    let segment = hit_segments(scene).first().copied().unwrap_or(2);
    let (fig, repeatability) = figures::repeatability_figure(
        &format!(
            "Fig. 11 — {}: μ{} of {} trials{title_tag}",
            runs::REPEATABILITY_SCENE,
            sub(segment),
            trials.len()
        ),
        &trials,
        segment,
        scene.duration_s,
    );
    let stem = fig11_stem(variant);
    plot::write_time_figure(&fig, out, &stem)?;
    images.push(format!("{stem}.png"));
    images.push(format!("{stem}.svg"));
    Ok(repeatability)
}

/// Fig 4: the axode scene with the ideal sensor and with its own.
fn fig4(
    runs: &Runs,
    out: &Path,
    images: &mut Vec<String>,
) -> Result<Vec<AxodeStats>, ReproduceError> {
    let scene = &runs.scenes[runs::AXODE_SCENE];
    let ideal = runs
        .of(runs::AXODE_SCENE, Variant::IdealSensor)
        .into_iter()
        .next()
        .expect("planned");
    let noisy = runs.first(runs::AXODE_SCENE).expect("planned");
    let noisy_label = sensor_label(scene);
    let (fig, stats) = figures::axode_figure(
        &format!(
            "Fig. 4 — {}: axodes of segment {AXODE_SEGMENT} in {{B{}}}, free motion",
            runs::AXODE_SCENE,
            sub(AXODE_SEGMENT)
        ),
        scene,
        AXODE_SEGMENT,
        ideal,
        noisy,
        &noisy_label,
    );
    plot::write_axode_figure(&fig, out, "fig04-noisy-axode")?;
    images.push("fig04-noisy-axode.png".into());
    images.push("fig04-noisy-axode.svg".into());
    Ok(stats)
}

/// The scene's tracker as the figure's legend and the report name it.
fn sensor_label(s: &Scenario) -> String {
    render::sensor_label(&view::sensor(s))
}

/// Each run's results document under `runs/`.
fn write_runs(runs: &Runs, out: &Path) -> Result<(), ReproduceError> {
    for r in &runs.runs {
        let variant = r.variant.suffix();
        let path = out
            .join("runs")
            .join(format!("{}{variant}-trial{}.json", r.scene, r.trial.trial));
        let text = serde_json::to_string_pretty(&r.trial).expect("plain data") + "\n";
        write_file(&path, &text)?;
    }
    Ok(())
}

/// Writes a report file whole: a temporary file renamed into place, so that a crash or a full
/// disk never leaves a file that looks complete.
fn write_file(path: &Path, text: &str) -> Result<(), ReproduceError> {
    crate::results::write_atomic(path, text.as_bytes()).map_err(|e| ReproduceError::Io {
        path: path.display().to_string(),
        source: e.into_io(),
    })
}

fn hit_segments(s: &Scenario) -> Vec<usize> {
    s.obstacles
        .iter()
        .filter_map(|o| match o {
            ObstacleSpec::Hit { segment, .. } => Some(*segment),
            ObstacleSpec::Explicit(_) => None,
        })
        .collect()
}

/// Segment k's disks N_k, from the recorded trace of the first run that has one.
fn disks_of_segment(runs: &Runs, k: usize) -> Option<usize> {
    runs.runs
        .iter()
        .find_map(|r| r.trace.as_ref()?.snapshots.first())
        .and_then(|s| s.disks.get(k.checked_sub(1)?))
        .map(|d| d.len().saturating_sub(1))
}

/// Scenes with obstacles, grouped when their physics and obstacles are the same (then their
/// trial 0 is the same motion): (first scene, the others).
fn contact_scene_groups(runs: &Runs) -> Vec<(String, Vec<String>)> {
    let mut order: Vec<String> = runs::SMD_FIGURE_SCENES
        .iter()
        .map(|s| s.to_string())
        .collect();
    order.push(runs::REPEATABILITY_SCENE.into());
    order.extend(runs.localize_scenes.iter().cloned());
    let mut groups: Vec<(String, String, Vec<String>)> = Vec::new();
    for name in order {
        let s = &runs.scenes[&name];
        if s.obstacles.is_empty() {
            continue;
        }
        let key = serde_json::to_string(&(
            &s.robot_file,
            &s.trajectory,
            &s.physics,
            s.duration_s,
            &s.obstacles,
            &s.reaction,
        ))
        .expect("plain data");
        // With a reaction the motion depends on the detections, hence on the seed.
        let key = if s.reaction == Reaction::None {
            key
        } else {
            format!("{key}{name}")
        };
        match groups.iter_mut().find(|g| g.1 == key) {
            Some(g) => g.2.push(name),
            None => groups.push((name, key, Vec::new())),
        }
    }
    groups.into_iter().map(|(n, _, o)| (n, o)).collect()
}
