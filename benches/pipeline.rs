//! Cost of the streaming pipeline and of Algorithm 2.
//!
//! Run with `cargo bench --bench pipeline`. The measurement is kept short (3 s per benchmark,
//! 20 samples) so the whole run takes well under a minute on a small machine.
//!
//! * `pipeline_per_sample/{savitzky-golay,difference}`: one full pass of a fresh [`Pipeline`]
//!   (3 segments, bajo2012) over a synthetic 80 Hz log of the paper's trajectory (7 s, 561
//!   samples, jitter 0.1 mm / 0.1°, a contact at segment 2 disk 4 from 3.0 s, so the pass
//!   includes a detection and its localization). The throughput is set to the number of samples,
//!   so criterion's `thrpt` line gives samples per second and `time / 561` is the per-sample
//!   cost. A sample feeds all three segments, so the per-segment cost is the per-sample cost
//!   divided by 3. Building the pipeline is in the untimed setup.
//! * `fit_per_sample/{streaming,refit}`: the default 0.6 s quadratic fit alone over segment 2's
//!   relative poses of the same log: the streaming [`SavitzkyGolay`] against the reference
//!   [`SavitzkyGolayRefit`] it replaced (time / 561 is one fit's cost per sample).
//! * `localize_window/segment2`: Algorithm 2 ([`localize`]) on a 0.5 s window at 80 Hz (41
//!   instants) of segment 2 (7 disks, 8 candidates), with sensed ISA points from the segment's
//!   own constrained model at the true contact plus a sub-millimetre perturbation.
//! * `beam_fit/{contact_at_disk_4,free}`: one of `beam`'s per-sample fits on segment 2
//!   ([`BeamSegment::fit_point_load`]): the end pose its model gives under 0.5 N at disk 4,
//!   nudged by 0.1 mm, fitted with a force at disk 4 and without one. `beam` runs N + 1 of them
//!   per segment and sample while its evidence gathers.

use axode::estimate::{
    EstimatorConfig, FitMode, RelativePose, SavitzkyGolay, SavitzkyGolayRefit, TwistEstimator,
    DEFAULT_ORDER, DEFAULT_WINDOW_S,
};
use axode::kinematics::{
    expected_isa, BeamSegment, Bend, ConstrainedSegment, FitScales, PointLoad,
};
use axode::localize::{localize, Aggregate, WindowSample};
use axode::math::Vec3;
use axode::pipeline::{Pipeline, PipelineConfig, SegmentSensors};
use axode::robot::Robot;
use axode::sample::Sample;
use axode::synth::{synthesize, ContactSpec, NoiseSpec, SynthConfig};
use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

const RATE_HZ: f64 = 80.0;
const CONTACT_SEGMENT: usize = 2;
const CONTACT_DISK: usize = 4;
const CONTACT_AT_S: f64 = 3.0;
const WINDOW_S: f64 = 0.5;

fn robot() -> Robot {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/robots/bajo2012.toml");
    Robot::load(&path).expect("bajo2012 robot file loads")
}

/// The paper's trajectory at 80 Hz for 7 s, 0.1 mm / 0.1° jitter, contact at segment 2 disk 4.
fn synthetic_log(robot: &Robot) -> Vec<Sample> {
    let mut config = SynthConfig::paper(robot, RATE_HZ);
    config.contacts = vec![ContactSpec {
        segment: CONTACT_SEGMENT,
        disk: CONTACT_DISK,
        at_s: CONTACT_AT_S,
    }];
    config.noise = NoiseSpec {
        position_m: 0.1e-3,
        rotation_rad: 0.1_f64.to_radians(),
        dropout_probability: 0.0,
    };
    synthesize(robot, &config).expect("synthetic log")
}

fn run_pass(mut pipeline: Pipeline, samples: &[Sample]) -> Pipeline {
    for s in samples {
        black_box(pipeline.push(black_box(s)).expect("push"));
    }
    pipeline
}

fn bench_pipeline(c: &mut Criterion) {
    let robot = robot();
    let samples = synthetic_log(&robot);
    let estimators = [
        ("savitzky-golay", EstimatorConfig::default()),
        ("difference", EstimatorConfig::Difference),
    ];

    let mut group = c.benchmark_group("pipeline_per_sample");
    group.throughput(Throughput::Elements(samples.len() as u64));
    for (name, estimator) in estimators {
        let config = PipelineConfig::with_estimator(estimator);
        // Check once, untimed, that the pass does what it is meant to measure.
        let done = run_pass(Pipeline::new(&robot, &config).expect("pipeline"), &samples);
        let detected = done
            .outcomes()
            .iter()
            .any(|o| o.segment == CONTACT_SEGMENT && o.detection.is_some());
        eprintln!(
            "pipeline_per_sample/{name}: {} ({} samples, segment {CONTACT_SEGMENT} detected: \
             {detected})",
            done.estimator_name(),
            samples.len()
        );
        group.bench_function(name, |b| {
            b.iter_batched(
                || Pipeline::new(&robot, &config).expect("pipeline"),
                |p| run_pass(p, &samples),
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

fn bench_fit(c: &mut Criterion) {
    let robot = robot();
    let samples = synthetic_log(&robot);
    let sensors = SegmentSensors::of(&robot, CONTACT_SEGMENT);
    let poses: Vec<RelativePose> = samples
        .iter()
        .filter_map(|s| sensors.relative(s).map(|(_, r)| r))
        .collect();
    let pass = |mut est: Box<dyn TwistEstimator>| {
        for p in &poses {
            black_box(est.push(black_box(p)));
        }
        est
    };
    let streaming = || -> Box<dyn TwistEstimator> {
        Box::new(SavitzkyGolay::new(DEFAULT_WINDOW_S, DEFAULT_ORDER, FitMode::Causal).unwrap())
    };
    let refit = || -> Box<dyn TwistEstimator> {
        Box::new(SavitzkyGolayRefit::new(DEFAULT_WINDOW_S, DEFAULT_ORDER, FitMode::Causal).unwrap())
    };
    let mut group = c.benchmark_group("fit_per_sample");
    group.throughput(Throughput::Elements(poses.len() as u64));
    group.bench_function("streaming", |b| {
        b.iter_batched(streaming, pass, BatchSize::SmallInput)
    });
    group.bench_function("refit", |b| {
        b.iter_batched(refit, pass, BatchSize::SmallInput)
    });
    group.finish();
}

fn bench_localize(c: &mut Criterion) {
    let robot = robot();
    let samples = synthetic_log(&robot);
    let i = CONTACT_SEGMENT - 1;
    let seg = &robot.segments[i];
    let first = (CONTACT_AT_S * RATE_HZ).round() as usize;
    let count = (WINDOW_S * RATE_HZ).round() as usize + 1;
    let window_samples = &samples[first..first + count];
    let psi_at_contact = window_samples[0].psi[i];

    // Sensed ISA points: the true constrained model's, nudged by up to 0.5 mm.
    let truth = ConstrainedSegment::new(
        seg.length_m,
        seg.sigma_of_disk_m(CONTACT_DISK),
        psi_at_contact,
    )
    .expect("constrained model");
    let window: Vec<WindowSample> = window_samples
        .iter()
        .enumerate()
        .map(|(n, s)| {
            let (psi, psi_dot) = (s.psi[i], s.psi_dot[i]);
            let point = expected_isa(&truth, psi, psi_dot).map_or(Vec3::zeros(), |a| a.point);
            let t = n as f64;
            let nudge = 0.5e-3 * Vec3::new(t.sin(), (1.3 * t).cos(), (0.7 * t).sin());
            WindowSample {
                psi,
                psi_dot,
                sensed_isa_point: point + nudge,
                base: None,
            }
        })
        .collect();
    let found = localize(
        seg.length_m,
        seg.disks,
        psi_at_contact,
        &window,
        Aggregate::Mean,
    )
    .expect("localize")
    .map(|l| l.disk);
    eprintln!(
        "localize_window/segment2: {} instants, {} candidates, localized at disk {found:?} \
         (truth {CONTACT_DISK})",
        window.len(),
        seg.disks + 1
    );

    let mut group = c.benchmark_group("localize_window");
    group.bench_function("segment2", |b| {
        b.iter(|| {
            localize(
                black_box(seg.length_m),
                black_box(seg.disks),
                black_box(psi_at_contact),
                black_box(&window),
                Aggregate::Mean,
            )
        })
    });
    group.finish();
}

fn bench_beam_fit(c: &mut Criterion) {
    let robot = robot();
    let beam = BeamSegment::of(&robot.segments[CONTACT_SEGMENT - 1]);
    let commanded = Bend { x: 0.3, y: -0.2 };
    let load = PointLoad {
        disk: CONTACT_DISK,
        force_in_b: Vec3::new(0.3, -0.4, 0.05),
    };
    let mut end_in_b = beam.shape(commanded, Some(&load)).disks_in_b[beam.gaps];
    end_in_b.translation.vector += Vec3::new(1e-4, -0.5e-4, 0.0);
    let scales = FitScales {
        position_m: 0.2e-3,
        angle_rad: 0.2_f64.to_radians(),
        bend_rad: 1_f64.to_radians(),
        force_n: 1.0,
    };
    let mut group = c.benchmark_group("beam_fit");
    for (name, disk) in [("contact_at_disk_4", Some(CONTACT_DISK)), ("free", None)] {
        group.bench_function(name, |b| {
            b.iter(|| beam.fit_point_load(black_box(&end_in_b), commanded, disk, &scales))
        });
    }
    group.finish();
}

fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
}

criterion_group! {
    name = benches;
    config = config();
    targets = bench_pipeline, bench_fit, bench_localize, bench_beam_fit
}
criterion_main!(benches);
