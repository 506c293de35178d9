//! The report: runs everything, draws the figures, and writes `report.md` with the paper's
//! numbers beside ours, `summary.json` (the same numbers for machines), and each run's results
//! document under `runs/`. Nothing in the report depends on the machine, the number of cores
//! or the output directory: the same scenes give the same bytes.

use super::a3a4::{self, A3A4Row, A4Verdict, Instant};
use super::figures::{self, sub, AxodeStats, Repeatability, SegmentInstants};
use super::paper::{self, PaperFigure};
use super::plot;
use super::runs::{self, Runs, Variant};
use super::tables::{self, OurTable, TableSummary};
use super::ReproduceError;
use crate::scenario::{ObstacleSpec, Reaction, Scenario};
use crate::sim::SimConfig;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to run and where to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Options {
    /// Directory for report.md, the figures, summary.json and runs/ (created).
    pub out_dir: PathBuf,
    /// Where the scenes are (the embedded catalogue, or a directory).
    pub scenes: crate::scenario::Catalogue,
    /// Trials of the repeating scenes (Fig 11, Tables III–V); default: each scene's own.
    pub trials: Option<usize>,
    /// Show a progress bar on stderr.
    pub progress: bool,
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
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> ReproduceError + '_ {
    move |source| ReproduceError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn f1(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.1}"))
}

fn f2(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.2}"))
}

fn f3(v: Option<f64>) -> String {
    v.map_or("–".into(), |v| format!("{v:.3}"))
}

fn list(v: &[usize]) -> String {
    if v.is_empty() {
        return "none".into();
    }
    v.iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(" → ")
}

/// The segment Fig 4 draws: segment 1 turns its bending plane (δ 0 → 45°) while it bends, so
/// its axode is a surface rather than a sheet of parallel axes.
const AXODE_SEGMENT: usize = 1;

/// Runs the scenes, writes the report into `options.out_dir`, and returns its numbers.
pub fn reproduce(options: &Options) -> Result<Summary, ReproduceError> {
    let out = &options.out_dir;
    std::fs::create_dir_all(out.join("runs")).map_err(io(out))?;
    let runs = runs::run_all(&options.scenes, options.trials, options.progress)?;
    let mut images = Vec::new();
    let mut md = String::new();
    let mut later = String::new(); // the "differences" section, gathered as we go

    // ---- the figures
    let mut figs = Vec::new();
    for (pf, name) in paper::SMD_FIGURES.iter().zip(runs::SMD_FIGURE_SCENES) {
        let run = runs.first(name).expect("planned");
        let s = &runs.scenes[name];
        let stem = format!(
            "fig{:02}-{name}",
            pf.figure
                .trim_start_matches("Fig. ")
                .parse::<u32>()
                .unwrap_or(0)
        );
        let fig = figures::smd_figure(
            &format!(
                "{} — {name}: μ₁, μ₂, μ₃ (trial 0, seed {})",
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
    let repeat_runs = runs.of(runs::REPEATABILITY_SCENE, Variant::AsScene);
    let repeat_trials: Vec<&crate::run::TrialResult> =
        repeat_runs.iter().map(|r| &r.trial).collect();
    let repeat_scene = &runs.scenes[runs::REPEATABILITY_SCENE];
    let repeat_segment = hit_segments(repeat_scene).first().copied().unwrap_or(2);
    let (fig11, repeatability) = figures::repeatability_figure(
        &format!(
            "Fig. 11 — {}: μ{} of {} trials",
            runs::REPEATABILITY_SCENE,
            sub(repeat_segment),
            repeat_trials.len()
        ),
        &repeat_trials,
        repeat_segment,
        repeat_scene.duration_s,
    );
    plot::write_time_figure(&fig11, out, "fig11-repeatability-seg2")?;
    images.push("fig11-repeatability-seg2.png".into());
    images.push("fig11-repeatability-seg2.svg".into());

    let axode_scene = &runs.scenes[runs::AXODE_SCENE];
    let ideal = runs
        .of(runs::AXODE_SCENE, Variant::IdealSensor)
        .into_iter()
        .next()
        .expect("planned");
    let noisy = runs.first(runs::AXODE_SCENE).expect("planned");
    let noisy_label = sensor_text(axode_scene);
    let (fig4, axode_stats) = figures::axode_figure(
        &format!(
            "Fig. 4 — {}: axodes of segment {AXODE_SEGMENT} in {{B{}}}, free motion",
            runs::AXODE_SCENE,
            sub(AXODE_SEGMENT)
        ),
        axode_scene,
        AXODE_SEGMENT,
        ideal,
        noisy,
        &noisy_label,
    );
    plot::write_axode_figure(&fig4, out, "fig04-noisy-axode")?;
    images.push("fig04-noisy-axode.png".into());
    images.push("fig04-noisy-axode.svg".into());

    // ---- tables and A3/A4
    let ours = tables::our_tables(&runs);
    let contact_scenes = contact_scene_groups(&runs);
    let a3a4_rows = a3a4::measure_all(
        &runs,
        &contact_scenes
            .iter()
            .map(|(n, _)| n.clone())
            .collect::<Vec<_>>(),
    );

    // ---- the Markdown
    header(&mut md, &runs, options);
    at_a_glance(&mut md, &figs, &repeatability, &ours, &a3a4_rows);
    fig4_section(&mut md, axode_scene, &axode_stats, &noisy_label);
    for (f, pf) in figs.iter().zip(paper::SMD_FIGURES.iter()) {
        smd_section(&mut md, &mut later, f, pf, &runs, &a3a4_rows);
    }
    order_section(&mut md, &figs, &repeatability, &runs);
    fig11_section(&mut md, &mut later, &repeatability, &runs);
    let mut comparisons = Vec::new();
    for pt in paper::TABLES.iter() {
        let mine = ours.iter().find(|t| t.segment == pt.segment);
        table_section(&mut md, &mut later, pt, mine, &a3a4_rows, &runs);
        comparisons.push(TableComparison {
            table: pt.number.to_string(),
            segment: pt.segment,
            ours: mine.map(|t| t.summary.clone()),
            paper: tables::paper_summary(pt),
        });
    }
    a3a4_section(&mut md, &a3a4_rows, &contact_scenes, &ours);
    md.push_str("## Differences from the paper, and why\n\n");
    md.push_str(GENERAL_DIFFERENCES);
    md.push_str(&later);
    files_section(&mut md, &images, &runs);

    let report = out.join("report.md");
    std::fs::write(&report, &md).map_err(io(&report))?;
    for r in &runs.runs {
        let variant = match r.variant {
            Variant::AsScene => "",
            Variant::IdealSensor => "-ideal",
            Variant::Free => "-free",
        };
        let path = out
            .join("runs")
            .join(format!("{}{variant}-trial{}.json", r.scene, r.trial.trial));
        let text = serde_json::to_string_pretty(&r.trial).expect("plain data") + "\n";
        std::fs::write(&path, text).map_err(io(&path))?;
    }
    let summary = Summary {
        figures: figs,
        repeatability,
        axode: axode_stats,
        tables: comparisons,
        a3a4: a3a4_rows,
        images,
        trials: runs.trials.clone(),
        runs: runs.runs.len(),
    };
    let path = out.join("summary.json");
    let text = serde_json::to_string_pretty(&summary).expect("plain data") + "\n";
    std::fs::write(&path, text).map_err(io(&path))?;
    Ok(summary)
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

fn hits_text(s: &Scenario) -> String {
    let v: Vec<String> = s
        .obstacles
        .iter()
        .map(|o| match o {
            ObstacleSpec::Hit {
                segment,
                disk,
                at_s,
                ..
            } => format!("rod at segment {segment} disk {disk} at {at_s:.1} s"),
            ObstacleSpec::Explicit(o) => format!("obstacle {}", o.name),
        })
        .collect();
    if v.is_empty() {
        "no obstacle".into()
    } else {
        v.join(", ")
    }
}

fn sensor_text(s: &Scenario) -> String {
    let o = &s.sensors.overrides;
    let mut parts = vec![s.sensors.preset.clone()];
    if let Some(j) = o.jitter_position_m {
        parts.push(format!("{:.2} mm", j * 1e3));
    }
    if let Some(j) = o.jitter_rotation_rad {
        parts.push(format!("{:.2}°", j.to_degrees()));
    }
    if let Some(r) = o.rate_hz {
        parts.push(format!("{r:.0} Hz"));
    }
    parts.join(" ")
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

fn header(md: &mut String, runs: &Runs, options: &Options) {
    let any = runs.scenes.values().next().expect("scenes loaded");
    let mut steps: Vec<String> = runs
        .scenes
        .values()
        .map(|s| format!("{:.0} ms", s.physics.apply(SimConfig::default()).dt_s * 1e3))
        .collect();
    steps.sort();
    steps.dedup();
    let first = runs.runs.first().map(|r| &r.trial.results);
    let _ = writeln!(
        md,
        "# Bajo & Simaan (2012), Section VIII, reproduced by axode\n\n\
         Generated by `axode reproduce{}` from the scenes in `scenes/`; nothing here is typed in \
         by hand except the paper's numbers (transcribed in `src/reproduce/paper.rs`). The same \
         scenes give the same report on any machine and any number of cores. Read it beside \
         the seed (`shared/seeds/000_fb224161c8c64e6c.txt`, Section VIII, Figs 4 and 7–11, \
         Tables III–V). `docs/reproduce.md` defines every number; `docs/scenarios.md` and \
         `docs/physics.md` say what the simulator does and does not reproduce.\n",
        options
            .trials
            .map_or(String::new(), |n| format!(" --trials {n}"))
    );
    let _ = writeln!(
        md,
        "- Robot: `{}` (the paper's Table II; values it does not give are marked `# chosen:` \
         in the file). Trajectory: {}.",
        any.robot_file
            .file_name()
            .map_or(String::new(), |f| f.to_string_lossy().into_owned()),
        trajectory_text(runs)
    );
    let _ = writeln!(
        md,
        "- Simulation: Rapier multibody chain, physics step {}; virtual trackers per scene; \
         pipeline (trial 0 of the first scene): {}{}.",
        steps.join(", "),
        first.map_or("–".into(), |r| r.pipeline.estimator_name.clone()),
        first.map_or(String::new(), |r| format!(
            " (look-ahead {:.3} s), localization by the {} SMD",
            r.pipeline.estimator_delay_s,
            match r.pipeline.config.aggregate {
                crate::localize::Aggregate::Mean => "mean",
                crate::localize::Aggregate::Median => "median",
            }
        ))
    );
    let mut scenes: Vec<String> = Vec::new();
    for (name, s) in &runs.scenes {
        let n = runs.of(name, Variant::AsScene).len();
        scenes.push(format!(
            "`{name}` ({}; {}; {n} trial(s) from seed {})",
            hits_text(s),
            sensor_text(s),
            s.seed
        ));
    }
    let _ = writeln!(md, "- Scenes: {}.", scenes.join("; "));
    let _ = writeln!(
        md,
        "- Runs: {} in all ({} free-motion counterfactual(s) for A3/A4, the ideal-sensor twin \
         of `{}`). Trial i of a scene with seed s uses seed s + i.\n",
        runs.runs.len(),
        runs.runs
            .iter()
            .filter(|r| r.variant == Variant::Free)
            .count(),
        runs::AXODE_SCENE
    );
    md.push_str(
        "**Clocks.** The paper's instants (≈14–15 s) are on its experiment's clock, whose origin \
         and motion start it does not print; ours are scenario time (the motion runs 1–6 s). \
         Only orders and differences of instants compare. All instants in the figures are the \
         instants the estimates describe; `detected_at_s` (when a tracker-driven system would \
         have known) and the latency (that instant plus the tracker's latency, minus the first \
         true contact) are given beside them.\n\n",
    );
}

/// The scenes' trajectory, as the paper writes ψ (degrees), or how the scenes differ.
fn trajectory_text(runs: &Runs) -> String {
    let flat = |v: &[crate::sample::Psi]| -> Vec<f64> {
        v.iter()
            .flat_map(|p| [p.theta_l.to_degrees(), p.delta.to_degrees()])
            .collect()
    };
    let deg = |v: &[crate::sample::Psi]| {
        flat(v)
            .iter()
            .map(|x| format!("{x:.0}°"))
            .collect::<Vec<_>>()
            .join(" ")
    };
    let same = |a: &[f64], b: &[f64]| {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-6)
    };
    let texts: Vec<String> = runs
        .scenes
        .values()
        .map(|s| match &s.trajectory {
            crate::scenario::Trajectory::Quintic(crate::synth::QuinticTrajectory {
                psi_start,
                psi_end,
                t_start_s,
                duration_s,
            }) => format!(
                "a quintic ψ = [{}] → [{}] in {duration_s:.1} s from t = {t_start_s:.1} s of the \
                 scenario clock{}",
                deg(psi_start),
                deg(psi_end),
                if same(&flat(psi_start), &paper::PSI_START_DEG)
                    && same(&flat(psi_end), &paper::PSI_END_DEG)
                    && (duration_s - paper::TRAJECTORY_DURATION_S).abs() < 1e-9
                {
                    " (the paper's ψ_s → ψ_f)"
                } else {
                    " (not the paper's ψ_s → ψ_f in 5 s)"
                }
            ),
            crate::scenario::Trajectory::Waypoints { points } => {
                format!("waypoints ({} of them)", points.len())
            }
        })
        .collect();
    let mut unique = texts.clone();
    unique.sort();
    unique.dedup();
    if unique.len() == 1 {
        unique.remove(0)
    } else {
        format!("per scene: {}", unique.join("; "))
    }
}

fn at_a_glance(
    md: &mut String,
    figs: &[FigureSummary],
    rep: &Repeatability,
    ours: &[OurTable],
    a3a4_rows: &[A3A4Row],
) {
    md.push_str("## At a glance\n\n| item | the paper | axode | agrees |\n|---|---|---|---|\n");
    for (f, pf) in figs.iter().zip(paper::SMD_FIGURES.iter()) {
        let paper_order: Vec<usize> = pf.detections.iter().map(|d| d.0).collect();
        let ours_text: Vec<String> = f
            .detection_order
            .iter()
            .map(|&k| {
                let s = &f.segments[k - 1];
                format!(
                    "{k} at {} s{}",
                    f2(s.detected_available_s),
                    s.latency_s
                        .map_or(String::new(), |l| format!(" (latency {l:.2} s)"))
                )
            })
            .collect();
        let _ = writeln!(
            md,
            "| {} `{}` | detects {}{} | detects {} | {} |",
            f.figure,
            f.scenario,
            list(&paper_order),
            if pf.may_also_detect.is_empty() {
                String::new()
            } else {
                format!(
                    " (then possibly {})",
                    list(pf.may_also_detect).replace(" → ", ", ")
                )
            },
            if ours_text.is_empty() {
                "nothing".to_string()
            } else {
                ours_text.join(" → ")
            },
            if f.agrees_with_paper { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(
        md,
        "| Fig. 11 `{}` | spread of detection instants {:.2} s over {} trials | {} over {} trials ({} detected) | {} |",
        runs::REPEATABILITY_SCENE,
        paper::FIG_11_SPREAD_S,
        paper::FIG_11_TRIALS,
        rep.spread_s.map_or("no spread".into(), |s| format!("{s:.3} s")),
        rep.trials,
        rep.detected_at_s.len(),
        match rep.spread_s {
            Some(s) if s <= paper::FIG_11_SPREAD_S => "yes (within)".to_string(),
            Some(s) => format!("**no** ({:.1}×)", s / paper::FIG_11_SPREAD_S),
            None => "**no**".into(),
        }
    );
    for pt in paper::TABLES.iter() {
        let ps = tables::paper_summary(pt);
        let mine = ours.iter().find(|t| t.segment == pt.segment);
        let _ = writeln!(
            md,
            "| Table {} (segment {}) | {} | {} | {} |",
            pt.number,
            pt.segment,
            short_summary(&ps),
            mine.map_or("no localize scene".into(), |t| short_summary(&t.summary)),
            match mine {
                Some(t)
                    if t.summary.detected == t.summary.rows
                        && t.summary.within_one == t.summary.rows =>
                    "yes (all within ±1)".to_string(),
                Some(_) => "**no**".to_string(),
                None => "–".to_string(),
            }
        );
    }
    let paper_mean = mean_pct(paper::TABLES.iter().map(tables::paper_summary));
    let our_mean = mean_pct(ours.iter().map(|t| t.summary.clone()));
    let _ = writeln!(
        md,
        "| Abstract: localization error < {:.0} % of L | mean {} % of L over Tables III–V | mean {} % of L over the detected rows | {} |",
        100.0 * paper::HEADLINE_ERROR_FRACTION_OF_L,
        f1(paper_mean),
        f1(our_mean),
        match our_mean {
            Some(m) if m < 100.0 * paper::HEADLINE_ERROR_FRACTION_OF_L => "yes",
            Some(_) => "**no**",
            None => "–",
        }
    );
    let judged: Vec<&A3A4Row> = a3a4_rows
        .iter()
        .filter(|r| r.instant == Instant::AtDetection && r.a4() != A4Verdict::NotJudged)
        .collect();
    let holds = judged.iter().filter(|r| r.a4() == A4Verdict::Holds).count();
    let _ = writeln!(
        md,
        "| A4 (constrained part frozen after contact) | assumed; violated at the compliant segment 3 (Table V) | holds in {holds} of {} contacts at detection (thresholds below) | {} |",
        judged.len(),
        if holds == judged.len() && !judged.is_empty() { "yes" } else { "**no**" }
    );
    md.push('\n');
}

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

fn short_summary(s: &TableSummary) -> String {
    format!(
        "{}/{} detected, {} exact, {} within ±1, mean abs. error {} disks ({} % of L)",
        s.detected,
        s.rows,
        s.exact,
        s.within_one,
        f2(s.mean_abs_error_disks),
        f1(s.mean_abs_error_pct_of_l)
    )
}

fn fig4_section(md: &mut String, s: &Scenario, stats: &[AxodeStats], noisy_label: &str) {
    let _ = writeln!(
        md,
        "## Fig. 4 — the axode with a perfect and a noisy sensor (`{}`)\n\n\
         ![Fig. 4](fig04-noisy-axode.png)\n\n([SVG](fig04-noisy-axode.svg))\n\n\
         **Paper:** {}\n\n\
         **axode:** the same free motion (`{}`: {}) run twice, once with the `ideal` tracker \
         preset and once with the scene's ({noisy_label}). Segment {AXODE_SEGMENT}'s expected \
         ISAs (the model's, from the commanded ψ̇) and sensed ISAs (from the tracker through the \
         twist estimator) in {{B{}}}, each drawn as a {:.0} mm piece of its axis centred on its \
         point nearest the origin of {{B{}}}, every second estimate; light lines where \
         ‖ω‖ ≤ ζ; the segment's backbone (disk centres) at the start, middle and end of the \
         motion in black; an orthographic view from 40° off the normal of the mid-motion bending plane, 25° \
         above it.\n",
        runs::AXODE_SCENE,
        paper::FIG_4_ACCOUNT,
        runs::AXODE_SCENE,
        s.description,
        sub(AXODE_SEGMENT),
        0.8 * 50.0,
        sub(AXODE_SEGMENT),
    );
    md.push_str("| sensor | median μ with ‖ω‖ > ζ [mm] | median μ with ‖ω‖ ≤ ζ [mm] | sensed ISAs outside the view |\n|---|---|---|---|\n");
    for st in stats {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} of {} |",
            st.sensor,
            f1(st.median_mu_gate_open_mm),
            f1(st.median_mu_gate_closed_mm),
            st.sensed_outside_view,
            st.sensed_isas
        );
    }
    let (a, b) = (stats.first(), stats.get(1));
    if let (Some(a), Some(b)) = (a, b) {
        let _ = writeln!(
            md,
            "\n**Difference:** the paper shows Fig. 4 as a picture only; here the loss of \
             meaning is measured: with the noisy sensor the median μ{} while detection is \
             enabled is {} mm against {} mm with the ideal one, and {} mm against {} mm while \
             ‖ω‖ ≤ ζ — which is why Algorithm 1 gates on ζ. The ideal sensor's residual is the \
             simulated robot's own departure from constant curvature and the twist estimator's \
             smoothing, not noise.\n",
            sub(AXODE_SEGMENT),
            f1(b.median_mu_gate_open_mm),
            f1(a.median_mu_gate_open_mm),
            f1(b.median_mu_gate_closed_mm),
            f1(a.median_mu_gate_closed_mm),
        );
    }
}

fn instants_table(md: &mut String, f: &FigureSummary) {
    md.push_str("| segment | ε_k [mm] | detection enabled / disabled [s] | first true contact [s] (disk) | μ_k > ε_k first [s] | window start [s] | detected [s] (known at) | latency [s] | localized (touched) | max gated μ_k [mm] |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for s in &f.segments {
        let times = |v: &[f64]| {
            if v.is_empty() {
                "–".to_string()
            } else {
                v.iter()
                    .map(|t| format!("{t:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }
        };
        let _ = writeln!(
            md,
            "| {} | {:.0} | {} / {} | {} | {} | {} | {} ({}) | {} | {} | {} |",
            s.segment,
            s.epsilon_mm,
            times(&s.gate_on_s),
            times(&s.gate_off_s),
            match (s.first_contact_s, s.contact_disk) {
                (Some(t), Some(d)) => format!("{t:.2} ({d})"),
                _ => "–".into(),
            },
            f2(s.first_over_s),
            f2(s.window_start_s),
            f2(s.detected_s),
            f3(s.detected_available_s),
            f2(s.latency_s),
            match (s.localized_disk, s.contact_disk) {
                (Some(l), Some(d)) => format!("d{l} ({d})"),
                (Some(l), None) => format!("d{l} (not touched)"),
                _ => "–".into(),
            },
            f1(s.max_gated_mu_mm)
        );
    }
}

fn a3a4_at<'a>(
    rows: &'a [A3A4Row],
    scene: &str,
    k: usize,
    instant: Instant,
) -> Option<&'a A3A4Row> {
    rows.iter()
        .find(|r| r.scene == scene && r.segment == k && r.instant == instant)
}

fn smd_section(
    md: &mut String,
    later: &mut String,
    f: &FigureSummary,
    pf: &PaperFigure,
    runs: &Runs,
    rows: &[A3A4Row],
) {
    let s = &runs.scenes[&f.scenario];
    let _ = writeln!(
        md,
        "## {} — `{}`\n\n{}\n\n![{}]({})\n\n([SVG]({}))\n",
        f.figure, f.scenario, s.description, f.figure, f.images[0], f.images[1]
    );
    md.push_str(
        "Vertical lines: dashed grey, detection enabled/disabled (‖ω‖ of the commanded motion \
         crossing ζ = 0.1 rad/s); green, the segment's first true contact; orange, the start of \
         the detection window that detected (t_c); red, the detection (t_f). μ_k is grey where \
         detection is disabled; values above the panel are drawn at its top edge.\n\n",
    );
    instants_table(md, f);
    let _ = writeln!(
        md,
        "\n**Paper:** {}\n\n**axode:** detection order {}; the pipeline's reading: “{}”. \
         **Agrees with the paper:** {}.\n",
        pf.account,
        list(&f.detection_order),
        f.reading,
        if f.agrees_with_paper { "yes" } else { "no" }
    );
    // What differs, generated from the numbers.
    let mut notes = Vec::new();
    let paper_order: Vec<usize> = pf.detections.iter().map(|d| d.0).collect();
    let seg = |k: usize| f.segments.get(k - 1);
    for &k in &paper_order {
        if let Some(sg) = seg(k) {
            if sg.detected_s.is_none() {
                notes.push(format!(
                    "segment {k} does not detect: its μ{} {} ε{} = {:.0} mm for a whole detection window (peak {} mm with detection enabled){}",
                    sub(k),
                    if sg.max_gated_mu_mm.is_some_and(|m| m > sg.epsilon_mm) { "never stays over" } else { "stays below" },
                    sub(k),
                    sg.epsilon_mm,
                    f1(sg.max_gated_mu_mm),
                    match sg.contact_disk {
                        Some(d) => format!(
                            " (contact at disk {d} of {}: the nearer the base, the less the end disk's screw axis changes)",
                            runs_disks(runs, &f.scenario, k)
                        ),
                        None => no_contact_reason(runs, &f.scenario, k),
                    }
                ));
            }
        }
    }
    if let (Some(&first), Some(&paper_first)) = (f.detection_order.first(), paper_order.first()) {
        if first != paper_first {
            let t_first = seg(first).and_then(|s| s.detected_available_s);
            let t_paper = seg(paper_first).and_then(|s| s.detected_available_s);
            let lead = match (t_first, t_paper) {
                (Some(a), Some(b)) => format!(", {:.2} s before segment {paper_first}", b - a),
                _ => String::new(),
            };
            let touched = seg(first).is_some_and(|s| s.first_contact_s.is_some());
            let mut n = format!(
                "segment {first} detects first (at {} s{lead}){}",
                f3(t_first),
                if touched {
                    ""
                } else {
                    " without a contact of its own"
                }
            );
            if first < paper_first {
                if let Some(r) = a3a4_at(rows, &f.scenario, paper_first, Instant::AtDetection)
                    .or_else(|| a3a4_at(rows, &f.scenario, paper_first, Instant::EndOfMotion))
                {
                    let _ = write!(
                        n,
                        ": the contact on segment {paper_first} moves the proximal segments by up to {}° per gap against the free run by {:.2} s and puts segment {paper_first}'s base {} mm / {}° off its free pose (A3 table) — the simulated arm is laterally soft (docs/physics.md: ≈ 5 N/m at the tip; the backbones hold each segment's total bend, not an S-shape), so the proximal segment's screw axis departs from the model before the constrained one's does",
                        f2(r.proximal_segments_max_deg),
                        r.t1_s,
                        f2(r.base_off_free_mm),
                        f1(r.base_off_free_deg)
                    );
                }
            }
            notes.push(n);
        }
    }
    for &k in &f.detection_order {
        if !paper_order.contains(&k) && !pf.may_also_detect.contains(&k) {
            let sg = seg(k);
            let touched = sg.is_some_and(|s| s.first_contact_s.is_some());
            notes.push(format!(
                "segment {k} detects (at {} s), which the paper's figure does not show{}",
                f3(sg.and_then(|s| s.detected_available_s)),
                if touched {
                    ": the simulator saw it touch an obstacle".to_string()
                } else {
                    format!(
                        ": it was not touched; the pipeline reads it as {}",
                        if runs.first(&f.scenario).is_some_and(|r| r
                            .trial
                            .results
                            .reading
                            .affected
                            .iter()
                            .any(|a| a.segment == k))
                        {
                            "affected by a distal contact (A3)"
                        } else {
                            "a contact of its own (a false detection)"
                        }
                    )
                }
            ));
        }
    }
    for sg in &f.segments {
        if let (Some(l), Some(d)) = (sg.localized_disk, sg.contact_disk) {
            if l != d {
                let mut n = format!(
                    "segment {} is localized at d{l} for a contact at disk {d} ({:+} disk(s))",
                    sg.segment,
                    l as i64 - d as i64
                );
                if let Some(r) = a3a4_at(rows, &f.scenario, sg.segment, Instant::AtDetection) {
                    let _ = write!(
                        n,
                        ": between contact and detection its proximal gaps turned {}° on average ({} % as much as in the free run) and the touched disk moved {} mm / {}° in {{B{}}}, all of which the constrained model of eqs (1)–(5) takes as 0 (A4)",
                        f2(r.proximal_moved_mean_deg),
                        f1(r.proximal_fraction_of_free.map(|x| 100.0 * x)),
                        f2(Some(r.disk_moved_mm)),
                        f1(Some(r.disk_turned_deg)),
                        sub(sg.segment)
                    );
                }
                notes.push(n);
            }
        }
    }
    for sg in &f.segments {
        if let (Some(w), Some(c)) = (sg.window_start_s, sg.first_contact_s) {
            if w < c {
                notes.push(format!(
                    "segment {}'s detection window opened at {w:.2} s, {:.2} s before its first true contact: μ{} was already over ε{} from noise and stayed there as the contact took over",
                    sg.segment,
                    c - w,
                    sub(sg.segment),
                    sub(sg.segment)
                ));
            }
        }
    }
    if let Some(&(k, t_paper)) = pf.detections.first() {
        if let Some(t) = seg(k).and_then(|s| s.detected_available_s) {
            if pf.detections.len() >= 2 {
                let (k2, t2_paper) = pf.detections[1];
                if let Some(t2) = seg(k2).and_then(|s| s.detected_available_s) {
                    notes.push(format!(
                        "between the detections of segments {k} and {k2} the paper has {:.2} s, axode {:.2} s",
                        t2_paper - t_paper,
                        t2 - t
                    ));
                }
            }
        }
    }
    if notes.is_empty() {
        md.push_str("**Differences:** none in what the paper reports (orders and which segments detect; absolute instants are on different clocks).\n\n");
    } else {
        md.push_str("**Differences:**\n\n");
        for n in &notes {
            let _ = writeln!(md, "- {n}.");
        }
        md.push('\n');
        let _ = writeln!(
            later,
            "- **{}** (`{}`): {}.",
            f.figure,
            f.scenario,
            notes.join("; ")
        );
    }
}

fn join(v: &[usize]) -> String {
    v.iter()
        .map(|d| d.to_string())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Why a segment that the scene aims a rod at was never touched.
fn no_contact_reason(runs: &Runs, scene: &str, k: usize) -> String {
    let s = &runs.scenes[scene];
    let Some(run) = runs.first(scene) else {
        return String::new();
    };
    let planned = s.obstacles.iter().find_map(|o| match o {
        ObstacleSpec::Hit { segment, at_s, .. } if *segment == k => Some(*at_s),
        _ => None,
    });
    let mut frozen: Vec<(f64, usize)> = run
        .trial
        .results
        .segments
        .iter()
        .filter_map(|sg| sg.detected_at_s.map(|t| (t, sg.segment)))
        .collect();
    frozen.sort_by(|a, b| a.0.total_cmp(&b.0));
    match (s.reaction, planned, frozen.first()) {
        (Reaction::None, _, _) | (_, None, _) | (_, _, None) => {
            "; the simulator saw no contact on it".into()
        }
        (_, Some(at), Some(&(t, by))) if t < at => format!(
            "; it was never touched: the {} reaction froze segment {by} at {t:.2} s, before the \
             instant ({at:.1} s) for which the rod of segment {k} was placed, and the changed \
             motion misses the rod",
            match s.reaction {
                Reaction::StopSegment => "stop-segment",
                _ => "hold-all",
            }
        ),
        _ => "; the simulator saw no contact on it".into(),
    }
}

fn runs_disks(runs: &Runs, scene: &str, k: usize) -> usize {
    runs.first(scene)
        .and_then(|r| r.trace.as_ref())
        .and_then(|t| t.snapshots.first())
        .and_then(|s| s.disks.get(k - 1))
        .map_or(0, |d| d.len().saturating_sub(1))
}

fn order_section(md: &mut String, figs: &[FigureSummary], rep: &Repeatability, runs: &Runs) {
    md.push_str(
        "## Section VIII-B — what the detection order says\n\n\
         The paper tells a single contact at segment 2 (Fig. 8: segment 2 detects first, the \
         proximal segment 1 after it) from contacts at segments 1 and 2 (Fig. 10: segment 1 \
         first, then segment 2) by the order of the detections. axode's pipeline reads the \
         order the same way (`Results.reading`: a segment that detects after a more distal one \
         is read as affected by that contact, A3).\n\n\
         | scene | the paper | axode: order (detected at, s) | axode's reading | true contacts (s, disk) | agrees |\n|---|---|---|---|---|---|\n",
    );
    for (f, pf) in figs.iter().zip(paper::SMD_FIGURES.iter()) {
        if f.scenario != "single-seg2" && f.scenario != "multi-seg1-seg2" {
            continue;
        }
        let paper_text = pf
            .detections
            .iter()
            .map(|(k, t)| format!("segment {k} at ≈ {t:.1} s"))
            .collect::<Vec<_>>()
            .join(", then ");
        let paper_text = if f.scenario == "single-seg2" {
            format!("{paper_text}; μ₁ over ε₁ at ≈ 14.8 s, so segment 1 after: one contact, at segment 2")
        } else {
            format!("{paper_text}: contacts at segments 1 and 2")
        };
        let ours = f
            .detection_order
            .iter()
            .map(|&k| format!("{k} ({})", f3(f.segments[k - 1].detected_available_s)))
            .collect::<Vec<_>>()
            .join(" → ");
        let truth = f
            .segments
            .iter()
            .filter_map(|s| {
                Some(format!(
                    "segment {} at {:.2} ({})",
                    s.segment, s.first_contact_s?, s.contact_disk?
                ))
            })
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            md,
            "| `{}` | {paper_text} | {} | {} | {} | {} |",
            f.scenario,
            if ours.is_empty() { "none".into() } else { ours },
            f.reading,
            if truth.is_empty() {
                "none".into()
            } else {
                truth
            },
            if f.agrees_with_paper { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(
        md,
        "\nOver the {} trials of `{}` (the same contact as `single-seg2`), segment {} was \
         preceded by another segment's detection in {} of the {} trials that detected it.\n",
        rep.trials,
        runs::REPEATABILITY_SCENE,
        rep.segment,
        rep.other_first,
        rep.detected_at_s.len()
    );
    let _ = runs;
}

fn fig11_section(md: &mut String, later: &mut String, rep: &Repeatability, runs: &Runs) {
    let s = &runs.scenes[runs::REPEATABILITY_SCENE];
    let _ = writeln!(
        md,
        "## Fig. 11 — repeatability (`{}`)\n\n{}\n\n![Fig. 11](fig11-repeatability-seg2.png)\n\n([SVG](fig11-repeatability-seg2.svg))\n",
        runs::REPEATABILITY_SCENE,
        s.description
    );
    let contacts: Vec<f64> = runs
        .of(runs::REPEATABILITY_SCENE, Variant::AsScene)
        .iter()
        .filter_map(|r| {
            r.trial
                .ground_truth
                .iter()
                .find(|g| g.segment == rep.segment)
                .map(|g| g.first_contact_s)
        })
        .collect();
    let range = |v: &[f64]| {
        if v.is_empty() {
            "–".to_string()
        } else {
            format!(
                "{:.3}–{:.3} s",
                v.iter().cloned().fold(f64::MAX, f64::min),
                v.iter().cloned().fold(f64::MIN, f64::max)
            )
        }
    };
    let mut lat = rep.latency_s.clone();
    lat.sort_by(f64::total_cmp);
    let _ = writeln!(
        md,
        "**Paper:** {}\n\n**axode:** {} trials; segment {} detected in {}; detection instants \
         (`detected_at_s`) {}: spread {} (paper {:.2} s); latency {} (median {}); the first \
         true contact in every trial: {}.\n",
        paper::FIG_11.account,
        rep.trials,
        rep.segment,
        rep.detected_at_s.len(),
        range(&rep.detected_at_s),
        rep.spread_s.map_or("–".into(), |s| format!("{s:.3} s")),
        paper::FIG_11_SPREAD_S,
        range(&lat),
        f2(lat.get(lat.len() / 2).copied()),
        range(&contacts),
    );
    let text = format!(
        "the trials differ only in the trackers' noise: the simulated physics is deterministic and \
         the same in every trial (first contact {}), whereas the paper's ten impacts were physical \
         repeats. The spread here ({}) is the noise's effect on when the window completes alone{}",
        range(&contacts),
        rep.spread_s.map_or("–".into(), |s| format!("{s:.3} s")),
        match rep.spread_s {
            Some(s) if s > paper::FIG_11_SPREAD_S => format!(
                "; it exceeds the paper's {:.2} s because noise resets the window while μ hovers near ε (it rises slowly when the blocked disk pivots on the rod, A4 table)",
                paper::FIG_11_SPREAD_S
            ),
            _ => String::new(),
        }
    );
    let _ = writeln!(md, "**Difference:** {text}.\n");
    let _ = writeln!(later, "- **Fig. 11**: {text}.");
}

fn table_section(
    md: &mut String,
    later: &mut String,
    pt: &paper::PaperTable,
    mine: Option<&OurTable>,
    rows: &[A3A4Row],
    runs: &Runs,
) {
    let _ = writeln!(
        md,
        "## Table {} — contact estimation along segment {}\n",
        pt.number, pt.segment
    );
    match mine {
        Some(t) => {
            let scenes: Vec<&str> = {
                let mut v: Vec<&str> = t.rows.iter().map(|r| r.scene.as_str()).collect();
                v.dedup();
                v
            };
            let _ = writeln!(
                md,
                "**axode** (scene(s) {}; mean SMD of each candidate d_0 … d_{} over the detection \
                 window, mm; the row minimum — Algorithm 2's answer — in bold brackets):\n",
                scenes
                    .iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", "),
                t.disks
            );
            md.push_str(&tables::our_markdown(t));
            let _ = writeln!(md, "\naxode: {}.\n", tables::summary_line(&t.summary));
        }
        None => {
            let _ = writeln!(
                md,
                "**axode:** no scene `{}{}*` constrains segment {}.\n",
                runs::LOCALIZE_PREFIX,
                pt.segment,
                pt.segment
            );
        }
    }
    let _ = writeln!(
        md,
        "**The paper, as printed** (Table {}; mm; d_0 … d_7 for every segment as printed{}; every tied minimum in bold):\n",
        pt.number,
        if pt.disks != 7 {
            format!(", although Table II gives segment {} {} disks", pt.segment, pt.disks)
        } else {
            String::new()
        }
    );
    md.push_str(&tables::paper_markdown(pt));
    let ps = tables::paper_summary(pt);
    let _ = writeln!(md, "\npaper: {}.\n", tables::summary_line(&ps));
    // Differences, generated.
    let mut notes = Vec::new();
    if let Some(t) = mine {
        let paper_disks: Vec<usize> = {
            let mut v: Vec<usize> = pt.rows.iter().map(|r| r.disk).collect();
            v.dedup();
            v
        };
        let our_disks: Vec<usize> = {
            let mut v: Vec<usize> = t.rows.iter().filter_map(|r| r.truth()).collect();
            v.sort();
            v.dedup();
            v
        };
        if paper_disks != our_disks {
            notes.push(format!(
                "the paper constrained disk(s) {}, the scenes here disk(s) {}",
                join(&paper_disks),
                join(&our_disks)
            ));
        }
        let undetected = t.rows.iter().filter(|r| !r.detected).count();
        if undetected > 0 {
            let peak = t
                .rows
                .iter()
                .filter(|r| !r.detected)
                .filter_map(|r| r.max_gated_mu_mm)
                .fold(f64::MIN, f64::max);
            notes.push(format!(
                "{undetected} of {} trials did not detect: μ{} {} ε{} = {:.0} mm (peak {peak:.1} mm with detection enabled), so Algorithm 2 never ran there; the paper's rows are all detections",
                t.rows.len(),
                sub(pt.segment),
                if peak > t.rows[0].epsilon_mm { "rose above but never stayed over" } else { "stayed below" },
                sub(pt.segment),
                t.rows[0].epsilon_mm
            ));
        }
        let s = &t.summary;
        if s.detected > 0 && s.within_one < s.detected {
            let mut scene_a4 = Vec::new();
            let mut seen = Vec::new();
            for r in &t.rows {
                if seen.contains(&r.scene) {
                    continue;
                }
                seen.push(r.scene.clone());
                if let Some(a) = a3a4_at(rows, &r.scene, pt.segment, Instant::AtDetection)
                    .or_else(|| a3a4_at(rows, &r.scene, pt.segment, Instant::EndOfMotion))
                {
                    scene_a4.push(format!(
                        "`{}`: by {:.2} s its proximal gaps moved {} % as much as in the free run (A4: 0 %), its distal gaps bent {}° more than free (A4 expects {}°), the touched disk moved {} mm / {}° in {{B{}}} (A4: 0)",
                        r.scene,
                        a.t1_s,
                        f1(a.proximal_fraction_of_free.map(|x| 100.0 * x)),
                        f2(a.distal_extra_mean_deg),
                        f2(a.distal_a4_expected_deg),
                        f2(Some(a.disk_moved_mm)),
                        f1(Some(a.disk_turned_deg)),
                        sub(pt.segment),
                    ));
                }
            }
            let localized: Vec<String> = t
                .rows
                .iter()
                .filter_map(|r| r.localized_disk)
                .map(|d| format!("d{d}"))
                .collect();
            notes.push(format!(
                "{} of {} detected rows are more than one disk off (localized at {}): the simulated segment does not behave as A4's constrained model — {}",
                s.detected - s.within_one,
                s.detected,
                localized.join(", "),
                if scene_a4.is_empty() { "no A3/A4 measure".into() } else { scene_a4.join("; ") }
            ));
            let before: usize = t
                .rows
                .iter()
                .filter(|r| !r.detected_before.is_empty())
                .count();
            if before > 0 {
                notes.push(format!(
                    "in {before} row(s) a proximal segment detected before segment {} (A3: the lateral load bends it)",
                    pt.segment
                ));
            }
        }
        let same_rows = t
            .rows
            .windows(2)
            .filter(|w| w[0].scene == w[1].scene)
            .count();
        if same_rows > 0 {
            notes.push(
                "the trials of one scene differ only in tracker noise (the simulated contact is the same in each); the paper's five trials were physical repeats with the contact anywhere on the disk's 3.5 mm height".to_string(),
            );
        }
    }
    if notes.is_empty() {
        md.push_str("**Differences:** none beyond the numbers above.\n\n");
    } else {
        md.push_str("**Differences:**\n\n");
        for n in &notes {
            let _ = writeln!(md, "- {n}.");
        }
        md.push('\n');
        let _ = writeln!(later, "- **Table {}**: {}.", pt.number, notes.join("; "));
    }
    let _ = runs;
}

fn a3a4_section(
    md: &mut String,
    rows: &[A3A4Row],
    groups: &[(String, Vec<String>)],
    ours: &[OurTable],
) {
    let _ = writeln!(
        md,
        "## Assumptions A3 and A4, measured\n\n\
         **A3** (paper): “a distally constrained segment will affect the motion of all proceeding \
         segments, while a proximal constrained segment will not affect the motion of subsequent \
         distal segment.” **A4**: “after collision with a stationary obstacle, the constrained \
         portion of a segment maintains a fixed circular shape, and the remainder of the segment \
         continues to bend in the same fashion as a shorter segment.” Section VI adds that A4 \
         holds for several segments only “if the stiffness of two subsequent segments is \
         comparable”, and blames Table V on its violation at the compliant segment 3.\n\n\
         Measured from the simulator's true disk poses: trial 0 of each contact scene against \
         its free-motion counterfactual (the same scene without obstacles or reaction) at the \
         same instants. Segment k is touched first at disk j; t₀ is the last physics step \
         before that contact, t₁ the segment's detection (the end of Algorithm 2's window) or \
         the end of the commanded motion. Precisely (docs/reproduce.md):\n\n\
         - *proximal gaps moved*: the rotation of each gap between the base and the touched \
           disk from t₀ to t₁ (A4: 0), mean / max, and as a fraction of the same gaps' motion \
           in the free run (0: frozen, 1: as if untouched);\n\
         - *distal extra bend*: each distal gap's bending angle minus the free run's at t₁, \
           mean; *A4 expects*: the proximal gaps' free increase of bend shared over the distal \
           gaps (the backbones hold the segment's total bend);\n\
         - *touched disk in {{B_k}}*: how far disk j moved and turned relative to the segment's \
           base disk from t₀ to t₁ (A4: 0), with the free run's motion beside it;\n\
         - *base off free*: the constrained segment's base disk (end disk of segment k − 1) \
           against its free pose at t₁; *proximal / distal segments*: the largest gap rotation \
           against the free run at t₁ over the untouched segments before / after k.\n\n\
         Thresholds: A4 *holds* when the proximal gaps moved ≤ {:.0} % as much as in the free run, \
         *fails* at ≥ {:.0} %, *partly* between; not judged when those gaps' free motion is \
         under {:.1}° in all. A3: proximal segments count as *moved* above {:.1}° in a gap, \
         distal segments as *unaffected* below {:.1}°. (One gap bends (90° − θ_L)/N: 2.6° at \
         the start of the quintic, 6.4° at its end on segments 1–2, so 0.5° is a tenth of a \
         gap's bend.)\n",
        100.0 * a3a4::A4_HOLDS_FRACTION,
        100.0 * a3a4::A4_FAILS_FRACTION,
        a3a4::MIN_FREE_MOTION_DEG,
        a3a4::A3_MOVED_DEG,
        a3a4::A3_UNAFFECTED_DEG
    );
    let dup: Vec<String> = groups
        .iter()
        .filter(|g| !g.1.is_empty())
        .map(|g| {
            format!(
                "`{}` stands for {}",
                g.0,
                g.1.iter()
                    .map(|s| format!("`{s}`"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    if !dup.is_empty() {
        let _ = writeln!(
            md,
            "Scenes with the same robot, trajectory, physics and obstacles move the same: {}.\n",
            dup.join("; ")
        );
    }
    md.push_str("| scene | seg, disk | contact [s] | t₁ [s] | proximal gaps moved [°] mean / max | fraction of free | distal extra bend [°] (A4 expects) | touched disk in {B_k} [mm / °] (free) | base off free [mm / °] | proximal segs [°] | distal segs [°] | A4 |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in rows {
        let _ = writeln!(
            md,
            "| `{}` | {}, {} | {:.2} | {:.2} {}{} | {} / {} | {} | {} ({}) | {} / {} ({} / {}) | {} | {} | {} | {} |",
            r.scene,
            r.segment,
            r.disk,
            r.contact_s,
            r.t1_s,
            r.instant.label(),
            if r.clamped_by_reaction { ", clamped at the first reaction" } else { "" },
            f2(r.proximal_moved_mean_deg),
            f2(r.proximal_moved_max_deg),
            f2(r.proximal_fraction_of_free),
            f2(r.distal_extra_mean_deg),
            f2(r.distal_a4_expected_deg),
            f2(Some(r.disk_moved_mm)),
            f1(Some(r.disk_turned_deg)),
            f2(Some(r.disk_free_moved_mm)),
            f1(Some(r.disk_free_turned_deg)),
            match (r.base_off_free_mm, r.base_off_free_deg) {
                (Some(a), Some(b)) => format!("{a:.2} / {b:.1}"),
                _ => "–".into(),
            },
            f2(r.proximal_segments_max_deg),
            f3(r.distal_segments_max_deg),
            match r.a4() {
                A4Verdict::Holds => "holds",
                A4Verdict::Partly => "partly",
                A4Verdict::Fails => "**fails**",
                A4Verdict::NotJudged => "not judged",
            }
        );
    }
    md.push('\n');
    // Generated reading.
    let at_det: Vec<&A3A4Row> = rows
        .iter()
        .filter(|r| r.instant == Instant::AtDetection)
        .collect();
    let use_rows: Vec<&A3A4Row> = if at_det.is_empty() {
        rows.iter().collect()
    } else {
        at_det
    };
    let count = |v: A4Verdict| use_rows.iter().filter(|r| r.a4() == v).count();
    let fr: Vec<f64> = use_rows
        .iter()
        .filter(|r| r.a4() != A4Verdict::NotJudged)
        .filter_map(|r| r.proximal_fraction_of_free)
        .collect();
    let turned: Vec<f64> = use_rows.iter().map(|r| r.disk_turned_deg).collect();
    let _ = writeln!(
        md,
        "**A4, here.** At detection (the state Algorithm 2 sees), A4 holds in {} of {} contacts, \
         partly in {}, fails in {} (not judged: {}); the proximal gaps moved {} as much as \
         in the free run, and the touched disk turned {}° in its segment's base frame. {}\n",
        count(A4Verdict::Holds),
        use_rows.len(),
        count(A4Verdict::Partly),
        count(A4Verdict::Fails),
        count(A4Verdict::NotJudged),
        range_pct(&fr),
        range_of(&turned, 1),
        if count(A4Verdict::Holds) == use_rows.len() {
            "The constrained part stays as it was at contact: the assumption of eqs (1)–(5) holds in the simulation."
        } else {
            "The blocked disk is stopped in position but pivots on the round rod, and the segment's backbones fix only its total bend, not how it is shared between the gaps, so the part before the contact keeps bending: the constrained kinematics of eqs (1)–(5) assume it does not (docs/physics.md)."
        }
    );
    let prox: Vec<f64> = rows
        .iter()
        .filter(|r| r.segment > 1)
        .filter_map(|r| r.proximal_segments_max_deg)
        .collect();
    let dist: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.distal_segments_max_deg)
        .collect();
    let moved = prox.iter().filter(|&&x| x > a3a4::A3_MOVED_DEG).count();
    let unaffected = dist
        .iter()
        .filter(|&&x| x < a3a4::A3_UNAFFECTED_DEG)
        .count();
    let _ = writeln!(
        md,
        "**A3, here.** A contact on segment 2 or 3 moved the untouched proximal segments by more \
         than {:.1}° in a gap in {moved} of {} measurements (largest {}°): {}. A contact left the \
         untouched distal segments within {:.1}° in {unaffected} of {} measurements (largest {}°): {}.\n",
        a3a4::A3_MOVED_DEG,
        prox.len(),
        f2(prox.iter().cloned().fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))),
        if moved == prox.len() && !prox.is_empty() {
            "a distal constraint does move the proximal segments, as A3 says — and through the base frame {B_k} it moves the obstacle relative to the constrained segment, which the constrained model does not allow for"
        } else if moved == 0 {
            "the proximal segments barely move"
        } else {
            "the proximal segments move in some cases"
        },
        a3a4::A3_UNAFFECTED_DEG,
        dist.len(),
        f3(dist.iter().cloned().fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))),
        if unaffected == dist.len() {
            "a proximal constraint does not affect the distal segments' own shape, as A3 says"
        } else if dist.iter().all(|&x| x <= a3a4::A3_MOVED_DEG) {
            "the distal segments are nearly unaffected, as A3 says — every change is under the angle at which a proximal segment counts as moved"
        } else {
            "a proximal constraint does change the distal segments' shape here, against A3"
        }
    );
    // Table V's segment 3 beside segments 1–2.
    let per_segment = |k: usize| -> (Option<f64>, Option<f64>) {
        let fr: Vec<f64> = use_rows
            .iter()
            .filter(|r| r.segment == k)
            .filter_map(|r| r.proximal_fraction_of_free)
            .collect();
        let turned: Vec<f64> = use_rows
            .iter()
            .filter(|r| r.segment == k)
            .map(|r| r.disk_turned_deg)
            .collect();
        (mean(&fr), mean(&turned))
    };
    let err = |k: usize| {
        ours.iter()
            .find(|t| t.segment == k)
            .and_then(|t| t.summary.mean_abs_error_disks)
    };
    let (f3v, t3) = per_segment(3);
    let others: Vec<String> = [1usize, 2]
        .iter()
        .map(|&k| {
            let (f, t) = per_segment(k);
            format!(
                "segment {k}: {} %, {}°, mean error {} disks",
                f1(f.map(|x| 100.0 * x)),
                f1(t),
                f2(err(k))
            )
        })
        .collect();
    let worst_a4 = [1usize, 2, 3]
        .iter()
        .filter_map(|&k| per_segment(k).0.map(|f| (k, f)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|x| x.0);
    let errs: Vec<(usize, f64)> = [1usize, 2, 3]
        .iter()
        .filter_map(|&k| err(k).map(|e| (k, e)))
        .collect();
    let top = errs.iter().map(|e| e.1).fold(f64::MIN, f64::max);
    // Every segment tied for the worst mean error (the tables print two decimals).
    let worst_loc: Vec<usize> = errs
        .iter()
        .filter(|e| (e.1 - top).abs() < 5e-3)
        .map(|e| e.0)
        .collect();
    let worst_text = worst_loc
        .iter()
        .map(|k| k.to_string())
        .collect::<Vec<_>>()
        .join(" and ");
    let _ = writeln!(
        md,
        "**Table V's segment 3.** Its proximal gaps moved {} % as much as in the free run after \
         contact and its touched disk turned {}° in {{B₃}} (mean over its contacts at detection), \
         against {}; its localization (ours) is off by a mean {} disks. {}\n",
        f1(f3v.map(|x| 100.0 * x)),
        f1(t3),
        others.join("; "),
        f2(err(3)),
        match worst_a4 {
            _ if worst_loc.is_empty() => {
                "Not every segment has both numbers, so they cannot be ranked.".to_string()
            }
            Some(3) if worst_loc.contains(&3) => "As in the paper, the segment where A4 fails \
                most is the one localized worst."
                .to_string(),
            Some(a) if worst_loc.contains(&a) => format!(
                "Here segment {a}, not segment 3, departs most from A4, and segment(s) \
                 {worst_text} are localized worst: the link the paper draws holds, but the \
                 compliant segment is not the worst case of A4 in this simulation."
            ),
            Some(a) => format!(
                "Here segment {a} departs most from A4 and segment(s) {worst_text} are \
                 localized worst: the departure from A4 alone does not rank the tables in this \
                 simulation (where the obstacle sits along the segment and whether the proximal \
                 segment detects first matter as much)."
            ),
            None => "Not every segment has both numbers, so they cannot be ranked.".to_string(),
        }
    );
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn range_pct(v: &[f64]) -> String {
    if v.is_empty() {
        return "–".into();
    }
    let lo = v.iter().cloned().fold(f64::MAX, f64::min);
    let hi = v.iter().cloned().fold(f64::MIN, f64::max);
    format!("{:.0}–{:.0} %", 100.0 * lo, 100.0 * hi)
}

fn range_of(v: &[f64], prec: usize) -> String {
    if v.is_empty() {
        return "–".into();
    }
    let lo = v.iter().cloned().fold(f64::MAX, f64::min);
    let hi = v.iter().cloned().fold(f64::MIN, f64::max);
    format!("{lo:.prec$}–{hi:.prec$}")
}

const GENERAL_DIFFERENCES: &str = "\
- **The robot is simulated.** Disks on multibody ball joints with elastic gaps, \
length-controlled backbones, a rigid rod placed where the named disk will be at the named instant \
(`hit = { segment, disk, at_s }`: on the free path for a scene's first rod, on the path the \
trial takes after the earlier contacts for the others), virtual EM trackers (`docs/physics.md`, \
`docs/scenarios.md`). The bending stiffnesses, disk radius and pitch radius are chosen, not \
given by the paper (`scenes/robots/bajo2012.toml`); segment 3 is made markedly more compliant as \
the paper says of its robot.\n\
- **Clocks.** The paper's instants are on its experiment's clock; only orders and differences \
compare (see the top of this report).\n\
- **Trials.** The simulation is deterministic: the trials of a scene differ in the trackers' \
noise only. The paper's trials were physical repeats, with contact anywhere on a disk's 3.5 mm \
height and the rod adjusted by hand.\n\
- **Twist estimation.** The paper does not say how it differentiated the tracker's poses; axode \
uses a causal Savitzky–Golay fit on SE(3) (DESIGN.md: plain differences make the sensed ISA \
meaningless at real EM jitter), whose smoothing delays μ's rise after a contact.\n\
- **Controller.** The paper's robot ran the tiered configuration-space feedback of eqs 29–31; \
the scenes here command joint space only (open loop in ψ).\n";

fn files_section(md: &mut String, images: &[String], runs: &Runs) {
    md.push_str("\n## Files\n\n");
    for i in images {
        let _ = writeln!(md, "- `{i}`");
    }
    let _ = writeln!(
        md,
        "- `summary.json`: every number of this report\n- `runs/`: the results document of \
         each of the {} runs (`NAME-trialI.json`; `-ideal`: the ideal-sensor twin; `-free`: the \
         free-motion counterfactual)",
        runs.runs.len()
    );
}
