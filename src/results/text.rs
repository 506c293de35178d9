//! The readable report of a results document: per segment, detection, window, localization and
//! the candidate row, as in the paper's Tables III–V.

use std::fmt::Write as _;

use super::document::Results;
use crate::localize::{Aggregate, Localization};

impl Results {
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
        // The paper's method names μ and ε; another method's score and threshold are in its
        // own units, printed as they are.
        let paper = self.pipeline.as_ref();
        match paper {
            Some(p) => {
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
            }
            None => {
                let _ = writeln!(out, "method {}", self.method.label);
            }
        }
        for s in &self.segments {
            let eps = match (paper, s.epsilon_m) {
                (Some(_), Some(e)) => format!("ε {:.1} mm", e * 1e3),
                (None, Some(e)) => format!("threshold {e}"),
                (_, None) => "no threshold".to_string(),
            };
            if !s.monitored {
                let _ = writeln!(
                    out,
                    "segment {}: not monitored (its base or end disk has no sensor)",
                    s.segment
                );
                continue;
            }
            let peak = match (paper, s.max_gated_smd_m) {
                (_, None) => "no gated sample".to_string(),
                (Some(_), Some(m)) => format!("max μ {:.1} mm", m * 1e3),
                (None, Some(m)) => format!("max score {m:.4}"),
            };
            match (s.window_start_s, s.detected_at_s) {
                (Some(w), Some(d)) => {
                    let _ = writeln!(
                        out,
                        "segment {}: DETECTED at {d:.3} s (window from {w:.3} s; {eps}, {peak})",
                        s.segment
                    );
                }
                _ => {
                    let _ = writeln!(out, "segment {}: no detection ({eps}, {peak})", s.segment);
                }
            }
            if !s.unmonitored_s.is_empty() {
                let spans: Vec<String> = s
                    .unmonitored_s
                    .iter()
                    .map(|[a, b]| format!("{a:.3}–{b:.3} s"))
                    .collect();
                let _ = writeln!(
                    out,
                    "  not monitored during {} (a sensor fault)",
                    spans.join(", ")
                );
            }
            if let Some(loc) = &s.localization {
                let _ = writeln!(
                    out,
                    "  localized at disk {} (σ = {:.1} mm)",
                    loc.disk,
                    loc.sigma_m * 1e3
                );
                out.push_str(&candidate_table(loc));
            } else if let Some(b) = &s.pending_localization {
                let _ = writeln!(
                    out,
                    "  not localized: the run ended while its evidence was gathering; so far \
                     most likely disk {}{}",
                    b.disk,
                    b.probability
                        .map_or(String::new(), |p| format!(" (probability {p:.2})"))
                );
                out.push_str(&candidate_table(b));
            }
        }
        for f in &self.sensor_faults {
            let _ = writeln!(
                out,
                "sensor fault at {:.3} s (not a contact): {}; sensor(s) {:?} masked {}",
                f.detected_s,
                f.cause,
                f.sensors,
                f.resumed_s
                    .map_or("to the end".to_string(), |r| format!("until {r:.3} s"))
            );
        }
        let _ = writeln!(out, "reading: {}", self.reading.text);
        out
    }
}

/// The candidates d_0 … d_N as two aligned rows, the minimum in brackets (Algorithm 2's); or
/// a posterior over no contact (where weighed) and d_1 … d_N, the answer in brackets, and the
/// force (a localizer that keeps them); nothing for a localizer that gives neither.
pub fn candidate_table(loc: &Localization) -> String {
    let mut head = String::from("  disk     ");
    if loc.candidates.is_empty() {
        if loc.posterior.is_empty() {
            return String::new();
        }
        let mut row = String::from("  P        ");
        if let Some(p) = loc.no_contact {
            let _ = write!(head, "{:>8}", "none");
            let _ = write!(row, "{:>8}", format!("{p:.2}"));
        }
        for (i, p) in loc.posterior.iter().enumerate() {
            let cell = if i + 1 == loc.disk {
                format!("[{p:.2}]")
            } else {
                format!("{p:.2}")
            };
            let _ = write!(head, "{:>8}", format!("d{}", i + 1));
            let _ = write!(row, "{cell:>8}");
        }
        let force = loc.force_n.map_or(String::new(), |f| {
            let norm = f.iter().map(|x| x * x).sum::<f64>().sqrt();
            format!("  force {norm:.3} N\n")
        });
        return format!("{head}\n{row}\n{force}{}", arm_line(&loc.segment_posterior));
    }
    let mut row = String::from("  SMD [mm] ");
    for c in &loc.candidates {
        let cell = match c.score(loc.aggregate.unwrap_or_default()) {
            Some(v) if c.disk == loc.disk => format!("[{:.1}]", v * 1e3),
            Some(v) => format!("{:.1}", v * 1e3),
            None => "-".to_string(),
        };
        let _ = write!(head, "{:>8}", format!("d{}", c.disk));
        let _ = write!(row, "{cell:>8}");
    }
    format!("{head}\n{row}\n")
}

/// The arm's posterior (no contact, then each segment), the likeliest in brackets; empty
/// without one.
fn arm_line(segment_posterior: &[f64]) -> String {
    let Some(best) = (0..segment_posterior.len())
        .max_by(|a, b| segment_posterior[*a].total_cmp(&segment_posterior[*b]))
    else {
        return String::new();
    };
    let cells: Vec<String> = segment_posterior
        .iter()
        .enumerate()
        .map(|(m, p)| {
            let name = if m == 0 {
                "none".to_string()
            } else {
                format!("seg {m}")
            };
            if m == best {
                format!("{name} [{p:.2}]")
            } else {
                format!("{name} {p:.2}")
            }
        })
        .collect();
    format!("  arm: {}\n", cells.join(" · "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_posterior_is_printed_with_its_answer_in_brackets_and_the_force() {
        let loc = Localization {
            posterior: vec![0.1, 0.6, 0.2],
            probability: Some(0.6),
            no_contact: Some(0.1),
            force_n: Some([0.3, 0.0, 0.4]),
            ..Localization::at_disk(2, 0.01)
        };
        let text = candidate_table(&loc);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3, "{text}");
        assert!(
            lines[0].contains("none") && lines[0].contains("d1") && lines[0].contains("d3"),
            "{text}"
        );
        assert!(
            lines[1].contains("[0.60]") && lines[1].contains("0.10"),
            "{text}"
        );
        assert!(lines[2].contains("force 0.500 N"), "{text}");
        assert_eq!(candidate_table(&Localization::at_disk(2, 0.01)), "");
        let arm = Localization {
            segment_posterior: vec![0.1, 0.2, 0.7],
            ..loc
        };
        let text = candidate_table(&arm);
        assert!(
            text.lines()
                .nth(3)
                .is_some_and(|l| l.contains("none 0.10") && l.contains("seg 2 [0.70]")),
            "{text}"
        );
    }
}
