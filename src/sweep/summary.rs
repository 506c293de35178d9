//! summary.json: per method configuration, detection, latency, false alarms and localization
//! over the rows of a sweep.

use super::TrialRow;

/// What `summary.json` holds.
///
/// Every figure is computed over rows in the order given (the caller sorts them), so the same
/// rows give the same floats bit for bit.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Summary {
    /// Distinct trials (scene × grid point × seed): distinct `trial` values over all rows.
    pub trials: usize,
    /// One entry per method configuration, in the spec's order.
    pub configs: Vec<ConfigSummary>,
    /// The sweep was stopped (Ctrl-C) before all its trials were in: the figures are over the
    /// trials done by then, and the same command goes on from them. Written only when true.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub incomplete: bool,
}

/// One method configuration over every row with its method and params.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ConfigSummary {
    /// `name` when params are empty, else `name:params`.
    pub label: String,
    pub method: String,
    pub params: String,
    #[serde(flatten)]
    pub figures: Figures,
    /// The same figures per scene, scenes in order of first appearance in all the rows (every
    /// configuration lists every scene, with zero counts where it has no rows).
    pub scenes: Vec<SceneSummary>,
}

/// A [`ConfigSummary`]'s figures over the rows of one scene.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SceneSummary {
    pub scene: String,
    #[serde(flatten)]
    pub figures: Figures,
}

/// The figures of a set of rows: a configuration's, or its rows of one scene.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Figures {
    /// Distinct `trial` values among the rows.
    pub trials: usize,
    /// Segment rows truly touched, and how many of them detected: touched rows with `detected`
    /// and a latency.
    pub touched: usize,
    pub detected: usize,
    /// `detected / touched`; `None` when nothing was touched.
    pub detection_rate: Option<f64>,
    pub latency: LatencyStats,
    pub false_alarms: FalseAlarmStats,
    pub localization: LocalizationStats,
}

/// Latency (`latency_s`) over the touched rows with `detected` and a latency; every figure is
/// `None` when there are none.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LatencyStats {
    pub count: usize,
    /// Upper median (as `axode run`'s summary): `sorted[n / 2]`, s.
    pub median_s: Option<f64>,
    /// Nearest-rank 95th percentile: `sorted[ceil(0.95 n) − 1]`, s.
    pub p95_s: Option<f64>,
    pub max_s: Option<f64>,
}

/// False alarms: rows with `false_alarm`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FalseAlarmStats {
    pub count: usize,
    /// `count / trials`; `None` without trials.
    pub per_trial: Option<f64>,
    /// Count over the hours of monitored motion; `None` when there were none.
    pub per_hour: Option<f64>,
    /// Σ `monitored_motion_s` over the rows (in their order) / 3600.
    pub monitored_motion_h: f64,
}

/// Localization over the touched rows with both a `true_disk` and a `localized_disk`.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct LocalizationStats {
    /// Touched rows that localized (and have a true disk).
    pub localized: usize,
    /// Of those, `error_disks` = 0, and ≤ 1 (a row without `error_disks` counts
    /// |localized − true|).
    pub exact: usize,
    pub within_one: usize,
    /// Mean |error| in disks over the localized rows.
    pub mean_abs_error_disks: Option<f64>,
    /// Mean of `error_mm / length_mm × 100` (% of the segment's arc length L) over the localized
    /// rows that have an `error_mm`.
    pub mean_abs_error_pct_of_l: Option<f64>,
}

/// The row is a real detection of a true contact: touched, detected, with a latency.
pub(super) fn detection_latency(row: &TrialRow) -> Option<f64> {
    if row.touched && row.detected {
        row.latency_s
    } else {
        None
    }
}

fn ratio(num: f64, den: f64) -> Option<f64> {
    (den > 0.0).then(|| num / den)
}

fn distinct_trials<'a>(rows: impl Iterator<Item = &'a TrialRow>) -> usize {
    rows.map(|r| r.trial)
        .collect::<std::collections::BTreeSet<_>>()
        .len()
}

/// Upper-median, nearest-rank p95 and max of `v` (sorted here).
pub fn latency_stats(mut v: Vec<f64>) -> LatencyStats {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let at = |i: usize| (n > 0).then(|| v[i]);
    LatencyStats {
        count: n,
        median_s: at(n / 2),
        // ceil(0.95 n) in integers (0.95 n in floats can round up past an integer).
        p95_s: at(((95 * n).div_ceil(100)).max(1) - 1),
        max_s: at(n.saturating_sub(1)),
    }
}

impl Figures {
    fn of(rows: &[&TrialRow]) -> Self {
        let trials = distinct_trials(rows.iter().copied());
        let touched = rows.iter().filter(|r| r.touched).count();
        let latencies: Vec<f64> = rows.iter().filter_map(|r| detection_latency(r)).collect();
        let detected = latencies.len();

        let fa_count = rows.iter().filter(|r| r.false_alarm).count();
        let monitored_s: f64 = rows.iter().map(|r| r.monitored_motion_s).sum();
        let monitored_motion_h = monitored_s / 3600.0;

        let mut loc = LocalizationStats {
            localized: 0,
            exact: 0,
            within_one: 0,
            mean_abs_error_disks: None,
            mean_abs_error_pct_of_l: None,
        };
        let (mut disks_sum, mut pct_sum, mut pct_n) = (0usize, 0.0f64, 0usize);
        for r in rows.iter().filter(|r| r.touched) {
            let (Some(t), Some(l)) = (r.true_disk, r.localized_disk) else {
                continue;
            };
            let e = r.error_disks.unwrap_or_else(|| t.abs_diff(l));
            loc.localized += 1;
            loc.exact += usize::from(e == 0);
            loc.within_one += usize::from(e <= 1);
            disks_sum += e;
            if let Some(mm) = r.error_mm {
                pct_sum += mm.abs() / r.length_mm * 100.0;
                pct_n += 1;
            }
        }
        loc.mean_abs_error_disks = ratio(disks_sum as f64, loc.localized as f64);
        loc.mean_abs_error_pct_of_l = ratio(pct_sum, pct_n as f64);

        Self {
            trials,
            touched,
            detected,
            detection_rate: ratio(detected as f64, touched as f64),
            latency: latency_stats(latencies),
            false_alarms: FalseAlarmStats {
                count: fa_count,
                per_trial: ratio(fa_count as f64, trials as f64),
                per_hour: ratio(fa_count as f64, monitored_motion_h),
                monitored_motion_h,
            },
            localization: loc,
        }
    }
}

impl Summary {
    /// The summary of `rows`; `configs` are the (method, params) pairs in the spec's order.
    /// Rows of a configuration not in `configs` count only in [`Summary::trials`].
    pub fn of(rows: &[TrialRow], configs: &[(String, String)]) -> Self {
        let mut scenes: Vec<&str> = Vec::new();
        for r in rows {
            if !scenes.contains(&r.scene.as_str()) {
                scenes.push(&r.scene);
            }
        }
        let configs = configs
            .iter()
            .map(|(method, params)| {
                let mine: Vec<&TrialRow> = rows
                    .iter()
                    .filter(|r| r.method == *method && r.params == *params)
                    .collect();
                let scenes = scenes
                    .iter()
                    .map(|&scene| {
                        let in_scene: Vec<&TrialRow> =
                            mine.iter().copied().filter(|r| r.scene == scene).collect();
                        SceneSummary {
                            scene: scene.to_owned(),
                            figures: Figures::of(&in_scene),
                        }
                    })
                    .collect();
                ConfigSummary {
                    label: label(method, params),
                    method: method.clone(),
                    params: params.clone(),
                    figures: Figures::of(&mine),
                    scenes,
                }
            })
            .collect();
        Summary {
            trials: distinct_trials(rows.iter()),
            configs,
            incomplete: false,
        }
    }

    /// Pretty JSON with a trailing newline; the same rows give the same bytes.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a summary is plain data");
        s.push('\n');
        s
    }
}

/// `method`, or `method:params` when there are params.
fn label(method: &str, params: &str) -> String {
    if params.is_empty() {
        method.to_owned()
    } else {
        format!("{method}:{params}")
    }
}

#[cfg(test)]
mod tests {
    use super::super::rows::test_row;
    use super::*;

    #[allow(clippy::too_many_arguments)]
    fn touched(
        trial: usize,
        scene: &str,
        latency: Option<f64>,
        disks: Option<(usize, usize)>,
        error_mm: Option<f64>,
        length_mm: f64,
        monitored_s: f64,
    ) -> TrialRow {
        let mut r = test_row(trial, "paper", "epsilon_mm=8");
        r.scene = scene.into();
        r.touched = true;
        r.first_contact_s = Some(1.0);
        r.detected = latency.is_some();
        r.latency_s = latency;
        if let Some((t, l)) = disks {
            r.true_disk = Some(t);
            r.localized_disk = Some(l);
            r.error_disks = Some(t.abs_diff(l));
        }
        r.error_mm = error_mm;
        r.length_mm = length_mm;
        r.monitored_motion_s = monitored_s;
        r
    }

    fn rows() -> Vec<TrialRow> {
        let mut false_alarm = test_row(0, "paper", "epsilon_mm=8");
        false_alarm.scene = "s1".into();
        false_alarm.segment = 2;
        false_alarm.detected = true;
        false_alarm.false_alarm = true;
        false_alarm.monitored_motion_s = 1800.0;
        // Detected but without a latency: not a real detection.
        let mut no_latency = touched(2, "s1", None, None, None, 100.0, 0.0);
        no_latency.detected = true;
        let mut other = test_row(3, "norm", "");
        other.scene = "s3".into();
        other.monitored_motion_s = 7200.0;
        vec![
            touched(0, "s1", Some(0.5), Some((3, 3)), Some(0.0), 100.0, 1800.0),
            false_alarm,
            touched(1, "s2", Some(0.2), Some((5, 7)), Some(20.0), 200.0, 0.0),
            touched(1, "s2", None, None, None, 200.0, 0.0),
            touched(2, "s1", Some(0.9), Some((2, 1)), Some(5.0), 100.0, 0.0),
            no_latency,
            other,
        ]
    }

    fn configs() -> Vec<(String, String)> {
        [("paper", "epsilon_mm=8"), ("norm", ""), ("unused", "x=1")]
            .iter()
            .map(|(m, p)| ((*m).to_owned(), (*p).to_owned()))
            .collect()
    }

    fn close(a: Option<f64>, b: f64) {
        let a = a.expect("a value");
        assert!((a - b).abs() < 1e-12, "{a} vs {b}");
    }

    #[test]
    fn every_figure_of_a_configuration() {
        let s = Summary::of(&rows(), &configs());
        assert_eq!(s.trials, 4);
        let labels: Vec<&str> = s.configs.iter().map(|c| c.label.as_str()).collect();
        assert_eq!(labels, ["paper:epsilon_mm=8", "norm", "unused:x=1"]);
        let c = &s.configs[0];
        assert_eq!(
            (c.figures.trials, c.figures.touched, c.figures.detected),
            (3, 5, 3)
        );
        assert_eq!(c.figures.detection_rate, Some(0.6));
        let l = &c.figures.latency;
        assert_eq!(
            (l.count, l.median_s, l.p95_s, l.max_s),
            (3, Some(0.5), Some(0.9), Some(0.9))
        );
        let f = &c.figures.false_alarms;
        assert_eq!(f.count, 1);
        assert_eq!(f.per_trial, Some(1.0 / 3.0));
        assert_eq!(f.monitored_motion_h, 1.0);
        assert_eq!(f.per_hour, Some(1.0));
        let z = &c.figures.localization;
        assert_eq!((z.localized, z.exact, z.within_one), (3, 1, 2));
        assert_eq!(z.mean_abs_error_disks, Some(1.0));
        close(z.mean_abs_error_pct_of_l, 5.0);
    }

    #[test]
    fn per_scene_figures_in_order_of_first_appearance() {
        let s = Summary::of(&rows(), &configs());
        let c = &s.configs[0];
        let names: Vec<&str> = c.scenes.iter().map(|s| s.scene.as_str()).collect();
        assert_eq!(names, ["s1", "s2", "s3"]);
        let s1 = &c.scenes[0];
        assert_eq!(
            (s1.figures.trials, s1.figures.touched, s1.figures.detected),
            (2, 3, 2)
        );
        assert_eq!(s1.figures.detection_rate, Some(2.0 / 3.0));
        assert_eq!(
            (
                s1.figures.latency.count,
                s1.figures.latency.median_s,
                s1.figures.latency.p95_s
            ),
            (2, Some(0.9), Some(0.9))
        );
        assert_eq!(s1.figures.false_alarms.per_trial, Some(0.5));
        assert_eq!(s1.figures.false_alarms.per_hour, Some(1.0));
        assert_eq!(
            (
                s1.figures.localization.localized,
                s1.figures.localization.exact,
                s1.figures.localization.within_one
            ),
            (2, 1, 2)
        );
        assert_eq!(s1.figures.localization.mean_abs_error_disks, Some(0.5));
        close(s1.figures.localization.mean_abs_error_pct_of_l, 2.5);
        let s2 = &c.scenes[1];
        assert_eq!(
            (s2.figures.trials, s2.figures.touched, s2.figures.detected),
            (1, 2, 1)
        );
        assert_eq!(s2.figures.latency.max_s, Some(0.2));
        assert_eq!(s2.figures.false_alarms.count, 0);
        assert_eq!(s2.figures.false_alarms.per_trial, Some(0.0));
        assert_eq!(s2.figures.false_alarms.monitored_motion_h, 0.0);
        assert_eq!(
            s2.figures.false_alarms.per_hour, None,
            "no monitored motion"
        );
        assert_eq!(s2.figures.localization.mean_abs_error_disks, Some(2.0));
        close(s2.figures.localization.mean_abs_error_pct_of_l, 10.0);
        let s3 = &c.scenes[2];
        assert_eq!((s3.figures.trials, s3.figures.touched), (0, 0));
        assert_eq!(s3.figures.detection_rate, None);
    }

    #[test]
    fn nothing_touched_and_no_rows_give_zero_counts_and_no_ratios() {
        let s = Summary::of(&rows(), &configs());
        let norm = &s.configs[1];
        assert_eq!(
            (
                norm.figures.trials,
                norm.figures.touched,
                norm.figures.detected
            ),
            (1, 0, 0)
        );
        assert_eq!(norm.figures.detection_rate, None);
        assert_eq!(norm.figures.latency.count, 0);
        assert_eq!(norm.figures.latency.median_s, None);
        assert_eq!(norm.figures.false_alarms.per_trial, Some(0.0));
        assert_eq!(norm.figures.false_alarms.monitored_motion_h, 2.0);
        assert_eq!(norm.figures.false_alarms.per_hour, Some(0.0));
        assert_eq!(norm.figures.localization.mean_abs_error_pct_of_l, None);
        assert_eq!(norm.scenes[2].figures.trials, 1);

        let unused = &s.configs[2];
        assert_eq!(
            (
                unused.figures.trials,
                unused.figures.touched,
                unused.figures.false_alarms.count
            ),
            (0, 0, 0)
        );
        assert_eq!(unused.figures.false_alarms.per_trial, None);
        assert_eq!(unused.figures.false_alarms.per_hour, None);
        assert_eq!(unused.figures.localization.localized, 0);
        assert_eq!(unused.figures.localization.mean_abs_error_disks, None);
        assert_eq!(unused.scenes.len(), 3);

        let empty = Summary::of(&[], &configs());
        assert_eq!(empty.trials, 0);
        assert!(empty.configs.iter().all(|c| c.scenes.is_empty()));
    }

    #[test]
    fn upper_median_and_nearest_rank_p95() {
        let l = latency_stats((1..=20).rev().map(f64::from).collect());
        assert_eq!(
            (l.median_s, l.p95_s, l.max_s),
            (Some(11.0), Some(19.0), Some(20.0))
        );
        let l = latency_stats((1..=21).map(f64::from).collect());
        assert_eq!((l.median_s, l.p95_s), (Some(11.0), Some(20.0)));
        let l = latency_stats(vec![4.0]);
        assert_eq!(
            (l.median_s, l.p95_s, l.max_s),
            (Some(4.0), Some(4.0), Some(4.0))
        );
        let l = latency_stats(Vec::new());
        assert_eq!(
            (l.count, l.median_s, l.p95_s, l.max_s),
            (0, None, None, None)
        );
    }

    #[test]
    fn the_json_is_the_same_for_the_same_rows() {
        let a = Summary::of(&rows(), &configs()).to_json();
        assert_eq!(a, Summary::of(&rows(), &configs()).to_json());
        assert!(a.contains("\"label\": \"paper:epsilon_mm=8\""), "{a}");
        assert!(a.contains("\"per_hour\": null"), "{a}");
        assert!(a.ends_with("}\n"));
    }
}
