//! The paper's numbers, transcribed from seed 000 (Bajo & Simaan 2012, Section VIII): Tables
//! III–V as printed (mm), the detection instants its text gives for Figs 7–11, and the 0.07 s
//! spread of Fig 11. Nothing here is measured by axode.

/// One row of Tables III–V: the disk the obstacle was adjusted to, the trial, and the mean SMD
/// of each candidate d_0 … d_7 as printed, mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperRow {
    pub disk: usize,
    pub trial: usize,
    pub smd_mm: [f64; 8],
}

/// A localization table of the paper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperTable {
    /// "III", "IV", "V".
    pub number: &'static str,
    pub segment: usize,
    /// N_k of Table II (the printed tables have eight columns d_0 … d_7 for every segment, also
    /// for segment 3 whose Table II lists six disks).
    pub disks: usize,
    pub length_mm: f64,
    pub rows: &'static [PaperRow],
}

const fn row(disk: usize, trial: usize, smd_mm: [f64; 8]) -> PaperRow {
    PaperRow {
        disk,
        trial,
        smd_mm,
    }
}

/// Table III: contact estimation along the first segment.
pub const TABLE_III: PaperTable = PaperTable {
    number: "III",
    segment: 1,
    disks: 7,
    length_mm: 50.0,
    rows: &[
        row(3, 1, [9.2, 6.0, 3.4, 3.6, 6.3, 9.6, 13.0, 16.5]),
        row(3, 2, [7.7, 4.7, 3.0, 4.7, 7.8, 11.1, 14.6, 18.0]),
        row(3, 3, [9.8, 6.4, 3.5, 2.9, 5.4, 8.7, 12.2, 15.7]),
        row(3, 4, [9.8, 6.6, 4.1, 3.9, 6.2, 9.4, 12.7, 16.1]),
        row(3, 5, [10.4, 7.1, 4.2, 3.2, 5.3, 8.4, 11.8, 15.2]),
        row(4, 1, [11.7, 8.4, 5.6, 4.1, 5.2, 7.9, 11.1, 14.5]),
        row(4, 2, [11.9, 8.7, 6.0, 4.5, 5.4, 8.0, 11.0, 14.4]),
        row(4, 3, [11.7, 8.6, 6.0, 4.6, 5.7, 8.3, 11.4, 14.7]),
        row(4, 4, [11.7, 8.5, 5.7, 4.7, 5.2, 7.9, 11.1, 14.4]),
        row(4, 5, [11.3, 8.1, 5.2, 3.7, 5.1, 7.9, 11.2, 14.6]),
        row(5, 1, [14.6, 11.3, 8.2, 5.4, 3.8, 5.0, 7.7, 10.8]),
        row(5, 2, [15.0, 11.6, 8.3, 5.3, 3.1, 4.0, 6.9, 10.1]),
        row(5, 3, [15.6, 12.4, 9.2, 6.3, 4.3, 4.7, 7.0, 10.0]),
        row(5, 4, [16.2, 12.9, 9.7, 7.1, 5.3, 5.4, 7.4, 10.2]),
        row(5, 5, [15.6, 12.5, 9.7, 7.5, 6.4, 7.1, 9.1, 11.8]),
    ],
};

/// Table IV: contact estimation along the second segment.
pub const TABLE_IV: PaperTable = PaperTable {
    number: "IV",
    segment: 2,
    disks: 7,
    length_mm: 50.0,
    rows: &[
        row(2, 1, [7.0, 5.8, 6.3, 8.4, 11.0, 14.1, 17.2, 20.4]),
        row(2, 2, [5.9, 4.7, 5.7, 8.1, 11.1, 14.3, 17.6, 20.9]),
        row(2, 3, [6.3, 4.5, 5.0, 7.4, 10.4, 13.7, 17.0, 20.4]),
        row(2, 4, [7.8, 6.5, 6.7, 8.4, 10.9, 13.8, 16.9, 20.0]),
        row(2, 5, [6.1, 3.9, 4.1, 6.7, 9.8, 13.1, 16.5, 19.9]),
        row(3, 1, [11.8, 10.4, 9.9, 10.5, 12.0, 14.0, 16.5, 19.3]),
        row(3, 2, [13.1, 11.2, 10.0, 9.7, 10.6, 12.3, 14.6, 17.2]),
        row(3, 3, [13.2, 11.3, 10.1, 9.9, 10.7, 12.3, 14.7, 17.3]),
        row(3, 4, [13.0, 11.0, 9.6, 9.2, 10.0, 11.7, 14.1, 16.8]),
        row(3, 5, [13.1, 11.1, 9.8, 9.5, 10.4, 12.1, 14.4, 17.1]),
        row(4, 1, [18.1, 15.8, 13.8, 12.4, 11.7, 11.9, 13.0, 14.8]),
        row(4, 2, [17.9, 15.4, 13.3, 11.8, 10.9, 11.1, 12.2, 14.0]),
        row(4, 3, [17.6, 15.2, 13.2, 11.7, 11.1, 11.4, 12.6, 14.4]),
        row(4, 4, [18.7, 16.3, 14.2, 12.6, 11.6, 11.6, 12.4, 14.0]),
        row(4, 5, [17.8, 15.2, 13.2, 11.6, 10.9, 11.1, 12.2, 14.1]),
        row(5, 1, [20.3, 17.1, 13.9, 10.7, 7.8, 5.6, 5.1, 6.7]),
        row(5, 2, [22.2, 19.2, 16.4, 13.7, 11.4, 9.7, 9.0, 9.5]),
        row(5, 3, [21.6, 18.7, 16.0, 13.5, 11.4, 10.0, 9.6, 10.4]),
        row(5, 4, [22.0, 19.0, 16.3, 13.7, 11.5, 10.0, 9.5, 10.1]),
        row(5, 5, [21.0, 18.1, 15.3, 12.7, 10.5, 9.1, 8.9, 9.9]),
    ],
};

/// Table V: contact estimation along the third segment.
pub const TABLE_V: PaperTable = PaperTable {
    number: "V",
    segment: 3,
    disks: 6,
    length_mm: 45.0,
    rows: &[
        row(2, 1, [7.6, 5.1, 3.8, 4.8, 7.3, 10.1, 13.2, 16.2]),
        row(2, 2, [8.7, 7.3, 7.0, 8.1, 10.0, 12.5, 15.2, 18.0]),
        row(2, 3, [5.1, 3.4, 4.2, 6.7, 9.7, 12.7, 15.8, 18.9]),
        row(2, 4, [5.3, 4.4, 5.5, 7.9, 10.7, 13.6, 16.6, 19.7]),
        row(2, 5, [7.2, 6.7, 7.4, 9.3, 11.7, 14.4, 17.2, 20.1]),
        row(3, 1, [12.2, 9.4, 6.9, 5.1, 4.9, 6.6, 9.0, 11.8]),
        row(3, 2, [15.7, 13.2, 10.9, 9.0, 8.0, 8.1, 9.2, 11.1]),
        row(3, 3, [14.8, 12.6, 10.7, 9.4, 9.0, 9.6, 11.0, 13.0]),
        row(3, 4, [15.3, 12.4, 9.6, 7.0, 5.2, 5.0, 6.5, 8.9]),
        row(3, 5, [15.1, 12.6, 9.3, 6.4, 5.8, 6.2, 7.1, 11.2]),
        row(4, 1, [12.0, 10.2, 9.1, 9.0, 9.8, 11.4, 13.6, 16.0]),
        row(4, 2, [14.5, 11.8, 9.3, 7.2, 6.0, 6.3, 7.9, 10.3]),
        row(4, 3, [12.6, 10.7, 9.5, 9.0, 9.5, 10.9, 12.9, 15.2]),
        row(4, 4, [13.6, 10.9, 8.6, 6.9, 6.3, 7.1, 9.0, 11.4]),
        row(4, 5, [11.6, 9.6, 7.6, 6.8, 7.3, 8.9, 11.1, 13.6]),
    ],
};

/// The three tables in segment order.
pub const TABLES: [PaperTable; 3] = [TABLE_III, TABLE_IV, TABLE_V];

/// The paper's table for segment k, if it printed one.
pub fn table_for_segment(segment: usize) -> Option<&'static PaperTable> {
    TABLES.iter().find(|t| t.segment == segment)
}

impl PaperRow {
    /// The columns holding the row's smallest value as printed (several on a tie at 0.1 mm).
    pub fn minima(&self) -> Vec<usize> {
        let min = self.smd_mm.iter().cloned().fold(f64::INFINITY, f64::min);
        (0..self.smd_mm.len())
            .filter(|&j| self.smd_mm[j] == min)
            .collect()
    }

    /// The localized disk as the paper's gray cell: the row minimum; on a printed tie, the tied
    /// column nearest the disk in contact (the paper's counts — "the fourth disk is
    /// successfully identified five out of five times" — resolve its one tie that way).
    pub fn localized(&self) -> usize {
        let m = self.minima();
        *m.iter()
            .min_by_key(|&&j| j.abs_diff(self.disk))
            .expect("eight columns")
    }
}

/// What the paper's text says about one of Figs 7–11 (times on the experiment's clock, s; the
/// clock's origin and the motion's start are not printed, so only orders and differences of
/// these instants compare with a run).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PaperFigure {
    pub figure: &'static str,
    pub scenario: &'static str,
    /// The constrained segments.
    pub constrained: &'static [usize],
    /// (segment, approximate detection instant) in the order the paper reports detections.
    pub detections: &'static [(usize, f64)],
    /// (segment, approximate instant μ_k first rose above ε_k), where the text gives one.
    pub threshold_crossings: &'static [(usize, f64)],
    /// Segments the paper shows affected by the contact, which may detect after the
    /// detections above without contradicting it (the proximal segments of Figs 8–9, A3).
    pub may_also_detect: &'static [usize],
    /// The account, close to the paper's words.
    pub account: &'static str,
}

pub const FIG_7: PaperFigure = PaperFigure {
    figure: "Fig. 7",
    scenario: "single-seg1",
    constrained: &[1],
    // 15.5 s: the text's 15 s crossing plus its 0.5 s window (the text gives no other).
    detections: &[(1, 15.5)],
    threshold_crossings: &[(1, 15.0)],
    may_also_detect: &[],
    account: "μ₁ rises above ε₁ at about t = 15 s and the collision is triggered after the \
              0.5 s detection window; μ₂ and μ₃ are not affected.",
};

pub const FIG_8: PaperFigure = PaperFigure {
    figure: "Fig. 8",
    scenario: "single-seg2",
    constrained: &[2],
    detections: &[(2, 14.9)],
    threshold_crossings: &[(1, 14.8)],
    may_also_detect: &[1],
    account: "segment 2 detects at about t = 14.9 s after the 0.5 s window; μ₁ is also affected \
              and rises above ε₁ at about 14.8 s, so segment 1 can detect only after segment 2 \
              (distal first, then proximal: one contact, at segment 2); μ₃ is unaffected.",
};

pub const FIG_9: PaperFigure = PaperFigure {
    figure: "Fig. 9",
    scenario: "single-seg3",
    constrained: &[3],
    detections: &[(3, 14.95)],
    threshold_crossings: &[],
    may_also_detect: &[1, 2],
    account: "segment 3 detects at t = 14.95 s; μ₁ and μ₂ of the two proximal segments are also \
              affected.",
};

pub const FIG_10: PaperFigure = PaperFigure {
    figure: "Fig. 10",
    scenario: "multi-seg1-seg2",
    constrained: &[1, 2],
    detections: &[(1, 14.2), (2, 15.0)],
    threshold_crossings: &[],
    may_also_detect: &[],
    account: "with the constrained segment stopped on detection, segment 1 detects at about \
              t = 14.2 s (its window starts as soon as detection is enabled) and segment 2 at \
              about 15 s: proximal first, then distal, which reads as two contacts; μ₃ is not \
              affected and segment 3 does not detect.",
};

pub const FIG_11: PaperFigure = PaperFigure {
    figure: "Fig. 11",
    scenario: "repeatability-seg2",
    constrained: &[2],
    detections: &[],
    threshold_crossings: &[],
    may_also_detect: &[],
    account: "ten impacts of segment 2 on a silicone-covered carbon-fibre tube; the instant of \
              collision varies by only 0.07 s.",
};

impl PaperFigure {
    /// Whether a detection order agrees with this figure: it starts with the paper's
    /// detections in the paper's order, and whatever detects after them is among the segments
    /// the paper shows affected.
    pub fn agrees_with(&self, order: &[usize]) -> bool {
        let n = self.detections.len();
        order.len() >= n
            && order[..n]
                .iter()
                .zip(self.detections)
                .all(|(a, (b, _))| a == b)
            && order[n..].iter().all(|k| self.may_also_detect.contains(k))
    }
}

/// Fig 11's spread of the detection instants over ten trials, s.
pub const FIG_11_SPREAD_S: f64 = 0.07;
/// Fig 11's number of trials.
pub const FIG_11_TRIALS: usize = 10;

/// Figs 7–10 in order.
pub const SMD_FIGURES: [PaperFigure; 4] = [FIG_7, FIG_8, FIG_9, FIG_10];

/// The abstract's headline: localization "with an accuracy better than 20 % of the segment
/// nominal length".
pub const HEADLINE_ERROR_FRACTION_OF_L: f64 = 0.20;

/// Section VIII's trajectory, defined once beside the quintic that follows it.
pub use crate::synth::{
    PAPER_DURATION_S as TRAJECTORY_DURATION_S, PAPER_PSI_END_DEG as PSI_END_DEG,
    PAPER_PSI_START_DEG as PSI_START_DEG,
};

/// Table II's thresholds, mm (the robot file carries them; repeated here for the report).
pub const EPSILON_MM: [f64; 3] = [10.0, 8.0, 8.0];
/// Table II's ζ, rad/s.
pub const ZETA_RAD_S: f64 = 0.1;

/// Fig 4's caption and text.
pub const FIG_4_ACCOUNT: &str = "an unconstrained segment follows a quintic in configuration \
    space: (a) with a perfect sensor its ISAs form a compact axode, dashed where ‖ω‖ < 0.1 rad/s \
    (the start and end of the motion); (b) with white Gaussian noise on the end disk's pose and \
    twist, the screw of motion loses any physical significance when the noise is comparable \
    with the velocities.";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tables_have_five_trials_per_disk_and_the_printed_hit_counts() {
        for t in TABLES {
            for d in t.rows.iter().map(|r| r.disk) {
                assert_eq!(t.rows.iter().filter(|r| r.disk == d).count(), 5);
            }
        }
        // The paper's text: Table IV identifies disk 3 four times and disk 4 five times.
        let exact = |t: &PaperTable, d: usize| {
            t.rows
                .iter()
                .filter(|r| r.disk == d && r.localized() == d)
                .count()
        };
        assert_eq!(exact(&TABLE_IV, 3), 4);
        assert_eq!(exact(&TABLE_IV, 4), 5);
        // docs/scenarios.md read Table V's disk 3 as 0 exact.
        assert_eq!(exact(&TABLE_V, 3), 0);
    }

    #[test]
    fn a_detection_order_agrees_when_it_starts_with_the_papers_and_adds_only_affected_ones() {
        assert!(FIG_8.agrees_with(&[2]));
        assert!(FIG_8.agrees_with(&[2, 1]));
        assert!(!FIG_8.agrees_with(&[1, 2]));
        assert!(!FIG_8.agrees_with(&[2, 3]));
        assert!(FIG_10.agrees_with(&[1, 2]));
        assert!(!FIG_10.agrees_with(&[1]));
        assert!(!FIG_10.agrees_with(&[1, 2, 3]));
        assert!(!FIG_7.agrees_with(&[]));
    }
}
