//! Many independent runs on the machine's cores (rayon), collected in job order so that the
//! results do not depend on the thread count, with a progress bar on standard error.

use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use super::scenario::{run_methods_until, trial_seed, RunError, NEVER};
use crate::method::MethodConfig;
use crate::observe::NoObserver;
use crate::results::TrialResult;
use crate::scenario::Scenario;

/// A progress bar's wording: `"{prefix} [====    ] 3/10 {unit}, 4s (eta 9s)"`.
#[derive(Debug, Clone)]
pub struct Progress {
    pub prefix: String,
    /// What is counted, plural ("trials", "runs").
    pub unit: &'static str,
}

/// `f` over `jobs` in parallel, results in job order; `progress` shows a bar where given and there
/// is more than one job.
pub fn par_map_progress<T: Sync, R: Send>(
    jobs: &[T],
    progress: Option<Progress>,
    f: impl Fn(&T) -> R + Sync,
) -> Vec<R> {
    let bar = match &progress {
        Some(p) if jobs.len() > 1 => {
            let template = format!(
                "{{prefix}} [{{bar:30}}] {{pos}}/{{len}} {}, {{elapsed}} (eta {{eta}})",
                p.unit
            );
            let b = ProgressBar::new(jobs.len() as u64);
            b.set_style(ProgressStyle::with_template(&template).expect("a valid template"));
            b.set_prefix(p.prefix.clone());
            b
        }
        _ => ProgressBar::hidden(),
    };
    // Where standard error is not a terminal (a log file, a batch job) the bar draws nothing:
    // a plain line at every tenth of the jobs instead.
    let plain = progress
        .as_ref()
        .filter(|_| jobs.len() > 1 && !std::io::stderr().is_terminal());
    let (done, start) = (AtomicUsize::new(0), Instant::now());
    let out = jobs
        .par_iter()
        .map(|job| {
            let r = f(job);
            bar.inc(1);
            let n = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = plain.filter(|_| at_a_tenth(n, jobs.len())) {
                eprintln!(
                    "{}: {n}/{} {}, {:.0} s",
                    p.prefix,
                    jobs.len(),
                    p.unit,
                    start.elapsed().as_secs_f64()
                );
            }
            r
        })
        .collect();
    bar.finish_and_clear();
    out
}

/// Whether the `done`-th of `len` jobs is the first to reach a tenth of them (the last always is).
fn at_a_tenth(done: usize, len: usize) -> bool {
    done >= 1 && (done == len || done * 10 / len > (done - 1) * 10 / len)
}

/// Trials `range` of `scenario`, trial i with [`trial_seed`]`(seed, i)`, in parallel and in trial
/// order, with a progress bar named after the scenario when `progress` is set.
///
/// # Errors
/// The first failing trial's [`RunError`], in trial order.
pub fn run_trials(
    scenario: &Scenario,
    seed: u64,
    range: std::ops::Range<usize>,
    progress: bool,
) -> Result<Vec<TrialResult>, RunError> {
    run_trials_with(scenario, &[], seed, range, progress)
}

/// [`run_trials`] with every method of `methods` watching each trial (see
/// [`super::run_methods`]).
pub fn run_trials_with(
    scenario: &Scenario,
    methods: &[MethodConfig],
    seed: u64,
    range: std::ops::Range<usize>,
    progress: bool,
) -> Result<Vec<TrialResult>, RunError> {
    run_trials_until(scenario, methods, seed, range, progress, &NEVER)
}

/// [`run_trials_with`] that stops when `stop` is set (Ctrl-C, set by the binary): the trials
/// running then end [`TrialResult::incomplete`], those not started are left out (in trial
/// order, the trials that ran).
///
/// # Errors
/// The first failing trial's [`RunError`], in trial order.
pub fn run_trials_until(
    scenario: &Scenario,
    methods: &[MethodConfig],
    seed: u64,
    range: std::ops::Range<usize>,
    progress: bool,
    stop: &AtomicBool,
) -> Result<Vec<TrialResult>, RunError> {
    let trials: Vec<usize> = range.collect();
    let bar = progress.then(|| Progress {
        prefix: scenario.name.clone(),
        unit: "trials",
    });
    let ran = par_map_progress(&trials, bar, |&i| {
        if stop.load(Ordering::Relaxed) {
            return Ok(None);
        }
        run_methods_until(
            scenario,
            methods,
            i,
            trial_seed(seed, i),
            &mut NoObserver,
            stop,
        )
        .map(Some)
    });
    ran.into_iter().filter_map(Result::transpose).collect()
}

#[cfg(test)]
mod tests {
    use super::at_a_tenth;

    #[test]
    fn a_plain_progress_line_comes_at_each_tenth_and_at_the_end() {
        let lines: Vec<usize> = (1..=25).filter(|&n| at_a_tenth(n, 25)).collect();
        assert_eq!(lines, [3, 5, 8, 10, 13, 15, 18, 20, 23, 25]);
        let few: Vec<usize> = (1..=3).filter(|&n| at_a_tenth(n, 3)).collect();
        assert_eq!(few, [1, 2, 3]);
        assert!(!at_a_tenth(0, 5));
    }
}
