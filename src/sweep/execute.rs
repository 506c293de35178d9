//! Running a sweep (or one shard of it) into its directory, resuming what an earlier run left,
//! and merging shards: every path ends in the same [`finish`], so a sweep run whole and one run
//! in shards and merged write the same bytes.
//!
//! A directory holds `spec.toml` (the spec it runs, copied), `journal.csv` while trials are
//! running (each finished trial's rows appended at once, in the order trials finish) and, once
//! every trial of its part is in, `trials.csv`, `summary.json` and the plots (the journal is then
//! removed). A trial is done when all its rows are in; an interrupted run leaves the journal,
//! and the same command goes on from it.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use super::plan::{Plan, PlannedTrial, Shard};
use super::{
    append_rows, read_rows, write_plots, write_rows, Summary, SweepError, SweepSpec, TrialRow,
};
use crate::method;
use crate::observe::NoObserver;
use crate::results::{write_atomic, ContactLog, GroundTruth, MethodResults, TrialResult};
use crate::run::{par_map_progress, run_methods_until, Progress};
use crate::scenario::{Catalogue, Reaction, Scenario};

const SPEC: &str = "spec.toml";
const JOURNAL: &str = "journal.csv";
const TRIALS: &str = "trials.csv";
const SUMMARY: &str = "summary.json";

/// How a sweep runs.
#[derive(Debug, Clone)]
pub struct SweepOptions {
    pub out_dir: PathBuf,
    pub shard: Option<Shard>,
    /// Show a progress bar (with the time left) on standard error.
    pub progress: bool,
}

/// What a sweep or a merge did.
#[derive(Debug, Clone)]
pub struct SweepOutcome {
    /// Trials of its part (all of the plan without a shard).
    pub trials: usize,
    /// Of those, run now, and found done by an earlier run.
    pub ran: usize,
    pub resumed: usize,
    pub summary: Summary,
    /// Every file written, trials.csv first.
    pub files: Vec<PathBuf>,
    /// Stopped before every trial of its part was in ([`run_sweep_until`]): the files hold the
    /// trials done, `summary.json` says `"incomplete": true`.
    pub incomplete: bool,
}

/// The stop flag of a sweep nobody interrupts.
static NEVER: AtomicBool = AtomicBool::new(false);

/// Runs the spec at `spec_path` (its scenes from `catalogue`) as `options` say.
///
/// # Errors
/// A spec that does not read or plan, a directory that holds another spec, a trial that fails
/// (the trials finished before it stay in the journal), an output that cannot be written.
pub fn run_sweep(
    spec_path: &Path,
    catalogue: &Catalogue,
    options: &SweepOptions,
) -> Result<SweepOutcome, SweepError> {
    run_sweep_until(spec_path, catalogue, options, &NEVER)
}

/// [`run_sweep`], stopping when `stop` is set (the binary sets it on Ctrl-C; the library only
/// reads it): trials not started are not run, trials running are cut short and left out (the
/// journal holds only whole trials), and trials.csv, summary.json (marked `"incomplete": true`)
/// and the plots are written over the trials done. The same command later goes on from them.
///
/// # Errors
/// As [`run_sweep`].
pub fn run_sweep_until(
    spec_path: &Path,
    catalogue: &Catalogue,
    options: &SweepOptions,
    stop: &AtomicBool,
) -> Result<SweepOutcome, SweepError> {
    let text = read(spec_path)?;
    let spec = SweepSpec::from_toml_str(&text, spec_path)?;
    let plan = Plan::new(&spec, spec_path, catalogue)?;
    let dir = &options.out_dir;
    claim(dir, &text)?;
    let mine: Vec<&PlannedTrial> = plan
        .trials
        .iter()
        .filter(|t| options.shard.is_none_or(|s| s.holds(t.index)))
        .collect();
    let mut done = read_done(dir, &plan)?;
    done.retain(|i, _| mine.iter().any(|t| t.index == *i));
    let resumed = done.len();
    let pending: Vec<&PlannedTrial> = mine
        .iter()
        .copied()
        .filter(|t| !done.contains_key(&t.index))
        .collect();
    let journal = Mutex::new(open_journal(dir, &plan, &done)?);
    let bar = options.progress.then(|| Progress {
        prefix: match options.shard {
            Some(s) => format!("sweep shard {s}"),
            None => "sweep".to_string(),
        },
        unit: "trials",
    });
    let results = par_map_progress(&pending, bar, |t| {
        if stop.load(Ordering::Relaxed) {
            return Ok(());
        }
        let Some(rows) = trial_rows(&plan, t, stop)? else {
            return Ok(());
        };
        let mut bytes = Vec::new();
        append_rows(&mut bytes, &rows);
        let mut file = journal.lock().unwrap_or_else(|e| e.into_inner());
        file.write_all(&bytes)
            .and_then(|()| file.flush())
            .map_err(|source| SweepError::Io {
                path: dir.join(JOURNAL),
                source,
            })
    });
    results.into_iter().collect::<Result<Vec<()>, _>>()?;
    drop(journal);
    let done = read_done(dir, &plan)?;
    let indices: Vec<usize> = mine.iter().map(|t| t.index).collect();
    let ran = pending
        .iter()
        .filter(|t| done.contains_key(&t.index))
        .count();
    if stop.load(Ordering::Relaxed) && indices.iter().any(|i| !done.contains_key(i)) {
        let have: Vec<usize> = indices
            .into_iter()
            .filter(|i| done.contains_key(i))
            .collect();
        let (summary, files) = write_partial(dir, &plan, &done, &have)?;
        return Ok(SweepOutcome {
            trials: mine.len(),
            ran,
            resumed,
            summary,
            files,
            incomplete: true,
        });
    }
    let (summary, files) = finish(dir, &plan, &done, &indices)?;
    Ok(SweepOutcome {
        trials: mine.len(),
        ran: pending.len(),
        resumed,
        summary,
        files,
        incomplete: false,
    })
}

/// Every row of `plan`'s trials, in plan order, in memory: what [`run_sweep`] writes, for
/// callers that read the rows themselves (`axode reproduce`).
///
/// # Errors
/// The first trial that fails.
pub fn plan_rows(plan: &Plan, progress: Option<Progress>) -> Result<Vec<TrialRow>, SweepError> {
    let trials: Vec<&PlannedTrial> = plan.trials.iter().collect();
    let rows = par_map_progress(&trials, progress, |t| {
        trial_rows(plan, t, &NEVER).map(|r| r.expect("never stopped"))
    });
    Ok(rows.into_iter().collect::<Result<Vec<_>, _>>()?.concat())
}

/// Combines the directories of a sweep's shards (or any parts of one sweep) into `out`: the
/// files a single run of the whole spec writes, byte for byte.
///
/// # Errors
/// Directories of different specs, a trial missing from every part, one trial with different
/// rows in two parts, an output that cannot be written.
pub fn merge(
    dirs: &[PathBuf],
    out: &Path,
    catalogue: &Catalogue,
) -> Result<SweepOutcome, SweepError> {
    let Some(first) = dirs.first() else {
        return Err(SweepError::Other {
            message: "merge needs at least one sweep directory".to_string(),
        });
    };
    let text = read(&first.join(SPEC))?;
    for d in &dirs[1..] {
        if read(&d.join(SPEC))? != text {
            return Err(SweepError::Other {
                message: format!(
                    "{} and {} hold different specs: only parts of one sweep merge",
                    first.join(SPEC).display(),
                    d.join(SPEC).display()
                ),
            });
        }
    }
    let spec_path = first.join(SPEC);
    let spec = SweepSpec::from_toml_str(&text, &spec_path)?;
    let plan = Plan::new(&spec, &spec_path, catalogue)?;
    let mut done: BTreeMap<usize, Vec<TrialRow>> = BTreeMap::new();
    for d in dirs {
        for (i, rows) in read_done(d, &plan)? {
            match done.get(&i) {
                Some(seen) if *seen != rows => {
                    return Err(SweepError::Other {
                        message: format!(
                            "trial {i} has different rows in {} than in another part",
                            d.display()
                        ),
                    })
                }
                _ => {
                    done.insert(i, rows);
                }
            }
        }
    }
    let missing: Vec<usize> = plan
        .trials
        .iter()
        .map(|t| t.index)
        .filter(|i| !done.contains_key(i))
        .collect();
    if !missing.is_empty() {
        let shown: Vec<String> = missing.iter().take(10).map(|i| i.to_string()).collect();
        return Err(SweepError::Other {
            message: format!(
                "{} of {} trials are in none of the parts (trials {}{}): run the missing shards first",
                missing.len(),
                plan.trials.len(),
                shown.join(", "),
                if missing.len() > 10 { ", …" } else { "" }
            ),
        });
    }
    std::fs::create_dir_all(out).map_err(|source| SweepError::Io {
        path: out.to_path_buf(),
        source,
    })?;
    write_atomic(&out.join(SPEC), text.as_bytes()).map_err(|e| SweepError::Io {
        path: out.join(SPEC),
        source: e.into_io(),
    })?;
    let indices: Vec<usize> = plan.trials.iter().map(|t| t.index).collect();
    let (summary, files) = finish(out, &plan, &done, &indices)?;
    Ok(SweepOutcome {
        trials: indices.len(),
        ran: 0,
        resumed: indices.len(),
        summary,
        files,
        incomplete: false,
    })
}

/// Writes trials.csv, summary.json and the plots of the trials `indices` from `done`, and
/// removes the journal.
fn finish(
    dir: &Path,
    plan: &Plan,
    done: &BTreeMap<usize, Vec<TrialRow>>,
    indices: &[usize],
) -> Result<(Summary, Vec<PathBuf>), SweepError> {
    let written = write_outputs(dir, plan, done, indices, false)?;
    let journal = dir.join(JOURNAL);
    if journal.exists() {
        std::fs::remove_file(&journal).map_err(|source| SweepError::Io {
            path: journal,
            source,
        })?;
    }
    Ok(written)
}

/// What an interrupted sweep leaves: trials.csv, summary.json (marked incomplete) and the plots
/// of the trials `indices` it has whole, and the journal as it is, from which (and trials.csv)
/// the next run goes on.
fn write_partial(
    dir: &Path,
    plan: &Plan,
    done: &BTreeMap<usize, Vec<TrialRow>>,
    indices: &[usize],
) -> Result<(Summary, Vec<PathBuf>), SweepError> {
    write_outputs(dir, plan, done, indices, true)
}

/// trials.csv, summary.json and the plots of the trials `indices` from `done`.
fn write_outputs(
    dir: &Path,
    plan: &Plan,
    done: &BTreeMap<usize, Vec<TrialRow>>,
    indices: &[usize],
    incomplete: bool,
) -> Result<(Summary, Vec<PathBuf>), SweepError> {
    let configs = plan.configs();
    let order = |r: &TrialRow| {
        configs
            .iter()
            .position(|(m, p)| *m == r.method && *p == r.params)
            .unwrap_or(usize::MAX)
    };
    let mut rows: Vec<TrialRow> = Vec::new();
    for i in indices {
        let Some(trial) = done.get(i) else {
            return Err(SweepError::Other {
                message: format!(
                    "{}: trial {i} has not all its rows; run the sweep again to redo it",
                    dir.display()
                ),
            });
        };
        rows.extend(trial.iter().cloned());
    }
    rows.sort_by_key(|r| (r.trial, order(r), r.segment));
    let columns = plan.grid_columns();
    let trials_path = dir.join(TRIALS);
    write_rows(&trials_path, &columns, &rows)?;
    let mut summary = Summary::of(&rows, &configs);
    summary.incomplete = incomplete;
    let summary_path = dir.join(SUMMARY);
    write_atomic(&summary_path, summary.to_json().as_bytes()).map_err(|e| SweepError::Io {
        path: summary_path.clone(),
        source: e.into_io(),
    })?;
    let threshold = |name: &str| method::find(name).ok().and_then(|m| m.threshold);
    let plots = write_plots(dir, &rows, &summary, &threshold)?;
    let mut files = vec![trials_path, summary_path];
    files.extend(plots.files);
    Ok((summary, files))
}

fn read(path: &Path) -> Result<String, SweepError> {
    std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Makes `dir` the home of the spec `text`, or checks that it already is.
fn claim(dir: &Path, text: &str) -> Result<(), SweepError> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| SweepError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let spec = dir.join(SPEC);
    match std::fs::read_to_string(&spec) {
        Ok(held) if held == text => Ok(()),
        Ok(_) => Err(SweepError::Other {
            message: format!(
                "{} holds another spec: give another --out, or remove the directory to start over",
                spec.display()
            ),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => write_atomic(&spec, text.as_bytes())
            .map_err(|e| SweepError::Io {
                path: spec.clone(),
                source: e.into_io(),
            }),
        Err(e) => Err(io(&spec)(e)),
    }
}

/// The journal, opened to append. It is first rewritten whole with the rows of the trials in
/// `done` only, so that a trial cut short by an interruption (some of its rows, a line cut in
/// two) leaves nothing behind to mix with its rerun.
fn open_journal(
    dir: &Path,
    plan: &Plan,
    done: &BTreeMap<usize, Vec<TrialRow>>,
) -> Result<std::fs::File, SweepError> {
    let path = dir.join(JOURNAL);
    let rows: Vec<TrialRow> = done.values().flatten().cloned().collect();
    write_rows(&path, &plan.grid_columns(), &rows)?;
    std::fs::OpenOptions::new()
        .append(true)
        .open(&path)
        .map_err(|source| SweepError::Io { path, source })
}

/// The trials whose every row is in `dir`'s trials.csv or journal (trials.csv's first: a crash
/// after it was written and before the journal was removed leaves both).
fn read_done(dir: &Path, plan: &Plan) -> Result<BTreeMap<usize, Vec<TrialRow>>, SweepError> {
    let columns = plan.grid_columns();
    let mut done: BTreeMap<usize, Vec<TrialRow>> = BTreeMap::new();
    for name in [TRIALS, JOURNAL] {
        let path = dir.join(name);
        if !path.exists() {
            continue;
        }
        let mut by_trial: BTreeMap<usize, Vec<TrialRow>> = BTreeMap::new();
        for row in read_rows(&path, &columns)? {
            by_trial.entry(row.trial).or_default().push(row);
        }
        for (i, rows) in by_trial {
            let complete = plan
                .trials
                .get(i)
                .is_some_and(|t| rows.len() == plan.rows_per_trial(t.scene));
            if complete {
                done.entry(i).or_insert(rows);
            }
        }
    }
    Ok(done)
}

/// Simulates trial `t` and scores every method configuration on it. A scene without a reaction
/// is simulated once and every method watches the same samples; a reaction makes the samples
/// depend on the method that acts, so such a scene is simulated once per method, each the one
/// its reaction acts on (what `axode run --method` of that method alone gives). `None` when
/// `stop` cut a simulation short: a trial's rows are whole or not there.
fn trial_rows(
    plan: &Plan,
    t: &PlannedTrial,
    stop: &AtomicBool,
) -> Result<Option<Vec<TrialRow>>, SweepError> {
    let base = &plan.scenes[t.scene];
    let scenario = t.point.apply(base)?;
    let run_err = |source| SweepError::Run {
        trial: t.index,
        scene: base.name.clone(),
        seed: t.seed,
        source: Box::new(source),
    };
    // One simulation for every method, or one per method: each holds its methods' documents,
    // in the plan's order.
    let trials: Vec<TrialResult> = if scenario.reaction == Reaction::None {
        vec![
            run_methods_until(&scenario, &plan.methods, 0, t.seed, &mut NoObserver, stop)
                .map_err(run_err)?,
        ]
    } else {
        plan.methods
            .iter()
            .map(|m| {
                run_methods_until(
                    &scenario,
                    std::slice::from_ref(m),
                    0,
                    t.seed,
                    &mut NoObserver,
                    stop,
                )
                .map_err(run_err)
            })
            .collect::<Result<_, _>>()?
    };
    if trials.iter().any(|r| r.incomplete) {
        return Ok(None);
    }
    let scored = trials.iter().flat_map(|trial| {
        trial.methods.iter().map(move |m| Scored {
            m,
            truth: &trial.ground_truth,
            motion: &trial.monitored_motion_s,
            contacts: &trial.contacts,
        })
    });
    let cells = t.point.cells(&plan.grid_keys);
    let mut rows = Vec::new();
    for (config, scored) in plan.methods.iter().zip(scored) {
        for s in &scored.m.results.segments {
            rows.push(row(t, &scenario, &cells, config, &scored, s));
        }
    }
    Ok(Some(rows))
}

/// One method's document on a trial, with what the trial knew that the method did not.
struct Scored<'a> {
    m: &'a MethodResults,
    truth: &'a [GroundTruth],
    motion: &'a [f64],
    /// The touching contacts at the tracker sample instants of the trial.
    contacts: &'a ContactLog,
}

fn row(
    t: &PlannedTrial,
    scenario: &Scenario,
    cells: &[Option<String>],
    config: &method::MethodConfig,
    scored: &Scored<'_>,
    s: &crate::results::SegmentResult,
) -> TrialRow {
    let Scored {
        m,
        truth,
        motion,
        contacts,
    } = *scored;
    let k = s.segment;
    let g = truth.iter().find(|g| g.segment == k);
    let scored = m
        .latency_s
        .iter()
        .find(|l| l.segment == k)
        .filter(|l| l.latency_s >= 0.0);
    // A detection delivered before the segment's first true contact knew of no contact of its
    // own: a false alarm, unless it is a distal contact's effect (A3, `Results::distal_effect`)
    // — as `[expect] no_false_detections` counts it.
    let latency_s = scored.map(|l| l.latency_s);
    // Forces for any detection, the touched segment's or not: Kastner's force when the robot
    // is first told to stop.
    let delivered_s = s
        .detected_at_s
        .map(|d| d + scenario.sensors.tracker.latency_s);
    let first_contact_s = truth.iter().map(|g| g.first_contact_s).reduce(f64::min);
    let explained = s
        .detected_at_s
        .is_some_and(|d| m.results.distal_effect(k, d, truth));
    let loc = s.localization.as_ref();
    // The arm's posterior as the trial's first answer carrying one gave it: every row of the
    // trial reads its own segment there, detected or not.
    let arm = m
        .results
        .segments
        .iter()
        .filter_map(|s| s.localization.as_ref())
        .filter(|l| !l.segment_posterior.is_empty())
        .min_by(|a, b| {
            let at = |l: &crate::localize::Localization| l.available_s.unwrap_or(f64::INFINITY);
            at(a).total_cmp(&at(b))
        });
    TrialRow {
        trial: t.index,
        scene: scenario.name.clone(),
        seed: t.seed,
        grid: cells.to_vec(),
        method: config.info.name.to_string(),
        params: config.params.text(),
        segment: k,
        length_mm: scenario.robot.segments[k - 1].length_m * 1e3,
        touched: g.is_some(),
        first_contact_s: g.map(|g| g.first_contact_s),
        true_disk: g.map(|g| g.disk),
        detected: s.detected,
        detected_at_s: s.detected_at_s,
        latency_s,
        false_alarm: s.detected && latency_s.is_none() && !explained,
        localized_disk: loc.map(|l| l.disk),
        error_disks: g.zip(loc).map(|(g, l)| g.disk.abs_diff(l.disk)),
        error_mm: g.zip(loc).map(|(g, l)| (g.sigma_m - l.sigma_m).abs() * 1e3),
        localized_probability: loc.and_then(|l| l.probability),
        no_contact_probability: loc.and_then(|l| l.no_contact),
        segment_probability: arm.and_then(|l| l.segment_posterior.get(k).copied()),
        monitored_motion_s: motion.get(k - 1).copied().unwrap_or(0.0),
        approach_speed_mm_s: g.map(|g| g.approach_speed_mm_s),
        force_at_detection_n: delivered_s.map(|d| contacts.force_at_n(d)),
        peak_force_n: delivered_s
            .zip(first_contact_s)
            .filter(|(d, c)| d >= c)
            .map(|(d, c)| contacts.peak_force_n(c, d)),
        localized_force_n: loc
            .and_then(|l| l.force_n)
            .map(|f| f.iter().map(|x| x * x).sum::<f64>().sqrt()),
        force_at_localization_n: loc
            .filter(|l| l.force_n.is_some())
            .and_then(|l| {
                l.available_s
                    .map(|t| t + scenario.sensors.tracker.latency_s)
                    .or(delivered_s)
            })
            .map(|t| contacts.force_at_n(t)),
        unmonitored_s: s.unmonitored_s.iter().map(|[a, b]| b - a).sum(),
        // Unwatched at any time from the contact to its detection (or the run's end): the
        // fault may have delayed the detection or hidden the contact.
        contact_unmonitored: g.is_some_and(|g| {
            s.unwatched_between(g.first_contact_s, s.detected_at_s.unwrap_or(f64::INFINITY))
        }),
    }
}
