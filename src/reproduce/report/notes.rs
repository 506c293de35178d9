//! The differences from the paper that a figure or a table shows, found in the numbers: each
//! note is a fact with its numbers, and `templates/notes.md` says it. A note exists only where
//! the data has it; an explanation it carries is given only where the data supports it (the
//! flags below).

use super::super::a3a4::{A3A4Row, A4Verdict, Instant, A3_MOVED_DEG};
use super::super::paper::{PaperFigure, PaperTable};
use super::super::runs::Runs;
use super::super::tables::OurTable;
use super::FigureSummary;
use crate::scenario::{ObstacleSpec, Reaction};
use serde::Serialize;

/// A difference between one of Figs 7–10 and its run.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum SmdNote {
    /// A segment the paper shows detecting does not.
    NotDetected {
        segment: usize,
        epsilon_mm: f64,
        max_gated_mu_mm: Option<f64>,
        /// μ_k rose above ε_k (but never for a whole window).
        rose_above: bool,
        why: Untouched,
    },
    /// Another segment detects before the paper's first.
    FirstDiffers {
        first: usize,
        paper_first: usize,
        first_at_s: Option<f64>,
        /// How long before the paper's first segment, s.
        lead_s: Option<f64>,
        touched: bool,
        /// The A3 measure of the paper's first segment, when ours is proximal to it.
        a3: Option<A3Move>,
    },
    /// A segment detects that the paper's figure does not show detecting.
    ExtraDetection {
        segment: usize,
        at_s: Option<f64>,
        touched: bool,
        /// The pipeline reads it as affected by a distal contact.
        read_as_affected: bool,
    },
    /// The localized disk is not the touched one.
    Mislocalized {
        segment: usize,
        localized: usize,
        disk: usize,
        offset: i64,
        a4: Option<A4Move>,
    },
    /// The detecting window opened before the first true contact.
    EarlyWindow {
        segment: usize,
        window_start_s: f64,
        lead_s: f64,
    },
    /// Between the paper's first two detections.
    Interval {
        first: usize,
        second: usize,
        paper_s: f64,
        ours_s: f64,
    },
}

/// Why a segment that the paper shows detecting did not.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Untouched {
    /// It was touched, at `disk` of `disks`; `near_base`: in the proximal half, where the end
    /// disk's screw axis changes least.
    Touched {
        disk: usize,
        disks: usize,
        near_base: bool,
    },
    /// A reaction froze another segment before the instant the rod was placed for.
    Frozen {
        reaction: &'static str,
        by: usize,
        frozen_at_s: f64,
        planned_at_s: f64,
    },
    /// The simulator saw no contact on it.
    NoContact,
}

/// How a distal contact moved the proximal segments (A3), from the A3/A4 table.
#[derive(Debug, Clone, Serialize)]
pub struct A3Move {
    pub proximal_segments_max_deg: Option<f64>,
    pub t1_s: f64,
    pub base_off_free_mm: Option<f64>,
    pub base_off_free_deg: Option<f64>,
    /// Over the threshold at which a proximal segment counts as moved: the explanation (the
    /// arm is laterally soft) applies.
    pub moved: bool,
}

/// How the constrained part of a segment moved after contact (A4), from the A3/A4 table.
#[derive(Debug, Clone, Serialize)]
pub struct A4Move {
    pub proximal_moved_mean_deg: Option<f64>,
    pub proximal_pct_of_free: Option<f64>,
    pub disk_moved_mm: f64,
    pub disk_turned_deg: f64,
}

fn a3a4_at<'a>(rows: &'a [A3A4Row], scene: &str, k: usize, at: Instant) -> Option<&'a A3A4Row> {
    rows.iter()
        .find(|r| r.scene == scene && r.segment == k && r.instant == at)
}

/// At detection, else at the end of the motion.
fn a3a4_of<'a>(rows: &'a [A3A4Row], scene: &str, k: usize) -> Option<&'a A3A4Row> {
    a3a4_at(rows, scene, k, Instant::AtDetection)
        .or_else(|| a3a4_at(rows, scene, k, Instant::EndOfMotion))
}

/// Why segment k of `scene`, at which the scene may aim a rod, was never touched.
fn untouched(runs: &Runs, scene: &str, k: usize) -> Untouched {
    let s = &runs.scenes[scene];
    let Some(run) = runs.first(scene) else {
        return Untouched::NoContact;
    };
    let planned = s.obstacles.iter().find_map(|o| match o {
        ObstacleSpec::Hit { segment, at_s, .. } if *segment == k => Some(*at_s),
        _ => None,
    });
    let frozen = run
        .trial
        .results
        .segments
        .iter()
        .filter_map(|sg| sg.detected_at_s.map(|t| (t, sg.segment)))
        .min_by(|a, b| a.0.total_cmp(&b.0));
    match (s.reaction, planned, frozen) {
        (Reaction::None, _, _) => Untouched::NoContact,
        (reaction, Some(at), Some((t, by))) if t < at => Untouched::Frozen {
            reaction: match reaction {
                Reaction::StopSegment => "stop-segment",
                _ => "hold-all",
            },
            by,
            frozen_at_s: t,
            planned_at_s: at,
        },
        _ => Untouched::NoContact,
    }
}

/// The disks of segment k in the recorded trace of trial 0 of `scene`.
fn disks_of(runs: &Runs, scene: &str, k: usize) -> usize {
    runs.first(scene)
        .and_then(|r| r.trace.as_ref())
        .and_then(|t| t.snapshots.first())
        .and_then(|s| s.disks.get(k - 1))
        .map_or(0, |d| d.len().saturating_sub(1))
}

/// The segments of the paper's order that do not detect here.
fn not_detected(f: &FigureSummary, paper_order: &[usize], runs: &Runs) -> Vec<SmdNote> {
    paper_order
        .iter()
        .filter_map(|&k| {
            let sg = f.segments.iter().find(|s| s.segment == k)?;
            if sg.detected_s.is_some() {
                return None;
            }
            let why = match sg.contact_disk {
                Some(disk) => {
                    let disks = disks_of(runs, &f.scenario, k);
                    Untouched::Touched {
                        disk,
                        disks,
                        near_base: 2 * disk <= disks,
                    }
                }
                None => untouched(runs, &f.scenario, k),
            };
            Some(SmdNote::NotDetected {
                segment: k,
                epsilon_mm: sg.epsilon_mm,
                max_gated_mu_mm: sg.max_gated_mu_mm,
                rose_above: sg.max_gated_mu_mm.is_some_and(|m| m > sg.epsilon_mm),
                why,
            })
        })
        .collect()
}

/// Another segment detects before the paper's first.
fn first_differs(f: &FigureSummary, paper_order: &[usize], rows: &[A3A4Row]) -> Option<SmdNote> {
    let (&first, &paper_first) = (f.detection_order.first()?, paper_order.first()?);
    if first == paper_first {
        return None;
    }
    let seg = |k: usize| f.segments.iter().find(|s| s.segment == k);
    let t_first = seg(first).and_then(|s| s.detected_available_s);
    let t_paper = seg(paper_first).and_then(|s| s.detected_available_s);
    let a3 = (first < paper_first)
        .then(|| a3a4_of(rows, &f.scenario, paper_first))
        .flatten()
        .map(|r| A3Move {
            proximal_segments_max_deg: r.proximal_segments_max_deg,
            t1_s: r.t1_s,
            base_off_free_mm: r.base_off_free_mm,
            base_off_free_deg: r.base_off_free_deg,
            moved: r
                .proximal_segments_max_deg
                .is_some_and(|m| m > A3_MOVED_DEG),
        });
    Some(SmdNote::FirstDiffers {
        first,
        paper_first,
        first_at_s: t_first,
        lead_s: t_first.zip(t_paper).map(|(a, b)| b - a),
        touched: seg(first).is_some_and(|s| s.first_contact_s.is_some()),
        a3,
    })
}

/// The notes of one of Figs 7–10, in the order the report gives them.
pub fn smd_notes(
    f: &FigureSummary,
    pf: &PaperFigure,
    runs: &Runs,
    rows: &[A3A4Row],
) -> Vec<SmdNote> {
    let paper_order: Vec<usize> = pf.detections.iter().map(|d| d.0).collect();
    let seg = |k: usize| f.segments.iter().find(|s| s.segment == k);
    let mut notes = not_detected(f, &paper_order, runs);
    notes.extend(first_differs(f, &paper_order, rows));
    for &k in &f.detection_order {
        if paper_order.contains(&k) || pf.may_also_detect.contains(&k) {
            continue;
        }
        let affected = runs.first(&f.scenario).is_some_and(|r| {
            r.trial
                .results
                .reading
                .affected
                .iter()
                .any(|a| a.segment == k)
        });
        notes.push(SmdNote::ExtraDetection {
            segment: k,
            at_s: seg(k).and_then(|s| s.detected_available_s),
            touched: seg(k).is_some_and(|s| s.first_contact_s.is_some()),
            read_as_affected: affected,
        });
    }
    for sg in &f.segments {
        let (Some(l), Some(d)) = (sg.localized_disk, sg.contact_disk) else {
            continue;
        };
        if l != d {
            notes.push(SmdNote::Mislocalized {
                segment: sg.segment,
                localized: l,
                disk: d,
                offset: l as i64 - d as i64,
                a4: a3a4_at(rows, &f.scenario, sg.segment, Instant::AtDetection).map(|r| A4Move {
                    proximal_moved_mean_deg: r.proximal_moved_mean_deg,
                    proximal_pct_of_free: r.proximal_fraction_of_free.map(|x| 100.0 * x),
                    disk_moved_mm: r.disk_moved_mm,
                    disk_turned_deg: r.disk_turned_deg,
                }),
            });
        }
    }
    for sg in &f.segments {
        if let (Some(w), Some(c)) = (sg.window_start_s, sg.first_contact_s) {
            if w < c {
                notes.push(SmdNote::EarlyWindow {
                    segment: sg.segment,
                    window_start_s: w,
                    lead_s: c - w,
                });
            }
        }
    }
    if let [(k, t_paper), (k2, t2_paper), ..] = pf.detections {
        let at = |k: usize| seg(k).and_then(|s| s.detected_available_s);
        if let (Some(t), Some(t2)) = (at(*k), at(*k2)) {
            notes.push(SmdNote::Interval {
                first: *k,
                second: *k2,
                paper_s: t2_paper - t_paper,
                ours_s: t2 - t,
            });
        }
    }
    notes
}

/// A difference between one of Tables III–V and ours.
#[derive(Debug, Clone, Serialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum TableNote {
    /// The constrained disks differ.
    Disks { paper: Vec<usize>, ours: Vec<usize> },
    /// Some trials did not detect.
    Undetected {
        count: usize,
        rows: usize,
        segment: usize,
        epsilon_mm: f64,
        peak_mm: Option<f64>,
        rose_above: bool,
    },
    /// Some detected rows are more than one disk off.
    OffByMore {
        count: usize,
        detected: usize,
        segment: usize,
        localized: Vec<usize>,
        /// An A3/A4 measure of these scenes finds A4 partly or not holding: the error is put
        /// down to the departure from A4's model.
        a4_departs: bool,
        scenes: Vec<SceneA4>,
    },
    /// A proximal segment detected first in some rows.
    ProximalFirst { rows: usize, segment: usize },
    /// Several rows of one scene without reaction: the same motion, other noise.
    NoiseOnly,
}

/// A localize scene's A4 measure.
#[derive(Debug, Clone, Serialize)]
pub struct SceneA4 {
    pub scene: String,
    pub t1_s: f64,
    pub proximal_pct_of_free: Option<f64>,
    pub distal_extra_mean_deg: Option<f64>,
    pub distal_a4_expected_deg: Option<f64>,
    pub disk_moved_mm: f64,
    pub disk_turned_deg: f64,
    pub verdict: A4Verdict,
}

fn off_by_more(pt: &PaperTable, t: &OurTable, rows: &[A3A4Row]) -> Vec<TableNote> {
    let s = &t.summary;
    if s.detected == 0 || s.within_one >= s.detected {
        return Vec::new();
    }
    let mut seen: Vec<&str> = Vec::new();
    let mut scenes = Vec::new();
    for r in &t.rows {
        if seen.contains(&r.scene.as_str()) {
            continue;
        }
        seen.push(&r.scene);
        if let Some(a) = a3a4_of(rows, &r.scene, pt.segment) {
            scenes.push(SceneA4 {
                scene: r.scene.clone(),
                t1_s: a.t1_s,
                proximal_pct_of_free: a.proximal_fraction_of_free.map(|x| 100.0 * x),
                distal_extra_mean_deg: a.distal_extra_mean_deg,
                distal_a4_expected_deg: a.distal_a4_expected_deg,
                disk_moved_mm: a.disk_moved_mm,
                disk_turned_deg: a.disk_turned_deg,
                verdict: a.a4(),
            });
        }
    }
    let mut notes = vec![TableNote::OffByMore {
        count: s.detected - s.within_one,
        detected: s.detected,
        segment: pt.segment,
        localized: t.rows.iter().filter_map(|r| r.localized_disk).collect(),
        a4_departs: scenes
            .iter()
            .any(|a| matches!(a.verdict, A4Verdict::Partly | A4Verdict::Fails)),
        scenes,
    }];
    let before = t
        .rows
        .iter()
        .filter(|r| !r.detected_before.is_empty())
        .count();
    if before > 0 {
        notes.push(TableNote::ProximalFirst {
            rows: before,
            segment: pt.segment,
        });
    }
    notes
}

/// The notes of one of Tables III–V against ours.
pub fn table_notes(pt: &PaperTable, t: &OurTable, runs: &Runs, rows: &[A3A4Row]) -> Vec<TableNote> {
    let mut notes = Vec::new();
    let mut paper_disks: Vec<usize> = pt.rows.iter().map(|r| r.disk).collect();
    paper_disks.dedup();
    let mut our_disks: Vec<usize> = t.rows.iter().filter_map(|r| r.truth()).collect();
    our_disks.sort();
    our_disks.dedup();
    if paper_disks != our_disks {
        notes.push(TableNote::Disks {
            paper: paper_disks,
            ours: our_disks,
        });
    }
    let undetected: Vec<_> = t.rows.iter().filter(|r| !r.detected).collect();
    if !undetected.is_empty() {
        let peak = undetected
            .iter()
            .filter_map(|r| r.max_gated_mu_mm)
            .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
        let epsilon_mm = t.rows[0].epsilon_mm;
        notes.push(TableNote::Undetected {
            count: undetected.len(),
            rows: t.rows.len(),
            segment: pt.segment,
            epsilon_mm,
            peak_mm: peak,
            rose_above: peak.is_some_and(|p| p > epsilon_mm),
        });
    }
    notes.extend(off_by_more(pt, t, rows));
    let repeated = t.rows.windows(2).any(|w| w[0].scene == w[1].scene);
    let without_reaction = t
        .rows
        .iter()
        .all(|r| runs.scenes[&r.scene].reaction == Reaction::None);
    if repeated && without_reaction {
        notes.push(TableNote::NoiseOnly);
    }
    notes
}
