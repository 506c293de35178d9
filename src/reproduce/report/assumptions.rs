//! The A3/A4 section as data: the thresholds, the measured rows, what they add up to, and
//! Table V's compliant segment beside the others. Which segments there are comes from the
//! runs, not from a list of 1, 2, 3.

use super::super::a3a4::{self, A3A4Row, A4Verdict, Instant};
use super::super::paper;
use super::super::runs::Runs;
use super::super::tables::OurTable;
use super::view::Span;
use super::FigureSummary;
use serde::Serialize;

/// Everything the A3/A4 section says.
#[derive(Debug, Clone, Serialize)]
pub struct AssumptionsView {
    pub a4_holds_pct: f64,
    pub a4_fails_pct: f64,
    pub min_free_motion_deg: f64,
    pub a3_moved_deg: f64,
    pub a3_unaffected_deg: f64,
    /// One gap's bend, (90° − θ_L)/N, at the start and end of the paper's quintic on the
    /// segments with segment 1's N (`gap_segments`; N from the run).
    pub gap_bend_start_deg: f64,
    pub gap_bend_end_deg: f64,
    pub gap_segments: Vec<usize>,
    /// (scene, the other scenes that move the same), where there are others.
    pub stand_ins: Vec<(String, Vec<String>)>,
    pub rows: Vec<RowView>,
    pub a4: A4Reading,
    pub a3: A3Reading,
    pub compliant: Compliant,
}

/// One row of the A3/A4 table.
#[derive(Debug, Clone, Serialize)]
pub struct RowView {
    #[serde(flatten)]
    pub row: A3A4Row,
    pub instant_label: &'static str,
    pub verdict: A4Verdict,
}

/// A4 over the contacts at detection (all rows if none is at detection).
#[derive(Debug, Clone, Serialize)]
pub struct A4Reading {
    pub contacts: usize,
    pub holds: usize,
    pub partly: usize,
    pub fails: usize,
    pub not_judged: usize,
    /// The proximal gaps' motion as a fraction of free (judged rows), %.
    pub fraction_pct: Option<Span>,
    pub disk_turned_deg: Option<Span>,
}

/// A3 over every row.
#[derive(Debug, Clone, Serialize)]
pub struct A3Reading {
    /// The touched segments with a segment before them.
    pub distal_segments: Vec<usize>,
    pub proximal_measures: usize,
    pub proximal_moved: usize,
    pub proximal_max_deg: Option<f64>,
    pub distal_measures: usize,
    pub distal_unaffected: usize,
    pub distal_max_deg: Option<f64>,
    /// Every distal change stays under the angle at which a proximal segment counts as moved.
    pub distal_under_moved: bool,
}

/// A segment's A4 departure and localization error.
#[derive(Debug, Clone, Serialize)]
pub struct SegmentA4 {
    pub segment: usize,
    pub proximal_pct_of_free: Option<f64>,
    pub disk_turned_deg: Option<f64>,
    pub mean_error_disks: Option<f64>,
}

/// Table V's compliant segment against the others.
#[derive(Debug, Clone, Serialize)]
pub struct Compliant {
    pub table: &'static str,
    pub segment: SegmentA4,
    pub others: Vec<SegmentA4>,
    pub ranking: Ranking,
}

/// Whether the segment that departs most from A4 is the one localized worst.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Ranking {
    /// Some segment lacks a number.
    Unranked,
    /// The compliant segment departs most from A4 and is localized worst, as in the paper.
    AsPaper,
    /// Another segment departs most and is among the worst localized.
    LinkHolds { most: usize, worst: Vec<usize> },
    /// The segment departing most is not among the worst localized.
    NoLink { most: usize, worst: Vec<usize> },
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

fn max(v: &[f64]) -> Option<f64> {
    v.iter()
        .cloned()
        .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))))
}

fn a4_reading(rows: &[&A3A4Row]) -> A4Reading {
    let count = |v: A4Verdict| rows.iter().filter(|r| r.a4() == v).count();
    let fraction: Vec<f64> = rows
        .iter()
        .filter(|r| r.a4() != A4Verdict::NotJudged)
        .filter_map(|r| r.proximal_fraction_of_free.map(|f| 100.0 * f))
        .collect();
    let turned: Vec<f64> = rows.iter().map(|r| r.disk_turned_deg).collect();
    A4Reading {
        contacts: rows.len(),
        holds: count(A4Verdict::Holds),
        partly: count(A4Verdict::Partly),
        fails: count(A4Verdict::Fails),
        not_judged: count(A4Verdict::NotJudged),
        fraction_pct: Span::of(&fraction),
        disk_turned_deg: Span::of(&turned),
    }
}

fn a3_reading(rows: &[A3A4Row]) -> A3Reading {
    let prox: Vec<f64> = rows
        .iter()
        .filter(|r| r.segment > 1)
        .filter_map(|r| r.proximal_segments_max_deg)
        .collect();
    let dist: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.distal_segments_max_deg)
        .collect();
    let mut distal_segments: Vec<usize> =
        rows.iter().map(|r| r.segment).filter(|&k| k > 1).collect();
    distal_segments.sort();
    distal_segments.dedup();
    A3Reading {
        distal_segments,
        proximal_measures: prox.len(),
        proximal_moved: prox.iter().filter(|&&x| x > a3a4::A3_MOVED_DEG).count(),
        proximal_max_deg: max(&prox),
        distal_measures: dist.len(),
        distal_unaffected: dist
            .iter()
            .filter(|&&x| x < a3a4::A3_UNAFFECTED_DEG)
            .count(),
        distal_max_deg: max(&dist),
        distal_under_moved: dist.iter().all(|&x| x <= a3a4::A3_MOVED_DEG),
    }
}

fn segment_a4(k: usize, rows: &[&A3A4Row], ours: &[OurTable]) -> SegmentA4 {
    let mine: Vec<&&A3A4Row> = rows.iter().filter(|r| r.segment == k).collect();
    let fraction: Vec<f64> = mine
        .iter()
        .filter_map(|r| r.proximal_fraction_of_free)
        .collect();
    let turned: Vec<f64> = mine.iter().map(|r| r.disk_turned_deg).collect();
    SegmentA4 {
        segment: k,
        proximal_pct_of_free: mean(&fraction).map(|x| 100.0 * x),
        disk_turned_deg: mean(&turned),
        mean_error_disks: ours
            .iter()
            .find(|t| t.segment == k)
            .and_then(|t| t.summary.mean_abs_error_disks),
    }
}

fn ranking(compliant: usize, all: &[SegmentA4]) -> Ranking {
    let most = all
        .iter()
        .filter_map(|s| s.proximal_pct_of_free.map(|f| (s.segment, f)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|x| x.0);
    let errs: Vec<(usize, f64)> = all
        .iter()
        .filter_map(|s| s.mean_error_disks.map(|e| (s.segment, e)))
        .collect();
    let top = errs.iter().map(|e| e.1).fold(f64::MIN, f64::max);
    // Every segment tied for the worst mean error (the tables print two decimals).
    let worst: Vec<usize> = errs
        .iter()
        .filter(|e| (e.1 - top).abs() < 5e-3)
        .map(|e| e.0)
        .collect();
    match most {
        _ if worst.is_empty() => Ranking::Unranked,
        None => Ranking::Unranked,
        Some(m) if m == compliant && worst.contains(&m) => Ranking::AsPaper,
        Some(m) if worst.contains(&m) => Ranking::LinkHolds { most: m, worst },
        Some(m) => Ranking::NoLink { most: m, worst },
    }
}

/// The robot's segments, as the runs report them.
fn segments(figures: &[FigureSummary]) -> Vec<usize> {
    let mut v: Vec<usize> = figures
        .iter()
        .flat_map(|f| f.segments.iter().map(|s| s.segment))
        .collect();
    v.sort();
    v.dedup();
    v
}

/// Table V's segment (the compliant one) against every other segment of the robot.
fn compliant(rows: &[&A3A4Row], ours: &[OurTable], figures: &[FigureSummary]) -> Compliant {
    let k = paper::TABLE_V.segment;
    let all: Vec<SegmentA4> = segments(figures)
        .into_iter()
        .map(|s| segment_a4(s, rows, ours))
        .collect();
    let ranking = ranking(k, &all);
    let (mine, others): (Vec<SegmentA4>, Vec<SegmentA4>) =
        all.into_iter().partition(|s| s.segment == k);
    Compliant {
        table: paper::TABLE_V.number,
        segment: mine
            .into_iter()
            .next()
            .unwrap_or_else(|| segment_a4(k, rows, ours)),
        others,
        ranking,
    }
}

pub fn view(
    runs: &Runs,
    rows: &[A3A4Row],
    groups: &[(String, Vec<String>)],
    ours: &[OurTable],
    figures: &[FigureSummary],
) -> AssumptionsView {
    let at_detection: Vec<&A3A4Row> = rows
        .iter()
        .filter(|r| r.instant == Instant::AtDetection)
        .collect();
    let used: Vec<&A3A4Row> = if at_detection.is_empty() {
        rows.iter().collect()
    } else {
        at_detection
    };
    let disks = |k: usize| super::disks_of_segment(runs, k);
    let gap_disks = disks(1).unwrap_or(7) as f64;
    let gap_segments = segments(figures)
        .into_iter()
        .filter(|&k| disks(k) == disks(1))
        .collect();
    AssumptionsView {
        a4_holds_pct: 100.0 * a3a4::A4_HOLDS_FRACTION,
        a4_fails_pct: 100.0 * a3a4::A4_FAILS_FRACTION,
        min_free_motion_deg: a3a4::MIN_FREE_MOTION_DEG,
        a3_moved_deg: a3a4::A3_MOVED_DEG,
        a3_unaffected_deg: a3a4::A3_UNAFFECTED_DEG,
        gap_bend_start_deg: (90.0 - paper::PSI_START_DEG[0]) / gap_disks,
        gap_bend_end_deg: (90.0 - paper::PSI_END_DEG[0]) / gap_disks,
        gap_segments,
        stand_ins: groups.iter().filter(|g| !g.1.is_empty()).cloned().collect(),
        rows: rows
            .iter()
            .map(|r| RowView {
                row: r.clone(),
                instant_label: r.instant.label(),
                verdict: r.a4(),
            })
            .collect(),
        a4: a4_reading(&used),
        a3: a3_reading(rows),
        compliant: compliant(&used, ours, figures),
    }
}
