//! `axode reproduce`, reduced to two trials of the repeating scenes: the report is written,
//! every image is a valid SVG and PNG, the summary's figures lie inside bounds that follow from
//! their definitions (not from one seed's outcome), open loop and with the tiered controller,
//! and the open-loop report is byte-identical whatever the number of threads, the output
//! directory and whether the tiered runs are made. docs/reproduce.md states the bounds and why.

use axode::reproduce::{
    paper, reproduce, FigureSummary, Options, Repeatability, Summary, TableComparison,
};
use std::path::{Path, PathBuf};

fn options(out: PathBuf, tiered: bool) -> Options {
    Options {
        out_dir: out,
        // The default: the catalogue built into the binary.
        scenes: axode::scenario::Catalogue::Embedded,
        trials: Some(2),
        tiered,
        // Kastner's wall with the full report only (2 seeds per cell: 64 trials).
        kastner_wall: tiered,
        desectbot: tiered,
        progress: false,
        stop: None,
    }
}

#[test]
fn a_stopped_reproduce_writes_no_report_and_says_why() {
    let out = tempfile::tempdir().unwrap();
    let mut o = options(out.path().join("report"), false);
    o.stop = Some(std::sync::Arc::new(std::sync::atomic::AtomicBool::new(
        true,
    )));
    let err = reproduce(&o).unwrap_err();
    assert!(
        matches!(err, axode::reproduce::ReproduceError::Interrupted),
        "{err}"
    );
    assert!(err.to_string().contains("Ctrl-C"), "{err}");
    assert!(!out.path().join("report/report.md").exists());
}

fn check_png(path: &Path) {
    let file = std::fs::File::open(path).unwrap();
    let decoder = png::Decoder::new(file);
    let mut reader = decoder
        .read_info()
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader
        .next_frame(&mut buf)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        info.width >= 600 && info.height >= 400,
        "{}",
        path.display()
    );
    // Not blank: some pixels are far from white.
    let dark = buf.chunks(3).filter(|p| p.iter().all(|&c| c < 100)).count();
    assert!(dark > 1000, "{} looks empty", path.display());
}

fn check_svg(path: &Path) {
    let text = std::fs::read_to_string(path).unwrap();
    let start = text.trim_start();
    assert!(
        start.starts_with("<svg") || start.starts_with("<?xml"),
        "{}",
        path.display()
    );
    assert!(text.contains("<svg"), "{}", path.display());
    assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
    assert!(
        text.contains("<text") && text.contains("<polyline"),
        "{}",
        path.display()
    );
}

fn check_bounds(s: &Summary) {
    check_figures_and_tables(&s.figures, &s.repeatability, &s.tables);
    let t = s.tiered.as_ref().expect("the tiered runs were made");
    check_figures_and_tables(&t.figures, &t.repeatability, &t.tables);
    assert!(t.controller.tiered().is_some());
    check_assumptions(s);
}

fn check_figures_and_tables(
    figures: &[FigureSummary],
    repeatability: &Repeatability,
    tables: &[TableComparison],
) {
    // Figs 7–10: every instant on the scenario clock, latencies positive (a detection before
    // the contact would be a false alarm in a contact scene) and below the duration.
    assert_eq!(figures.len(), 4);
    for f in figures {
        assert_eq!(f.segments.len(), 3, "{}", f.scenario);
        for g in &f.segments {
            let within = |t: f64| (0.0..=f.duration_s).contains(&t);
            for t in g.gate_on_s.iter().chain(&g.gate_off_s) {
                assert!(
                    within(*t),
                    "{} segment {}: gate at {t}",
                    f.scenario,
                    g.segment
                );
            }
            if let (Some(w), Some(d)) = (g.window_start_s, g.detected_s) {
                assert!(within(w) && within(d) && w < d, "{}", f.scenario);
            }
            if let Some(l) = g.latency_s {
                assert!(
                    l > 0.0 && l < f.duration_s,
                    "{} segment {}: latency {l}",
                    f.scenario,
                    g.segment
                );
            }
            if let Some(d) = g.localized_disk {
                assert!(d <= 7, "{}", f.scenario);
            }
        }
        // The order lists each detected segment once.
        let detected = f.segments.iter().filter(|g| g.detected_s.is_some()).count();
        assert_eq!(f.detection_order.len(), detected, "{}", f.scenario);
    }
    // Fig 11: as many trials as asked, a spread between 0 and the duration.
    let r = repeatability;
    assert_eq!(r.trials, 2);
    assert!(r.detected_at_s.len() <= r.trials);
    if let Some(spread) = r.spread_s {
        assert!((0.0..7.0).contains(&spread));
    }
    // Tables: counts nest, rates in [0, 1], a mean error of at most N disks (the candidates
    // are d_0..d_N, a touched disk is 1..N), the paper's summaries as its tables print them.
    assert_eq!(tables.len(), 3);
    let paper_counts = [(3, 15, 15), (9, 20, 20), (4, 14, 15)];
    for (t, (exact, within, rows)) in tables.iter().zip(paper_counts) {
        assert_eq!(
            (t.paper.exact, t.paper.within_one, t.paper.rows),
            (exact, within, rows),
            "Table {}",
            t.table
        );
        if let Some(o) = &t.ours {
            // Every localizer watched the same trials, the paper's first (the table's rows).
            let labels: Vec<&str> = t.localizers.iter().map(|l| l.label.as_str()).collect();
            assert_eq!(
                labels,
                [
                    "paper",
                    "paper:contact_anchor=world",
                    "beam",
                    "kastner-staged"
                ]
            );
            assert_eq!(&t.localizers[0].summary, o, "Table {}", t.table);
            for l in &t.localizers {
                let s = &l.summary;
                assert_eq!(s.rows, o.rows, "{}", l.label);
                assert!(s.exact <= s.within_one && s.within_one <= s.detected);
            }
            assert!(o.exact <= o.within_one && o.within_one <= o.detected && o.detected <= o.rows);
            assert!(o.rows >= 2, "two trials of at least one scene");
            if let Some(m) = o.mean_abs_error_disks {
                assert!((0.0..=o.disks as f64).contains(&m));
                let pct = o.mean_abs_error_pct_of_l.unwrap();
                assert!((0.0..=100.0).contains(&pct));
            }
        }
    }
}

fn check_assumptions(s: &Summary) {
    // A3/A4: angles of rotations are in [0°, 180°], distances finite, t₁ after the contact.
    assert!(!s.a3a4.is_empty());
    for a in &s.a3a4 {
        assert!(a.t1_s > a.contact_s && a.contact_s >= 0.0, "{}", a.scene);
        for v in [a.proximal_moved_mean_deg, a.proximal_moved_max_deg]
            .into_iter()
            .flatten()
            .chain([a.disk_turned_deg, a.disk_free_turned_deg])
            .chain(a.proximal_segments_max_deg)
            .chain(a.distal_segments_max_deg)
        {
            assert!((0.0..=180.0).contains(&v), "{}: {v}", a.scene);
        }
        assert!(a.proximal_fraction_of_free.is_none_or(|f| f >= 0.0));
        assert!(a.disk_moved_mm.is_finite() && a.disk_moved_mm >= 0.0);
    }
    // Fig 4: the noisy tracker's gated μ is above the ideal tracker's (what the figure shows).
    assert_eq!(s.axode.len(), 2);
    let (ideal, noisy) = (&s.axode[0], &s.axode[1]);
    assert!(ideal.sensor == "ideal" && ideal.sensed_isas > 0 && noisy.sensed_isas > 0);
    assert!(ideal.median_mu_gate_open_mm.unwrap() < noisy.median_mu_gate_open_mm.unwrap());
}

/// Kastner's wall: every method of the spec in every cell, two trials each, counted
/// consistently, its cells in kastner_wall.csv, Kastner's figures beside.
fn check_wall(summary: &Summary, dir: &Path, md: &str) {
    let wall = summary
        .kastner_wall
        .as_ref()
        .expect("the wall experiment ran");
    assert_eq!(wall.seeds, [1, 2]);
    assert_eq!(wall.methods.len(), 9);
    assert_eq!(wall.cells.len(), 9 * 4 * 4 * 2);
    for m in &wall.methods {
        assert_eq!(m.all.trials, 64, "{}", m.method);
        let detected = m.all.trials - m.all.misses;
        assert!(m.all.right_segment_first <= detected);
        assert_eq!(m.all.latency.count, detected, "{}", m.method);
        assert_eq!(m.per_speed.iter().map(|(_, c)| c.trials).sum::<usize>(), 64);
        assert!(
            md.contains(&format!("| `{}` | 64 |", m.method)),
            "{}",
            m.method
        );
    }
    let kastner = wall.methods.iter().find(|m| m.method == "kastner").unwrap();
    assert_eq!(kastner.all.false_positives, 0, "kastner: false positives");
    // None of seeds 1..10's 320 trials was missed (docs/scenarios.md); these are two of them.
    assert_eq!(kastner.all.misses, 0, "kastner missed");
    for c in &wall.cells {
        assert_eq!(c.counts.trials, 2);
        if let Some(f) = c.counts.force_max_n {
            assert!(f.is_finite() && f >= 0.0);
        }
    }
    let csv = std::fs::read_to_string(dir.join("kastner_wall.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + wall.cells.len());
    assert!(md.contains("only 1 detection of over 300 failed"));
}

/// DESectBot's decoupling test: both runs, every step of Table II, the seed's row beside.
fn check_desectbot(summary: &Summary, md: &str) {
    let d = summary
        .desectbot
        .as_ref()
        .expect("the DESectBot section ran");
    let frictions: Vec<&str> = d
        .decoupling
        .iter()
        .map(|r| r.line_friction.as_str())
        .collect();
    assert_eq!(frictions, ["ideal", "robot"]);
    assert_eq!(d.rows.len(), 6);
    for row in &d.rows {
        for c in row.runs_deg.iter().flatten() {
            let c = c.expect("every bend of Table II was measured in both cases");
            assert!(
                (0.0..1.15).contains(&c),
                "coupling {c}° at {}°",
                row.bend_deg
            );
        }
    }
    assert!(md.contains("| 40 | 1.15 | 1.05 |"), "Table II's 40° row");
    assert_eq!(d.tracking.len(), 4, "two paths, with and without friction");
    for t in &d.tracking {
        assert!(
            t.mean_error_mm > 0.0 && t.mean_error_mm <= t.max_error_mm,
            "{t:?}"
        );
        // The seed's 5 mm tolerance for marking (Section IV-C).
        assert!(t.max_error_mm < 5.0, "{t:?}");
    }
    assert!(md.contains("## DESectBot: trajectory following (seed 001, Section IV-C)"));
}

#[test]
fn a_reduced_reproduce_writes_a_complete_deterministic_report_within_bounds() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a");
    let summary = reproduce(&options(a.clone(), true)).unwrap();

    let md = std::fs::read_to_string(a.join("report.md")).unwrap();
    for heading in [
        "## At a glance",
        "## Fig. 4",
        "## Fig. 7",
        "## Fig. 8",
        "## Fig. 9",
        "## Fig. 10",
        "## Section VIII-B",
        "## Fig. 11",
        "## Table III",
        "## Table IV",
        "## Table V",
        "## Assumptions A3 and A4, measured",
        "## With the tiered controller (Section VII)",
        "### Fig. 8 — `single-seg2`, tiered",
        "### Table IV, tiered",
        "## Kastner's wall experiment (seed 004, Section 4.3)",
        "## DESectBot: the decoupling test (seed 001, Table II)",
        "## Differences from the paper, and why",
    ] {
        assert!(md.contains(heading), "report.md lacks {heading:?}");
    }
    // The paper's numbers are in it (a cell of each table, Fig 11's spread).
    let spread = format!("{:.2} s", paper::FIG_11_SPREAD_S);
    for cell in ["16.5", "20.9", "20.1", spread.as_str()] {
        assert!(md.contains(cell), "report.md lacks the paper's {cell}");
    }
    // Figs 4, 7–11 open loop and Figs 7–11 tiered, PNG and SVG.
    assert_eq!(summary.images.len(), 22);
    assert!(summary
        .images
        .contains(&"fig11-repeatability-seg2-tiered.png".to_owned()));
    for image in &summary.images {
        let path = a.join(image);
        assert!(
            md.contains(image.as_str()),
            "report.md does not show {image}"
        );
        if image.ends_with(".png") {
            check_png(&path);
        } else {
            check_svg(&path);
        }
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(a.join("summary.json")).unwrap()).unwrap();
    assert_eq!(json["runs"].as_u64().unwrap() as usize, summary.runs);
    assert_eq!(
        std::fs::read_dir(a.join("runs")).unwrap().count(),
        summary.runs
    );
    check_bounds(&summary);
    check_wall(&summary, &a, &md);
    check_desectbot(&summary, &md);

    // The open-loop report alone, on one thread, in another directory: what the open-loop
    // sections say does not depend on either, nor on whether the tiered runs were made.
    let b = dir.path().join("b");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let open = pool
        .install(|| reproduce(&options(b.clone(), false)))
        .unwrap();
    assert!(open.tiered.is_none());
    assert_eq!(open.images, summary.images[..12]);
    for file in ["fig08-single-seg2.svg", "fig11-repeatability-seg2.png"] {
        assert_eq!(
            std::fs::read(a.join(file)).unwrap(),
            std::fs::read(b.join(file)).unwrap(),
            "{file} differs"
        );
    }
    let json = |dir: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap()
    };
    let (ja, jb) = (json(&a), json(&b));
    for key in [
        "figures",
        "repeatability",
        "axode",
        "tables",
        "a3a4",
        "trials",
    ] {
        assert_eq!(ja[key], jb[key], "summary.json's {key} differs");
    }
    // report.md: the same but for the tiered section, the tiered figures in the list of files
    // and the three lines that count or name the tiered runs.
    let md_b = std::fs::read_to_string(b.join("report.md")).unwrap();
    assert!(!md_b.contains("with the tiered controller"), "{md_b}");
    let start = md.find("## With the tiered controller").unwrap();
    let end = md.find("## Differences from the paper").unwrap();
    let without = format!("{}{}", &md[..start], &md[end..]);
    let la: Vec<&str> = without
        .lines()
        .filter(|l| !(l.starts_with("- `fig") && l.contains("-tiered.")))
        .collect();
    let lb: Vec<&str> = md_b.lines().collect();
    assert_eq!(la.len(), lb.len());
    for (x, y) in la.iter().zip(&lb) {
        if x != y {
            let counts_runs = ["- Runs:", "- **Controller.**", "- `runs/`"]
                .iter()
                .any(|p| x.starts_with(p) && y.starts_with(p));
            assert!(counts_runs && x.contains("tiered"), "{x}\n  against\n{y}");
        }
    }
}
