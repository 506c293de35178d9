//! The paper's reading of the detection order (Section VIII-B).

use super::SegmentOutcome;

/// A segment that detected after a more distal one did: per assumption A3 the paper reads it as
/// the distal contact's effect, not a contact of its own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Affected {
    pub segment: usize,
    /// The nearest more distal segment that had already detected.
    pub by: usize,
}

/// The paper's reading of the order in which segments detected (Section VIII-B): distal first
/// then proximal is one distal contact; proximal first means several contacts.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Reading {
    /// Segments in the order they detected (ties by segment number).
    pub order: Vec<usize>,
    /// Segments read as in contact.
    pub contacts: Vec<usize>,
    pub affected: Vec<Affected>,
    pub text: String,
}

/// Reads the detection order of `outcomes` as Section VIII-B does.
pub fn read_detection_order(outcomes: &[SegmentOutcome]) -> Reading {
    let mut detected: Vec<(f64, usize)> = outcomes
        .iter()
        .filter_map(|o| o.detection.map(|d| (d.detected_available_s, o.segment)))
        .collect();
    detected.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut contacts = Vec::new();
    let mut affected = Vec::new();
    for (i, &(t, k)) in detected.iter().enumerate() {
        // Strictly earlier: a tie says nothing about which caused which.
        let by = detected[..i]
            .iter()
            .filter(|&&(tj, j)| j > k && tj < t)
            .map(|&(_, j)| j)
            .min();
        match by {
            Some(by) => affected.push(Affected { segment: k, by }),
            None => contacts.push(k),
        }
    }
    let order: Vec<usize> = detected.iter().map(|d| d.1).collect();
    let list = |v: &[usize]| {
        v.iter()
            .map(|k| k.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    };
    let text = match (contacts.len(), affected.is_empty()) {
        (0, _) => {
            // A segment without sensors could not have detected anything: "no contact" would
            // claim what was never watched.
            let unwatched: Vec<usize> = outcomes
                .iter()
                .filter(|o| !o.monitored)
                .map(|o| o.segment)
                .collect();
            if unwatched.is_empty() {
                "no contact detected".to_string()
            } else if unwatched.len() == outcomes.len() {
                "no segment is monitored (each needs a tracked base and end disk): nothing \
                 could be detected"
                    .to_string()
            } else {
                format!(
                    "no contact detected; segment(s) {} not monitored (no tracked base or end \
                     disk)",
                    list(&unwatched)
                )
            }
        }
        (1, true) => format!("one contact, at segment {}", contacts[0]),
        (1, false) => format!(
            "detection order {}: one contact, at segment {}; segment(s) {} detected after it, \
             which the paper reads as the distal contact's effect (A3)",
            list(&order),
            contacts[0],
            list(&affected.iter().map(|a| a.segment).collect::<Vec<_>>())
        ),
        (_, _) => format!(
            "detection order {}: contacts at segments {} (a proximal segment detected before a \
             distal one: several contacts, Section VIII-B){}",
            list(&order),
            list(&contacts),
            if affected.is_empty() {
                String::new()
            } else {
                format!(
                    "; segment(s) {} read as affected by a distal contact",
                    list(&affected.iter().map(|a| a.segment).collect::<Vec<_>>())
                )
            }
        ),
    };
    Reading {
        order,
        contacts,
        affected,
        text,
    }
}
