//! Seed sweep of the pipeline on synthetic logs: false detections in free motion, and latency
//! and localization error for contacts at every disk of every segment.
//! `cargo run --release --example sweep -- RATE_HZ JITTER_MM JITTER_DEG WINDOW_S ORDER SEEDS`
//! (ORDER 0: the backward difference). Contacts start at 2.5 + 0.1·seed s, 5 seeds per disk.
use axode::estimate::{EstimatorConfig, FitMode};
use axode::pipeline::{Pipeline, PipelineConfig};
use axode::robot::Robot;
use axode::synth::{synthesize, ContactSpec, SynthConfig};

fn main() {
    let a: Vec<f64> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    let (rate, jmm, jdeg, win, order, seeds) = (a[0], a[1], a[2], a[3], a[4] as usize, a[5] as u64);
    let robot = Robot::load("scenes/robots/bajo2012.toml".as_ref()).unwrap();
    // ORDER 0 selects the paper's backward difference instead of a Savitzky–Golay fit.
    let estimator = if order == 0 {
        EstimatorConfig::Difference
    } else {
        EstimatorConfig::SavitzkyGolay {
            window_s: win,
            order,
            mode: FitMode::Causal,
        }
    };
    let pc = PipelineConfig::with_estimator(estimator);
    let run = |contacts: Vec<ContactSpec>, seed: u64| {
        let mut cfg = SynthConfig::paper(&robot, rate);
        cfg.noise.position_m = jmm * 1e-3;
        cfg.noise.rotation_rad = jdeg.to_radians();
        cfg.seed = seed;
        cfg.contacts = contacts;
        let samples = synthesize(&robot, &cfg).unwrap();
        let mut p = Pipeline::new(&robot, &pc).unwrap();
        for s in &samples {
            p.push(s).unwrap();
        }
        p.outcomes()
    };
    let mut false_free = 0;
    for seed in 0..seeds {
        false_free += run(vec![], seed)
            .iter()
            .filter(|o| o.detection.is_some())
            .count();
    }
    println!("free motion: {false_free} false detections over {seeds} seeds");
    for seg in 1..=3 {
        let disks = robot.segments[seg - 1].disks;
        let (mut lat, mut err, mut wrong, mut missed) = (vec![], vec![], 0, 0);
        for disk in 1..=disks {
            for seed in 0..seeds.min(5) {
                let at_s = 2.5 + 0.1 * seed as f64;
                let out = run(
                    vec![ContactSpec {
                        segment: seg,
                        disk,
                        at_s,
                    }],
                    100 + seed,
                );
                wrong += out
                    .iter()
                    .filter(|o| o.segment != seg && o.detection.is_some())
                    .count();
                match (&out[seg - 1].detection, &out[seg - 1].localization) {
                    (Some(d), Some(l)) => {
                        lat.push(d.detected_available_s - at_s);
                        err.push((l.disk as i64 - disk as i64).abs());
                    }
                    _ => missed += 1,
                }
            }
        }
        lat.sort_by(f64::total_cmp);
        let exact = err.iter().filter(|&&e| e == 0).count();
        let within1 = err.iter().filter(|&&e| e <= 1).count();
        println!(
            "segment {seg}: {} runs, missed {missed}, other segments detected {wrong}, latency median {:.3} max {:.3} s, exact {exact}, within ±1 {within1}, worst {}",
            lat.len() + missed,
            lat.get(lat.len() / 2).copied().unwrap_or(f64::NAN),
            lat.last().copied().unwrap_or(f64::NAN),
            err.iter().max().copied().unwrap_or(-1)
        );
    }
}
