//! What a user waits for: one whole trial of `free-motion` (pre-roll, physics, virtual trackers,
//! pipeline, scoring) through the entry point `axode run free-motion --trials 1` calls, and the
//! same trial through the sweep's simulate-once-evaluate-many path (`axode sweep`'s
//! [`plan_rows`]) scored by 1 and by 10 configurations of the paper's method, whose difference
//! is the marginal cost of one more method on a simulated trial; and a further trial of the
//! scene, which starts from the first one's pre-roll. Run with
//! `cargo bench --bench trial`; the last figures are in docs/measurements.md ("Whole-trial
//! throughput").
//!
//! Criterion reports trials per second (a trial runs on one core, so trials per core-second);
//! the real-time factor is the scene's 7 simulated seconds (8.5 with the 1.5 s pre-roll) times
//! that rate.

use axode::observe::NoObserver;
use axode::run::{forget_preroll, run_methods, run_trials_with};
use axode::scenario::Catalogue;
use axode::sweep::{plan_rows, Plan, SweepSpec};
use criterion::{criterion_group, criterion_main, Criterion, SamplingMode, Throughput};
use std::path::Path;
use std::time::Duration;

/// A one-trial sweep of `free-motion` (seed 1) scored by `methods` (TOML strings).
fn plan(methods: &[String]) -> Plan {
    let text = format!(
        "scenes = [\"free-motion\"]\nseeds = [1]\nmethods = [{}]\n",
        methods.join(", ")
    );
    let path = Path::new("bench-trial.toml");
    let spec = SweepSpec::from_toml_str(&text, path).expect("a valid spec");
    Plan::new(&spec, path, &Catalogue::Embedded).expect("the spec plans")
}

fn bench(c: &mut Criterion) {
    let scenario = Catalogue::Embedded
        .load("free-motion")
        .expect("free-motion loads");
    let seed = scenario.seed;
    let one = plan(&["\"paper\"".to_string()]);
    let ten = plan(
        &(4..14)
            .map(|e| format!("\"paper:epsilon_mm={e}\""))
            .collect::<Vec<_>>(),
    );
    assert_eq!(ten.methods.len(), 10, "ten distinct configurations");
    let mut group = c.benchmark_group("trial_free_motion");
    // A trial takes most of a second: flat sampling (the same iteration count in every
    // sample) keeps ten samples near ten trials instead of criterion's 1 + 2 + … + 10.
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .measurement_time(Duration::from_secs(10))
        .throughput(Throughput::Elements(1));
    // `axode run free-motion --trials 1` without a recording: the scene's own method, no
    // progress bar (one trial shows none), and a pre-roll of its own, as a process's first
    // trial has (so have the sweep benches below).
    group.bench_function("axode_run", |b| {
        b.iter(|| {
            forget_preroll();
            run_trials_with(&scenario, &[], seed, 0..1, false).expect("runs")
        })
    });
    // The same trial on this thread, with a pre-roll of its own and as a further trial of the
    // scene, which starts from the first one's (`axode run`'s pool may run a trial on any of
    // its threads, each with its own pre-roll, so these two run here).
    group.bench_function("trial_own_preroll", |b| {
        b.iter(|| {
            forget_preroll();
            run_methods(&scenario, &[], 0, seed, &mut NoObserver).expect("runs")
        })
    });
    group.bench_function("further_trial", |b| {
        b.iter(|| run_methods(&scenario, &[], 0, seed, &mut NoObserver).expect("runs"))
    });
    group.bench_function("sweep_one_method", |b| {
        b.iter(|| {
            forget_preroll();
            plan_rows(&one, None).expect("runs")
        })
    });
    group.bench_function("sweep_ten_methods", |b| {
        b.iter(|| {
            forget_preroll();
            plan_rows(&ten, None).expect("runs")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
