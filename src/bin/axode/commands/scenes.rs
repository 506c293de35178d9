//! `axode list`, `axode run` and `axode check`: the named scenarios.

use anyhow::{bail, Result};
use axode::results::{trial_csv_names, trials_json_marked, write_trial_csvs, TrialResult};
use axode::run::{
    check_methods, check_trial, run_methods_until, run_trials_until, run_trials_with, trial_seed,
};

use super::{check_outputs, warn_unsimulated, write_output};
use crate::args::{CheckArgs, ListArgs, RunArgs};
use crate::recording;

pub fn list(args: ListArgs) -> Result<()> {
    let catalogue = args.scenes.catalogue();
    let entries = catalogue.entries()?;
    println!("scenes {}:", catalogue.describe());
    let width = entries.iter().map(|e| e.name.len()).max().unwrap_or(0);
    for e in entries {
        println!("{:width$}  {}  [{}]", e.name, e.description, e.origin);
    }
    Ok(())
}

pub fn run(args: RunArgs) -> Result<()> {
    check_outputs([&args.json])?;
    if let Some(dir) = &args.out {
        axode::results::check_dir_writable(dir)?;
    }
    recording::check_target(&args.rerun)?;
    let scenario = args.scenes.catalogue().load(&args.scenario)?;
    let scenario = if args.set.is_empty() {
        scenario
    } else {
        let point = axode::sweep::GridPoint::parse_assignments(&args.set)
            .map_err(|e| anyhow::anyhow!("--set: {e}"))?;
        point.apply(&scenario)?
    };
    warn_unsimulated(&scenario.robot);
    let seed = args.seed.unwrap_or(scenario.seed);
    let trials = args.trials.map_or(scenario.trials, |t| t as usize);
    let last_seed = trial_seed(seed, trials.saturating_sub(1));
    // Trial seeds are consecutive and wrap past u64::MAX (run::trial_seed), which is said.
    let wrap = if last_seed < seed {
        ", wrapping past 2^64 - 1 to 0"
    } else {
        ""
    };
    println!(
        "scenario {}: {} ({} trial(s), seeds {}..{}{}, ChaCha8 per sensor)",
        scenario.name, scenario.description, trials, seed, last_seed, wrap
    );
    let methods = &args.methods.methods;
    let name = format!("{} trial 0 (seed {seed})", scenario.name);
    let mut recorder = recording::open(&args.rerun, &name)?;
    let stop = crate::interrupt::on_ctrl_c()?;
    let results = match recorder.as_mut() {
        // The recorded trial runs alone (an observer sees one trial); the others in parallel.
        Some(r) => {
            let first = run_methods_until(&scenario, methods, 0, trial_seed(seed, 0), r, &stop)?;
            let mut all = vec![first];
            all.extend(run_trials_until(
                &scenario,
                methods,
                seed,
                1..trials,
                true,
                &stop,
            )?);
            all
        }
        None => run_trials_until(&scenario, methods, seed, 0..trials, true, &stop)?,
    };
    // Stopped: the trials not started are missing, the one(s) running end incomplete.
    let interrupted = crate::interrupt::interrupted(&stop);
    for r in &results {
        print_trial(&scenario, r, trials > 1);
    }
    // The results first: a recording that fails to finish leaves them written.
    if let Some(dir) = &args.out {
        for r in &results {
            let (mu_name, truth_name) = trial_csv_names(r);
            let (mut mu, mut truth) = (Vec::new(), Vec::new());
            write_trial_csvs(r, &mut mu, &mut truth)?;
            axode::results::write_atomic(&dir.join(mu_name), &mu)?;
            axode::results::write_atomic(&dir.join(truth_name), &truth)?;
        }
        println!("CSVs written to {}", dir.display());
    }
    if let Some(path) = &args.json {
        let doc = trials_json_marked(&results, interrupted && results.len() < trials);
        write_output(path, &doc, "results")?;
    }
    if interrupted {
        anyhow::bail!(
            "interrupted: {} of {trials} trial(s) ran, {} of them to the end; what was done is \
             written, marked incomplete",
            results.len(),
            results.iter().filter(|r| !r.incomplete).count()
        );
    }
    recording::finish(recorder, &args.rerun)
}

fn print_trial(scenario: &axode::scenario::Scenario, r: &TrialResult, header: bool) {
    if header {
        println!("--- trial {} (seed {})", r.trial, r.seed);
    }
    for g in &r.ground_truth {
        println!(
            "segment {}: first true contact at {:.3} s, disk {} (σ = {:.1} mm)",
            g.segment,
            g.first_contact_s,
            g.disk,
            g.sigma_m * 1e3
        );
    }
    if r.methods.is_empty() {
        print!("{}", r.results.to_text());
        for l in &r.latency_s {
            println!("segment {}: latency {:.3} s", l.segment, l.latency_s);
        }
    }
    for m in &r.methods {
        println!("=== method {}", m.results.method.label);
        print!("{}", m.results.to_text());
        for l in &m.latency_s {
            println!("segment {}: latency {:.3} s", l.segment, l.latency_s);
        }
    }
    if let Some(d) = &r.decoupling {
        print!("{}", d.to_text());
    }
    if let Some(t) = &r.tracking {
        println!(
            "tracking (seed 001's eq 15, x–y): mean {:.2} mm, max {:.2} mm on the sensed tip over \
             {} samples; the true tip: mean {:.2} mm, max {:.2} mm",
            t.mean_error_mm, t.max_error_mm, t.samples, t.true_mean_error_mm, t.true_max_error_mm
        );
    }
    // The expectations of the methods this run ran (`axode check` runs them all).
    let mut ran = scenario.clone();
    ran.expect
        .methods
        .retain(|m| r.methods.iter().any(|d| d.results.method.label == m.label));
    let v = check_trial(&ran, r);
    if !v.passed {
        println!("expectations missed: {}", v.failures.join("; "));
    }
}

pub fn check(args: CheckArgs) -> Result<()> {
    let catalogue = args.scenes.catalogue();
    let names: Vec<String> = if args.scenarios.is_empty() {
        catalogue.entries()?.into_iter().map(|e| e.name).collect()
    } else {
        args.scenarios.clone()
    };
    let mut missed = 0;
    println!("{:<22} {:>6} {:>6}  result", "scenario", "trial", "seed");
    for name in &names {
        let scenario = catalogue.load(name)?;
        warn_unsimulated(&scenario.robot);
        let trials = args
            .max_trials
            .map_or(scenario.trials, |m| (m as usize).min(scenario.trials));
        let methods = check_methods(&scenario);
        for r in run_trials_with(&scenario, &methods, scenario.seed, 0..trials, true)? {
            let v = check_trial(&scenario, &r);
            if !v.passed {
                missed += 1;
            }
            println!(
                "{:<22} {:>6} {:>6}  {}",
                scenario.name,
                v.trial,
                v.seed,
                if v.passed {
                    "pass".to_string()
                } else {
                    format!("MISS: {}", v.failures.join("; "))
                }
            );
        }
    }
    if missed > 0 {
        bail!("{missed} trial(s) missed their expectations");
    }
    println!("all expectations met");
    Ok(())
}
