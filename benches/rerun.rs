//! What a Rerun recording costs a run: one trial of single-seg2 (cut to 4 s: the contact at
//! 3.0 s, its detection and localization) without a recording, recorded into memory, and saved
//! to an .rrd file. Run with `cargo bench --bench rerun`; the ratio of the times is the cost
//! (docs/measurements.md).

use axode::run::{run_scenario, run_scenario_observed};
use axode::scenario::Scenario;
use axode::sinks::rerun::{open, RerunSink, RerunTarget};
use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;

fn scenario() -> Scenario {
    let path = format!("{}/scenes/single-seg2.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::load(path.as_ref()).expect("single-seg2 loads");
    s.duration_s = 4.0;
    s
}

fn bench(c: &mut Criterion) {
    let s = scenario();
    let dir = tempfile::tempdir().expect("a temp dir");
    let mut group = c.benchmark_group("run_single_seg2_4s");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    group.bench_function("no_recording", |b| {
        b.iter(|| run_scenario(&s, 0, s.seed).expect("runs"))
    });
    group.bench_function("memory_recording", |b| {
        b.iter(|| {
            let (rec, storage) = rerun::RecordingStreamBuilder::new("axode-bench")
                .memory()
                .expect("a memory recording");
            let mut sink = RerunSink::new(rec);
            let r = run_scenario_observed(&s, 0, s.seed, &mut sink).expect("runs");
            sink.finish(Duration::from_secs(60)).expect("recorded");
            drop(sink);
            (r, storage.take().len())
        })
    });
    group.bench_function("save_rrd", |b| {
        let target = RerunTarget {
            save: Some(dir.path().join("bench.rrd")),
            ..RerunTarget::default()
        };
        b.iter(|| {
            let mut sink = open("bench", &target)
                .expect("opens")
                .sink
                .expect("a file sink");
            let r = run_scenario_observed(&s, 0, s.seed, &mut sink).expect("runs");
            sink.finish(Duration::from_secs(60)).expect("saved");
            r
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
