//! `axode sweep` and `axode merge`: Monte Carlo studies and their shards.

use anyhow::Result;
use axode::sweep::{self, Summary, SweepOptions, SweepOutcome};

use crate::args::{MergeArgs, SweepArgs};

pub fn sweep(args: SweepArgs) -> Result<()> {
    // Before any trial: a sweep of hours must not find out at its end that it cannot write.
    axode::results::check_dir_creatable(&args.out)?;
    let options = SweepOptions {
        out_dir: args.out.clone(),
        shard: args.shard,
        progress: true,
    };
    let stop = crate::interrupt::on_ctrl_c()?;
    let outcome = sweep::run_sweep_until(&args.spec, &args.scenes.catalogue(), &options, &stop)?;
    println!(
        "sweep {}{}: {} trials ({} run now, {} done before)",
        args.spec.display(),
        args.shard.map_or(String::new(), |s| format!(", shard {s}")),
        outcome.trials,
        outcome.ran,
        outcome.resumed
    );
    report(&outcome);
    if outcome.incomplete {
        crate::interrupt::interrupted(&stop);
        anyhow::bail!(
            "interrupted: {} trial(s) of {} done; summary.json says incomplete; the same command \
             goes on from them",
            outcome.ran + outcome.resumed,
            outcome.trials
        );
    }
    Ok(())
}

pub fn merge(args: MergeArgs) -> Result<()> {
    axode::results::check_dir_creatable(&args.out)?;
    let outcome = sweep::merge(&args.dirs, &args.out, &args.scenes.catalogue())?;
    println!(
        "merged {} directories: {} trials",
        args.dirs.len(),
        outcome.trials
    );
    report(&outcome);
    Ok(())
}

fn report(outcome: &SweepOutcome) {
    print!("{}", table(&outcome.summary));
    for f in &outcome.files {
        println!("written {}", f.display());
    }
}

/// One line per method configuration: what a reader compares first.
fn table(summary: &Summary) -> String {
    let width = summary
        .configs
        .iter()
        .map(|c| c.label.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let mut out = format!(
        "{:width$}  {:>9}  {:>9}  {:>9}  {:>9}  {:>11}  {:>8}\n",
        "method", "detected", "median s", "p95 s", "false al.", "false al./h", "loc ±1"
    );
    let opt =
        |x: Option<f64>, digits: usize| x.map_or("-".to_string(), |v| format!("{v:.digits$}"));
    for c in &summary.configs {
        out.push_str(&format!(
            "{:width$}  {:>9}  {:>9}  {:>9}  {:>9}  {:>11}  {:>8}\n",
            c.label,
            format!("{}/{}", c.figures.detected, c.figures.touched),
            opt(c.figures.latency.median_s, 3),
            opt(c.figures.latency.p95_s, 3),
            c.figures.false_alarms.count,
            opt(c.figures.false_alarms.per_hour, 1),
            format!(
                "{}/{}",
                c.figures.localization.within_one, c.figures.localization.localized
            ),
        ));
    }
    out
}
