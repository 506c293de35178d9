//! Algorithms 1–2 and the pipeline on logs from the project's own forward model.

use axode::detect::Detection;
use axode::estimate::{EstimatorConfig, FitMode};
use axode::localize::Aggregate;
use axode::math::{Iso3, Quat, Vec3};
use axode::pipeline::{read_detection_order, Pipeline, PipelineConfig, SegmentOutcome};
use axode::robot::Robot;
use axode::sample::Sample;
use axode::synth::{synthesize, ContactSpec, SynthConfig};

fn robot(name: &str) -> Robot {
    let path = format!("{}/scenes/robots/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Robot::load(path.as_ref()).unwrap()
}

fn run(robot: &Robot, samples: &[Sample], config: &PipelineConfig) -> Vec<SegmentOutcome> {
    let mut p = Pipeline::new(robot, config).unwrap();
    for s in samples {
        p.push(s).unwrap();
    }
    p.outcomes()
}

/// The disk the pipeline localizes on segment `k`, with thresholds low enough that a contact at
/// any disk is detected (the paper's ε miss the proximal disks, whose pull on the end disk's
/// screw axis is small): Algorithm 2 runs on the detection window the pipeline itself chose.
fn pipeline_localizes(
    robot: &Robot,
    samples: &[Sample],
    k: usize,
    estimator: EstimatorConfig,
) -> usize {
    let config = PipelineConfig {
        epsilon_m: Some(vec![LOW_EPSILON_M; robot.n_segments()]),
        ..PipelineConfig::with_estimator(estimator)
    };
    let out = run(robot, samples, &config);
    for o in &out {
        assert_eq!(
            o.detection.is_some(),
            o.segment == k,
            "segment {}",
            o.segment
        );
    }
    out[k - 1]
        .localization
        .as_ref()
        .expect("a detected segment is localized")
        .disk
}

/// ε for [`pipeline_localizes`], m: below what a contact at disk 1 adds to μ_k, and above the
/// untouched segments' μ_k in these logs (its assertion that only segment k detects checks
/// that).
const LOW_EPSILON_M: f64 = 2e-3;

fn contact_log(
    robot: &Robot,
    k: usize,
    disk: usize,
    at_s: f64,
    jitter: f64,
    seed: u64,
) -> Vec<Sample> {
    let mut cfg = SynthConfig::paper(robot, 40.0);
    cfg.contacts = vec![ContactSpec {
        segment: k,
        disk,
        at_s,
    }];
    cfg.noise.position_m = jitter * 1e-3;
    cfg.noise.rotation_rad = jitter.to_radians();
    cfg.seed = seed;
    synthesize(robot, &cfg).unwrap()
}

#[test]
fn algorithm_2_finds_every_disk_of_every_segment_noise_free() {
    let robot = robot("bajo2012");
    for k in 1..=3 {
        for disk in 1..=robot.segments[k - 1].disks {
            let samples = contact_log(&robot, k, disk, 3.0, 0.0, 0);
            let found = pipeline_localizes(&robot, &samples, k, EstimatorConfig::Difference);
            assert_eq!(found, disk, "segment {k} disk {disk}");
        }
    }
}

#[test]
fn algorithm_2_is_within_one_disk_with_white_noise() {
    let robot = robot("bajo2012");
    let sg = EstimatorConfig::SavitzkyGolay {
        window_s: 0.4,
        order: 2,
        mode: FitMode::Centred,
    };
    for k in 1..=3 {
        for disk in 1..=robot.segments[k - 1].disks {
            for seed in 0..3 {
                let samples = contact_log(&robot, k, disk, 3.0, 0.03, seed);
                let found = pipeline_localizes(&robot, &samples, k, sg);
                assert!(
                    found.abs_diff(disk) <= 1,
                    "segment {k} disk {disk} seed {seed}: found {found}"
                );
            }
        }
    }
}

#[test]
fn pipeline_detects_the_constrained_segment_only_and_localizes_it() {
    let robot = robot("bajo2012");
    for (k, disk) in [(1, 4), (2, 4), (3, 5), (2, 6)] {
        let samples = contact_log(&robot, k, disk, 3.0, 0.0, 0);
        let out = run(&robot, &samples, &PipelineConfig::default());
        for o in &out {
            assert_eq!(
                o.detection.is_some(),
                o.segment == k,
                "contact at {k}: segment {}",
                o.segment
            );
        }
        let d = out[k - 1].detection.unwrap();
        let latency = d.detected_available_s - 3.0;
        // Q = 0.5 s plus the time μ needs to cross ε.
        assert!((0.5..1.0).contains(&latency), "latency {latency}");
        assert!(
            d.window_start_t_s >= 3.0,
            "no detection evidence before the contact"
        );
        assert_eq!(out[k - 1].localization.as_ref().unwrap().disk, disk);
        let reading = read_detection_order(&out);
        assert_eq!(reading.contacts, vec![k]);
    }
}

#[test]
fn free_motion_detects_nothing_with_jitter() {
    let robot = robot("bajo2012");
    for seed in 0..8 {
        let mut cfg = SynthConfig::paper(&robot, 40.0);
        cfg.noise.position_m = 0.03e-3;
        cfg.noise.rotation_rad = 0.03f64.to_radians();
        cfg.seed = seed;
        let out = run(
            &robot,
            &synthesize(&robot, &cfg).unwrap(),
            &PipelineConfig::default(),
        );
        assert!(
            out.iter().all(|o| o.detection.is_none()),
            "seed {seed}: {out:?}"
        );
    }
}

#[test]
fn a_synthetic_log_that_asks_too_much_is_refused_before_it_is_made() {
    use axode::synth::{SynthError, MAX_SAMPLES};
    let robot = robot("bajo2012");
    let mut cfg = SynthConfig::paper(&robot, 40.0);
    cfg.duration_s = 1e308;
    match synthesize(&robot, &cfg) {
        Err(e @ SynthError::TooLong { max, .. }) => {
            assert_eq!(max, MAX_SAMPLES);
            assert!(e.to_string().contains("1e308 s × 40 Hz"), "{e}");
        }
        other => panic!("{:?}", other.map(|s| s.len())),
    }
    let mut cfg = SynthConfig::paper(&robot, 1e308);
    cfg.duration_s = 1e-300;
    assert!(matches!(
        synthesize(&robot, &cfg),
        Err(SynthError::RateTooHigh { .. })
    ));
    // At the bound it is made: 1000 s at 1000 Hz would be slow here, so the last sample fits.
    let mut cfg = SynthConfig::paper(&robot, 1000.0);
    cfg.duration_s = 0.999;
    assert_eq!(synthesize(&robot, &cfg).unwrap().len(), 1000);
}

#[test]
fn dropouts_are_skipped_not_fatal() {
    let robot = robot("bajo2012");
    let mut cfg = SynthConfig::paper(&robot, 40.0);
    cfg.contacts = vec![ContactSpec {
        segment: 2,
        disk: 4,
        at_s: 3.0,
    }];
    cfg.noise.dropout_probability = 0.1;
    cfg.seed = 3;
    let samples = synthesize(&robot, &cfg).unwrap();
    assert!(samples
        .iter()
        .any(|s| s.sensors.iter().any(Option::is_none)));
    let out = run(&robot, &samples, &PipelineConfig::default());
    assert!(out[1].detection.is_some());
    assert!(out[0].detection.is_none() && out[2].detection.is_none());
    assert_eq!(out[1].localization.as_ref().unwrap().disk, 4);
}

#[test]
fn results_do_not_depend_on_where_the_tracker_frame_is() {
    let robot = robot("bajo2012");
    let mut cfg = SynthConfig::paper(&robot, 40.0);
    cfg.contacts = vec![ContactSpec {
        segment: 2,
        disk: 3,
        at_s: 3.2,
    }];
    let a = run(
        &robot,
        &synthesize(&robot, &cfg).unwrap(),
        &PipelineConfig::default(),
    );
    cfg.base_in_tracker = Iso3::from_parts(
        Vec3::new(-0.3, 0.5, 0.1).into(),
        Quat::from_scaled_axis(Vec3::new(1.0, 2.0, -0.5)),
    );
    let b = run(
        &robot,
        &synthesize(&robot, &cfg).unwrap(),
        &PipelineConfig::default(),
    );
    let (da, db) = (a[1].detection.unwrap(), b[1].detection.unwrap());
    assert_eq!(da.detected_available_s, db.detected_available_s);
    let (la, lb) = (
        a[1].localization.as_ref().unwrap(),
        b[1].localization.as_ref().unwrap(),
    );
    assert_eq!(la.disk, lb.disk);
    for (x, y) in la.candidates.iter().zip(&lb.candidates) {
        assert!((x.mean_smd_m.unwrap() - y.mean_smd_m.unwrap()).abs() < 1e-9);
    }
}

#[test]
fn median_aggregate_also_localizes() {
    let robot = robot("bajo2012");
    let samples = contact_log(&robot, 2, 5, 3.0, 0.0, 0);
    let config = PipelineConfig {
        aggregate: Aggregate::Median,
        ..PipelineConfig::default()
    };
    let out = run(&robot, &samples, &config);
    let loc = out[1].localization.as_ref().unwrap();
    assert_eq!(loc.aggregate, Some(Aggregate::Median));
    assert_eq!(loc.disk, 5);
}

fn outcome(segment: usize, detected_at: Option<f64>) -> SegmentOutcome {
    SegmentOutcome {
        segment,
        monitored: true,
        detection: detected_at.map(|t| Detection {
            window_start_t_s: t - 0.5,
            window_start_available_s: t - 0.5,
            detected_t_s: t,
            detected_available_s: t,
        }),
        localization: None,
        threshold: None,
        unmonitored_s: Vec::new(),
        pending: None,
    }
}

#[test]
fn detection_order_reads_as_section_viii_b() {
    // Fig 8: segment 2 first, then segment 1: one contact at segment 2.
    let r = read_detection_order(&[
        outcome(1, Some(15.0)),
        outcome(2, Some(14.9)),
        outcome(3, None),
    ]);
    assert_eq!(r.order, vec![2, 1]);
    assert_eq!(r.contacts, vec![2]);
    assert_eq!(r.affected.len(), 1);
    assert_eq!((r.affected[0].segment, r.affected[0].by), (1, 2));
    // Fig 10: segment 1 first, then segment 2: two contacts.
    let r = read_detection_order(&[
        outcome(1, Some(14.2)),
        outcome(2, Some(15.0)),
        outcome(3, None),
    ]);
    assert_eq!(r.order, vec![1, 2]);
    assert_eq!(r.contacts, vec![1, 2]);
    assert!(r.affected.is_empty());
    // Fig 9: segment 3 first, both proximal ones after it.
    let r = read_detection_order(&[
        outcome(1, Some(15.2)),
        outcome(2, Some(15.1)),
        outcome(3, Some(14.95)),
    ]);
    assert_eq!(r.contacts, vec![3]);
    assert_eq!(
        r.affected
            .iter()
            .map(|a| (a.segment, a.by))
            .collect::<Vec<_>>(),
        vec![(2, 3), (1, 2)]
    );
    let none = read_detection_order(&[outcome(1, None)]);
    assert!(none.contacts.is_empty() && none.order.is_empty());
    assert_eq!(none.text, "no contact detected");
}

/// A segment without a tracked base and end disk watched nothing: its silence is not "no
/// contact".
#[test]
fn silence_on_an_unmonitored_segment_is_not_read_as_no_contact() {
    let unwatched = |k| SegmentOutcome {
        monitored: false,
        ..outcome(k, None)
    };
    let none = read_detection_order(&[unwatched(1), unwatched(2)]);
    assert!(none.contacts.is_empty());
    assert!(
        none.text.contains("no segment is monitored"),
        "{}",
        none.text
    );
    let some = read_detection_order(&[outcome(1, None), unwatched(2), unwatched(3)]);
    assert!(
        some.text
            .contains("no contact detected; segment(s) 2, 3 not monitored"),
        "{}",
        some.text
    );
}

#[test]
fn two_contacts_proximal_first_are_read_as_two() {
    let robot = robot("bajo2012");
    let mut cfg = SynthConfig::paper(&robot, 40.0);
    cfg.contacts = vec![
        ContactSpec {
            segment: 1,
            disk: 5,
            at_s: 2.6,
        },
        ContactSpec {
            segment: 2,
            disk: 5,
            at_s: 3.4,
        },
    ];
    let out = run(
        &robot,
        &synthesize(&robot, &cfg).unwrap(),
        &PipelineConfig::default(),
    );
    let reading = read_detection_order(&out);
    assert_eq!(reading.order, vec![1, 2], "{out:?}");
    assert_eq!(reading.contacts, vec![1, 2]);
}

#[test]
fn the_example_log_is_what_synth_makes_from_its_seed() {
    // scenes/logs/bajo2012-seg2-disk4.csv is
    // `axode synth --robot scenes/robots/bajo2012.toml --out … --contact 2:4@3.0
    //  --jitter-mm 0.03 --jitter-deg 0.03 --seed 1`; regenerating it must give the same bytes.
    let robot = robot("bajo2012");
    let mut cfg = SynthConfig::paper(&robot, 40.0);
    cfg.contacts = vec![ContactSpec {
        segment: 2,
        disk: 4,
        at_s: 3.0,
    }];
    cfg.noise.position_m = 0.03e-3;
    cfg.noise.rotation_rad = 0.03f64.to_radians();
    cfg.seed = 1;
    let mut bytes = Vec::new();
    axode::replay::write_log(&mut bytes, &synthesize(&robot, &cfg).unwrap(), 3).unwrap();
    let path = format!(
        "{}/scenes/logs/bajo2012-seg2-disk4.csv",
        env!("CARGO_MANIFEST_DIR")
    );
    assert!(
        std::fs::read(path).unwrap() == bytes,
        "example log differs from its regeneration"
    );
}

/// Algorithm 2 scores the short localization fit; the detector keeps its long one. Noise-free,
/// every disk the detector sees is then localized exactly, as it is with one 0.4 s fit for both.
/// Scoring the detector's own 0.6 s fit instead (the window reaches back before the contact)
/// moves some of them a disk: that is what the separate window is for.
#[test]
fn the_localization_window_keeps_noise_free_localization_exact() {
    let robot = robot("bajo2012");
    let own = PipelineConfig {
        localization_window_s: None,
        ..PipelineConfig::default()
    };
    let (mut exact, mut exact_own, mut detected) = (0, 0, 0);
    for k in 1..=3 {
        for disk in 1..=robot.segments[k - 1].disks {
            let samples = contact_log(&robot, k, disk, 3.0, 0.0, 0);
            let split = run(&robot, &samples, &PipelineConfig::default());
            let Some(loc) = &split[k - 1].localization else {
                continue;
            };
            detected += 1;
            exact += usize::from(loc.disk == disk);
            let one = run(&robot, &samples, &own);
            // The localization window changes nothing the detector does.
            assert_eq!(split[k - 1].detection, one[k - 1].detection);
            exact_own += usize::from(one[k - 1].localization.as_ref().unwrap().disk == disk);
        }
    }
    assert!(detected >= 12, "{detected} of 20 contacts detected");
    assert_eq!(exact, detected, "every detected contact exact");
    assert!(exact_own < detected, "{exact_own} of {detected}");
}

/// A localization window equal to the detector's is the detector's own twists, to the bit.
#[test]
fn a_localization_window_equal_to_the_detectors_is_the_detectors_own() {
    let robot = robot("bajo2012");
    let samples = contact_log(&robot, 2, 5, 3.0, 0.05, 3);
    let EstimatorConfig::SavitzkyGolay { window_s, .. } = EstimatorConfig::default() else {
        panic!("the default is a Savitzky–Golay fit")
    };
    let same = PipelineConfig {
        localization_window_s: Some(window_s),
        ..PipelineConfig::default()
    };
    let own = PipelineConfig {
        localization_window_s: None,
        ..PipelineConfig::default()
    };
    assert_eq!(run(&robot, &samples, &same), run(&robot, &samples, &own));
}

/// Centred fits evaluate half their window back, so a detector and a localization fit of other
/// windows estimate at different instants (here 0.3 s and 0.205 s back, off the 40 Hz grid).
/// Algorithm 2 still scores the nearest localization estimate of every window record.
#[test]
fn centred_fits_of_other_windows_still_localize() {
    let robot = robot("bajo2012");
    let samples = contact_log(&robot, 2, 4, 3.0, 0.0, 0);
    let config = PipelineConfig {
        estimator: EstimatorConfig::SavitzkyGolay {
            window_s: 0.6,
            order: 2,
            mode: FitMode::Centred,
        },
        localization_window_s: Some(0.41),
        ..PipelineConfig::default()
    };
    let out = run(&robot, &samples, &config);
    let loc = out[1].localization.as_ref().expect("localized");
    assert!(loc.disk.abs_diff(4) <= 1, "disk {}", loc.disk);
}

#[test]
fn a_localization_window_with_backward_differences_is_refused_not_ignored() {
    let robot = robot("bajo2012");
    let config = PipelineConfig {
        estimator: EstimatorConfig::Difference,
        localization_window_s: Some(0.4),
        ..PipelineConfig::default()
    };
    let msg = Pipeline::new(&robot, &config)
        .err()
        .expect("refused")
        .to_string();
    assert!(msg.contains("0.4 s") && msg.contains("Savitzky"), "{msg}");
    let ok = PipelineConfig::with_estimator(EstimatorConfig::Difference);
    assert_eq!(ok.localization_window_s, None);
    assert!(Pipeline::new(&robot, &ok).is_ok());
}
