//! summary.json: per method configuration, detection, latency, false alarms and localization
//! over the rows of a sweep.

use super::TrialRow;

/// What `summary.json` holds.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Distinct trials (scene × grid point × seed).
    pub trials: usize,
    /// One entry per method configuration, in the spec's order.
    pub configs: Vec<ConfigSummary>,
}

/// One method configuration over every row.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConfigSummary {
    /// `name` or `name:params`.
    pub label: String,
    pub method: String,
    pub params: String,
    pub trials: usize,
    /// Segment rows truly touched, and how many of them detected.
    pub touched: usize,
    pub detected: usize,
    pub detection_rate: Option<f64>,
    pub latency: LatencyStats,
    pub false_alarms: FalseAlarmStats,
    pub localization: LocalizationStats,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LatencyStats {
    pub count: usize,
    /// Upper median (as `axode run`'s summary), s.
    pub median_s: Option<f64>,
    /// Nearest-rank 95th percentile, s.
    pub p95_s: Option<f64>,
    pub max_s: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FalseAlarmStats {
    pub count: usize,
    pub per_trial: Option<f64>,
    /// Count over the hours of monitored motion.
    pub per_hour: Option<f64>,
    pub monitored_motion_h: f64,
}

#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LocalizationStats {
    /// Touched, detected rows that localized.
    pub localized: usize,
    pub exact: usize,
    pub within_one: usize,
    pub mean_abs_error_disks: Option<f64>,
    pub mean_abs_error_pct_of_l: Option<f64>,
}

impl Summary {
    /// The summary of `rows`; `configs` are the (method, params) pairs in the spec's order.
    pub fn of(rows: &[TrialRow], configs: &[(String, String)]) -> Self {
        todo!()
    }

    /// Pretty JSON with a trailing newline; the same rows give the same bytes.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a summary is plain data");
        s.push('\n');
        s
    }
}
