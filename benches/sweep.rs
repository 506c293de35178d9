//! What simulate-once-evaluate-many saves a sweep: one trial of `single-seg1` scored by eight
//! configurations of the paper's method (its ε grid), simulated once with all eight watching the
//! same samples (what `axode sweep` does) against simulated once per configuration; and one
//! trial with one method, the figure a user's `axode run` costs. Each iteration pre-rolls once,
//! as the first trial of a process does. Run with
//! `cargo bench --bench sweep`; the last figures are in docs/sweeps.md.

use axode::method::MethodConfig;
use axode::observe::NoObserver;
use axode::run::{forget_preroll, run_methods};
use axode::scenario::Catalogue;
use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let scenario = Catalogue::Embedded
        .load("single-seg1")
        .expect("single-seg1 loads");
    let configs: Vec<MethodConfig> = [4, 6, 8, 10, 12, 14, 16, 18]
        .iter()
        .map(|e| MethodConfig::parse(&format!("paper:epsilon_mm={e}")).expect("a valid method"))
        .collect();
    let mut group = c.benchmark_group("sweep_trial");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("one_method", |b| {
        b.iter(|| {
            forget_preroll();
            run_methods(&scenario, &configs[..1], 0, 1, &mut NoObserver).expect("runs")
        })
    });
    group.bench_function("eight_configs_simulated_once", |b| {
        b.iter(|| {
            forget_preroll();
            run_methods(&scenario, &configs, 0, 1, &mut NoObserver).expect("runs")
        })
    });
    // As a sweep does for a scene with a reaction: the first simulation pre-rolls, the other
    // seven start from its pre-roll.
    group.bench_function("eight_configs_simulated_each", |b| {
        b.iter(|| {
            forget_preroll();
            for m in &configs {
                run_methods(&scenario, std::slice::from_ref(m), 0, 1, &mut NoObserver)
                    .expect("runs");
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
