//! Tables III–V: Algorithm 2's candidate scores per disk × trial, ours from the localize
//! scenes beside the paper's as printed, and one summary line per table.

use super::paper::PaperTable;
use super::runs::{Runs, Variant};
use crate::scenario::ObstacleSpec;
use std::fmt::Write as _;

/// One row of our table: one trial of one localize scene.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OurRow {
    pub scene: String,
    /// The disk the scene aims its obstacle at (`hit.disk`), if it does.
    pub planned_disk: Option<usize>,
    /// The disk the simulator saw touch first (ground truth).
    pub touched_disk: Option<usize>,
    pub trial: usize,
    pub seed: u64,
    pub detected: bool,
    pub detected_at_s: Option<f64>,
    pub localized_disk: Option<usize>,
    /// Score (mean SMD by default) of d_0 … d_N, mm.
    pub scores_mm: Vec<Option<f64>>,
    /// Largest gated μ_k, mm, and ε_k, mm (for the undetected).
    pub max_gated_mu_mm: Option<f64>,
    pub epsilon_mm: f64,
    /// Segments that detected before this one.
    pub detected_before: Vec<usize>,
}

impl OurRow {
    /// The disk the row is scored against: the touched one, else the planned one.
    pub fn truth(&self) -> Option<usize> {
        self.touched_disk.or(self.planned_disk)
    }
}

/// Summary of one table.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TableSummary {
    pub segment: usize,
    pub disks: usize,
    pub rows: usize,
    pub detected: usize,
    pub exact: usize,
    pub within_one: usize,
    /// Over the detected rows, disks and percent of the segment length (one disk = L/N).
    pub mean_abs_error_disks: Option<f64>,
    pub mean_abs_error_pct_of_l: Option<f64>,
    pub worst_abs_error_disks: Option<usize>,
}

/// One segment's table of ours.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct OurTable {
    pub segment: usize,
    pub disks: usize,
    pub length_mm: f64,
    pub rows: Vec<OurRow>,
    pub summary: TableSummary,
    /// Every localizer that watched the same trials (`runs::LOCALIZERS`), summarised the same
    /// way: the paper's Algorithm 2 first (its rows are the table's), then the others.
    pub localizers: Vec<LocalizerSummary>,
}

/// A trial's (true, localized) disk; `None` localized = not detected or not localized.
type Pair = (Option<usize>, Option<usize>);

/// One localizer's hits on one table's trials.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LocalizerSummary {
    pub label: String,
    pub summary: TableSummary,
}

fn summarize(
    segment: usize,
    disks: usize,
    pairs: &[(Option<usize>, Option<usize>)],
) -> TableSummary {
    // pairs: (truth, localized) per row; localized None = not detected / not localized.
    let scored: Vec<usize> = pairs
        .iter()
        .filter_map(|(t, l)| Some(t.as_ref()?.abs_diff(*l.as_ref()?)))
        .collect();
    let n = scored.len();
    let mean = (n > 0).then(|| scored.iter().sum::<usize>() as f64 / n as f64);
    TableSummary {
        segment,
        disks,
        rows: pairs.len(),
        detected: pairs.iter().filter(|(_, l)| l.is_some()).count(),
        exact: scored.iter().filter(|&&e| e == 0).count(),
        within_one: scored.iter().filter(|&&e| e <= 1).count(),
        mean_abs_error_disks: mean,
        mean_abs_error_pct_of_l: mean.map(|m| 100.0 * m / disks as f64),
        worst_abs_error_disks: scored.iter().max().copied(),
    }
}

/// The paper's table summarised the same way (its gray cell = the row minimum).
pub fn paper_summary(t: &PaperTable) -> TableSummary {
    let pairs: Vec<(Option<usize>, Option<usize>)> = t
        .rows
        .iter()
        .map(|r| (Some(r.disk), Some(r.localized())))
        .collect();
    summarize(t.segment, t.disks, &pairs)
}

/// Our tables from the runs of `variant` (the scenes as written, or with the tiered
/// controller), one per segment that a localize scene constrains, segment order.
pub fn our_tables(runs: &Runs, variant: Variant) -> Vec<OurTable> {
    let mut by_segment: std::collections::BTreeMap<usize, Vec<OurRow>> = Default::default();
    // Per segment, per localizer label (in the runs' order): (truth, localized) per trial.
    let mut by_localizer: std::collections::BTreeMap<usize, Vec<(String, Vec<Pair>)>> =
        Default::default();
    let mut dims: std::collections::BTreeMap<usize, (usize, f64)> = Default::default();
    for name in &runs.localize_scenes {
        let scenario = &runs.scenes[name];
        let hit = scenario.obstacles.iter().find_map(|o| match o {
            ObstacleSpec::Hit { segment, disk, .. } => Some((*segment, *disk)),
            ObstacleSpec::Explicit(_) => None,
        });
        let robot = &scenario.robot;
        for run in runs.of(name, variant) {
            let t = &run.trial;
            // The constrained segment: the hit's, else the first touched one.
            let Some(k) = hit
                .map(|h| h.0)
                .or_else(|| t.ground_truth.first().map(|g| g.segment))
            else {
                continue;
            };
            let Some(seg) = t.results.segments.iter().find(|s| s.segment == k) else {
                continue;
            };
            let Some(rseg) = robot.segment(k) else {
                continue;
            };
            let (robot_disks, length_mm) = (rseg.disks, rseg.length_m * 1e3);
            dims.insert(k, (robot_disks, length_mm));
            let scores_mm = match &seg.localization {
                Some(loc) => loc
                    .candidates
                    .iter()
                    .map(|c| c.score(loc.aggregate.unwrap_or_default()).map(|v| v * 1e3))
                    .collect(),
                None => vec![None; robot_disks + 1],
            };
            let mine = seg.detected_at_s;
            let detected_before = t
                .results
                .segments
                .iter()
                .filter(|o| o.segment != k)
                .filter(|o| {
                    o.detected_at_s.zip(mine).is_some_and(|(a, b)| a < b)
                        || (o.detected && mine.is_none())
                })
                .map(|o| o.segment)
                .collect();
            let touched_disk = t
                .ground_truth
                .iter()
                .find(|g| g.segment == k)
                .map(|g| g.disk);
            let truth = touched_disk.or(hit.map(|h| h.1));
            let per_method = by_localizer.entry(k).or_default();
            for m in &t.methods {
                let label = m.results.method.label.clone();
                let localized = m
                    .results
                    .segments
                    .iter()
                    .find(|s| s.segment == k)
                    .and_then(|s| s.localization.as_ref())
                    .map(|l| l.disk);
                match per_method.iter_mut().find(|(l, _)| *l == label) {
                    Some((_, pairs)) => pairs.push((truth, localized)),
                    None => per_method.push((label, vec![(truth, localized)])),
                }
            }
            by_segment.entry(k).or_default().push(OurRow {
                scene: name.clone(),
                planned_disk: hit.map(|h| h.1),
                touched_disk,
                trial: t.trial,
                seed: t.seed,
                detected: seg.detected,
                detected_at_s: seg.detected_at_s,
                localized_disk: seg.localization.as_ref().map(|l| l.disk),
                scores_mm,
                max_gated_mu_mm: seg.max_gated_smd_m.map(|m| m * 1e3),
                epsilon_mm: seg.epsilon_m.unwrap_or(f64::NAN) * 1e3,
                detected_before,
            });
        }
    }
    by_segment
        .into_iter()
        .map(|(k, mut rows)| {
            rows.sort_by_key(|r| (r.planned_disk.or(r.touched_disk), r.trial, r.scene.clone()));
            let (disks, length_mm) = dims[&k];
            let pairs: Vec<_> = rows.iter().map(|r| (r.truth(), r.localized_disk)).collect();
            let localizers = by_localizer
                .remove(&k)
                .unwrap_or_default()
                .into_iter()
                .map(|(label, pairs)| LocalizerSummary {
                    label,
                    summary: summarize(k, disks, &pairs),
                })
                .collect();
            OurTable {
                segment: k,
                disks,
                length_mm,
                summary: summarize(k, disks, &pairs),
                rows,
                localizers,
            }
        })
        .collect()
}

fn cell(v: Option<f64>, min: bool) -> String {
    match v {
        Some(v) if min => format!("**[{v:.1}]**"),
        Some(v) => format!("{v:.1}"),
        None => "–".to_string(),
    }
}

/// Markdown of our table (minimum of each row bold and bracketed).
pub fn our_markdown(t: &OurTable) -> String {
    let mut out = String::new();
    let n = t.disks;
    let _ = write!(out, "| d_i | T | seed |");
    for j in 0..=n {
        let _ = write!(out, " d{j} |");
    }
    let _ = writeln!(out, " localized | note |");
    let _ = write!(out, "|---|---|---|");
    for _ in 0..=n {
        let _ = write!(out, "---:|");
    }
    let _ = writeln!(out, "---|---|");
    for r in &t.rows {
        let label = match (r.planned_disk, r.touched_disk) {
            (Some(p), Some(d)) if p != d => format!("{p} (touched {d})"),
            (Some(p), _) => p.to_string(),
            (None, Some(d)) => d.to_string(),
            (None, None) => "–".to_string(),
        };
        let _ = write!(out, "| {label} | {} | {} |", r.trial + 1, r.seed);
        for j in 0..=n {
            let v = r.scores_mm.get(j).copied().flatten();
            let _ = write!(out, " {} |", cell(v, r.localized_disk == Some(j)));
        }
        let localized = r
            .localized_disk
            .map_or("–".to_string(), |d| format!("d{d}"));
        let mut notes = Vec::new();
        if !r.detected {
            notes.push(format!(
                "not detected (max gated μ {} mm, ε {:.0} mm)",
                r.max_gated_mu_mm.map_or("–".into(), |m| format!("{m:.1}")),
                r.epsilon_mm
            ));
        } else if let (Some(tr), Some(l)) = (r.truth(), r.localized_disk) {
            let e = l as i64 - tr as i64;
            if e != 0 {
                notes.push(format!("{e:+} disk(s)"));
            }
        }
        if !r.detected_before.is_empty() {
            notes.push(format!("segment(s) {:?} detected first", r.detected_before));
        }
        if r.touched_disk.is_none() {
            notes.push("no true contact".into());
        }
        let _ = writeln!(out, " {localized} | {} |", notes.join("; "));
    }
    out
}

/// Markdown of the paper's table as printed (every tied minimum bold).
pub fn paper_markdown(t: &PaperTable) -> String {
    let mut out = String::new();
    let _ = write!(out, "| d_i | T |");
    for j in 0..8 {
        let _ = write!(out, " d{j} |");
    }
    let _ = writeln!(out, " localized |");
    let _ = write!(out, "|---|---|");
    for _ in 0..8 {
        let _ = write!(out, "---:|");
    }
    let _ = writeln!(out, "---|");
    for r in t.rows {
        let minima = r.minima();
        let _ = write!(out, "| {} | {} |", r.disk, r.trial);
        for (j, v) in r.smd_mm.iter().enumerate() {
            let _ = write!(out, " {} |", cell(Some(*v), minima.contains(&j)));
        }
        let tie = if minima.len() > 1 {
            " (tie as printed)"
        } else {
            ""
        };
        let _ = writeln!(out, " d{}{tie} |", r.localized());
    }
    out
}

/// "5 rows: 5 detected, 3 exact, 5 within ±1 disk, mean |error| 0.40 disks = 5.7 % of L".
pub fn summary_line(s: &TableSummary) -> String {
    let err = match (s.mean_abs_error_disks, s.mean_abs_error_pct_of_l) {
        (Some(d), Some(p)) => format!(
            "mean |error| {d:.2} disks = {p:.1} % of L (worst {} disk(s))",
            s.worst_abs_error_disks.unwrap_or(0)
        ),
        _ => "no localization to score".to_string(),
    };
    format!(
        "{} rows: {} detected, {} exact, {} within ±1 disk; {err}",
        s.rows, s.detected, s.exact, s.within_one
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_summary_counts_exact_within_one_and_the_mean_error() {
        let s = summarize(
            2,
            7,
            &[
                (Some(3), Some(3)),
                (Some(3), Some(4)),
                (Some(3), Some(6)),
                (Some(3), None),
            ],
        );
        assert_eq!((s.rows, s.detected, s.exact, s.within_one), (4, 3, 1, 2));
        assert!((s.mean_abs_error_disks.unwrap() - 4.0 / 3.0).abs() < 1e-12);
        assert!((s.mean_abs_error_pct_of_l.unwrap() - 100.0 * 4.0 / 21.0).abs() < 1e-9);
        assert_eq!(s.worst_abs_error_disks, Some(3));
    }

    #[test]
    fn the_papers_tables_are_within_one_disk_in_49_of_50_rows() {
        let within: usize = super::super::paper::TABLES
            .iter()
            .map(|t| paper_summary(t).within_one)
            .sum();
        let rows: usize = super::super::paper::TABLES
            .iter()
            .map(|t| t.rows.len())
            .sum();
        assert_eq!((within, rows), (49, 50));
    }
}
