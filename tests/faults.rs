//! Sensor faults are not contacts: each fault class injected into a free-motion run is reported
//! by the guard (`sensor_faults`, the segments' unmonitored intervals) and detected by no
//! method as a contact; a run without faults carries none of the new fields; a scene's
//! `[[sensors.fault]]` is checked with errors that name the field. The rates over seeds are in
//! docs/methods.md ("Sensor faults"), from `sweeps/faults.toml`.

use axode::method::MethodConfig;
use axode::observe::NoObserver;
use axode::run::{run_methods, run_scenario};
use axode::scenario::Scenario;
use axode::sensors::{FaultKind, FaultSpec};

fn scene(name: &str) -> Scenario {
    let path = format!("{}/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    Scenario::load(path.as_ref()).unwrap()
}

/// Free motion, cut short, with one fault on sensor 2 at 1 s.
fn free_with(kind: FaultKind, duration_s: Option<f64>) -> Scenario {
    let mut s = scene("free-motion");
    s.duration_s = 3.0;
    s.sensors.faults = vec![FaultSpec {
        sensor: Some(2),
        start_s: Some(1.0),
        duration_s,
        ..FaultSpec::drawn(kind)
    }];
    s
}

/// The methods that read the trackers' poses against the commanded model, which a sensor's
/// own error deflects.
fn tracker_methods() -> Vec<MethodConfig> {
    ["paper", "smd-cusum", "smd-glr", "pose-residual"]
        .iter()
        .map(|m| MethodConfig::parse(m).unwrap())
        .collect()
}

#[test]
fn every_sensor_local_fault_is_reported_masked_and_never_a_contact() {
    for (kind, duration_s, cause) in [
        (FaultKind::DropoutBurst, Some(0.5), "no samples"),
        (FaultKind::Nan, Some(0.2), "non-finite"),
        (FaultKind::OutOfRange, Some(0.2), "beyond its range"),
        (FaultKind::NonUnit, Some(0.2), "quaternion"),
        (FaultKind::Jump, None, "off its course"),
        (FaultKind::Frozen, Some(0.5), "the same pose to the bit"),
    ] {
        let trial = run_scenario(&free_with(kind, duration_s), 0, 11).unwrap();
        let r = &trial.results;
        assert_eq!(r.sensor_faults.len(), 1, "{kind:?}: {:?}", r.sensor_faults);
        let f = &r.sensor_faults[0];
        assert!(f.cause.contains(cause), "{kind:?}: {}", f.cause);
        assert_eq!(f.sensors, [2], "{kind:?}");
        assert!(
            (f.since_s - 1.0).abs() <= 1.0 / 80.0 + 1e-9,
            "{kind:?}: {}",
            f.since_s
        );
        // A sensor that jumped has lost its registration and is not trusted again; the others
        // end within the run.
        let resumed = match kind {
            FaultKind::Jump => {
                assert_eq!(f.resumed_s, None, "{kind:?}: {}", f.cause);
                assert!(f.cause.contains("registration is lost"), "{}", f.cause);
                r.segments[1].unmonitored_s[0][1]
            }
            _ => f.resumed_s.expect("it ends within the run"),
        };
        // Sensor 2 serves segments 2 and 3; segment 1 stays watched.
        assert!(r.segments[0].unmonitored_s.is_empty(), "{kind:?}");
        for k in [1, 2] {
            assert_eq!(
                r.segments[k].unmonitored_s,
                [[f.since_s, resumed]],
                "{kind:?}"
            );
        }
        if kind == FaultKind::Jump {
            assert!(resumed >= 3.0 - 1.0 / 80.0, "masked to the end: {resumed}");
        }
        assert!(
            r.segments.iter().all(|s| !s.detected),
            "{kind:?}: a fault detected as a contact"
        );
        let json = serde_json::to_string(&trial).unwrap();
        assert!(json.contains("\"sensor_faults\"") && json.contains("\"injected_faults\""));
    }
}

/// A metal object brought near any sensor: the tracker's distortion indicator gives it away
/// early in its growth (before it has moved the struck sensor by much), the whole tracker is
/// suspended, it stays (so does the object), and nothing is detected as a contact.
#[test]
fn a_metal_object_is_told_by_the_distortion_indicator_and_suspends_the_whole_tracker() {
    for sensor in [0, 1, 2, 3] {
        let mut s = free_with(FaultKind::Metal, Some(1.0));
        s.sensors.faults[0].sensor = Some(sensor);
        let trial = run_scenario(&s, 0, 11).unwrap();
        let r = &trial.results;
        // The indicator first; the kinematic checks may see it too, later.
        let f = &r.sensor_faults[0];
        assert!(
            f.cause.contains("distortion indicator"),
            "{sensor}: {}",
            f.cause
        );
        for f in &r.sensor_faults {
            assert_eq!(f.sensors, [0, 1, 2, 3], "{sensor}: {f:?}");
            assert_eq!(f.resumed_s, None, "the object stays: {f:?}");
        }
        // Found within the ramp's first half: under 5 mm of its 10 mm (the indicator reads
        // at least a quarter of the error, the bound is 0.87 mm).
        let injected = &trial.injected_faults[0];
        assert!(
            f.since_s > 1.0 && f.since_s < 1.5,
            "{sensor}: found at {} (gain {:?})",
            f.since_s,
            injected.indicator_gain
        );
        assert!(r.segments.iter().all(|s| !s.detected), "{sensor}");
        // Unwatched from then to the last sample.
        for seg in &r.segments {
            let [[from, to]] = seg.unmonitored_s[..] else {
                panic!("{sensor}: {:?}", seg.unmonitored_s);
            };
            assert_eq!(from, f.since_s, "{sensor}");
            assert!(
                (to - (s.duration_s - 1.0 / 80.0)).abs() < 1e-9,
                "{sensor}: {to}"
            );
        }
    }
}

/// `pose-residual` compares absolute poses with the model, so a sensor reseated with another
/// offset would read as a deflection for the rest of the run; it re-registers after the
/// guard's masked stretch. A 5 mm jump of each sensor of segments 2–3 (the end of segment 2,
/// the tip) then detects nothing, and the largest residual stays what the same run without
/// the jump has (within the model's drift over the masked stretch).
#[test]
fn a_jumped_sensor_stays_masked_and_pose_residual_detects_nothing() {
    let methods = [MethodConfig::parse("pose-residual").unwrap()];
    let clean = {
        let mut s = scene("free-motion");
        s.duration_s = 3.0;
        run_methods(&s, &methods, 0, 11, &mut NoObserver).unwrap()
    };
    for sensor in [2, 3] {
        let mut s = free_with(FaultKind::Jump, None);
        s.sensors.faults[0].sensor = Some(sensor);
        let trial = run_methods(&s, &methods, 0, 11, &mut NoObserver).unwrap();
        let doc = &trial.methods[0].results;
        assert_eq!(
            doc.sensor_faults.len(),
            1,
            "{sensor}: {:?}",
            doc.sensor_faults
        );
        for (seg, free) in doc.segments.iter().zip(&clean.methods[0].results.segments) {
            assert!(
                !seg.detected,
                "sensor {sensor}: segment {} detected",
                seg.segment
            );
            let (Some(peak), Some(free_peak)) = (seg.max_gated_smd_m, free.max_gated_smd_m) else {
                continue;
            };
            assert!(
                peak < free_peak + 1.5e-3,
                "sensor {sensor}, segment {}: peak residual {peak} m against {free_peak} m",
                seg.segment
            );
        }
    }
}

/// Reseated sensors that were contacts once trusted again with their offset (a probe's finds,
/// free motion, the jump 0.5 s into the quintic): 30 mm at the tip to four methods (seed 1),
/// 5 mm at sensor 2 to the paper's (seed 3). Masked to the end, they are no contact.
#[test]
fn a_reseated_sensor_is_never_a_contact_however_far_it_jumped() {
    let methods = tracker_methods();
    for (sensor, mm, seed) in [(3, 30.0, 1), (2, 5.0, 3)] {
        let mut s = scene("free-motion");
        s.sensors.faults = vec![FaultSpec {
            sensor: Some(sensor),
            start_s: Some(1.5),
            magnitude_mm: Some(mm),
            ..FaultSpec::drawn(FaultKind::Jump)
        }];
        let trial = run_methods(&s, &methods, 0, seed, &mut NoObserver).unwrap();
        for (m, config) in trial.methods.iter().zip(&methods) {
            let doc = &m.results;
            assert_eq!(
                doc.sensor_faults.len(),
                1,
                "{mm} mm: {:?}",
                doc.sensor_faults
            );
            assert_eq!(doc.sensor_faults[0].resumed_s, None);
            assert!(
                doc.segments.iter().all(|seg| !seg.detected),
                "{} detected sensor {sensor}'s {mm} mm jump as a contact",
                config.label()
            );
        }
    }
}

/// A sensor creeping in its holder (its position sliding off its disk, no turn, no distortion
/// of the field for the indicator to read) on a disk two segments share: the two segments' ends
/// move off their arcs equally and oppositely, which no contact does. Before the creep check
/// (probe of 2026-12-25, replay logs) 5 mm over 2 s was a contact to `paper` and
/// `pose-residual`, 10 mm to `smd-cusum` and `smd-glr` too; found at 1 mm, it is none.
#[test]
fn a_sensor_creeping_on_a_shared_disk_is_found_at_a_millimetre_and_never_a_contact() {
    let methods = tracker_methods();
    for (sensor, mm) in [(1, 5.0), (2, 5.0), (1, 10.0)] {
        let mut s = scene("free-motion");
        s.duration_s = 4.5;
        s.sensors.faults = vec![FaultSpec {
            sensor: Some(sensor),
            start_s: Some(1.5),
            duration_s: Some(2.0),
            magnitude_mm: Some(mm),
            ..FaultSpec::drawn(FaultKind::Creep)
        }];
        let trial = run_methods(&s, &methods, 0, 11, &mut NoObserver).unwrap();
        for (m, config) in trial.methods.iter().zip(&methods) {
            let doc = &m.results;
            let f = &doc.sensor_faults[0];
            assert!(
                f.cause.starts_with(&format!("sensor {sensor}:"))
                    && f.cause.contains("equally and oppositely"),
                "{}",
                f.cause
            );
            // 1 mm of its slide (the bound) and the window's lag: 0.4 s at 2.5 mm/s.
            let rate_mm_s = mm / 2.0;
            let slid_mm = (f.since_s - 1.5) * rate_mm_s;
            assert!(
                slid_mm > 0.9 && slid_mm < 1.6,
                "{mm} mm: found at {slid_mm} mm"
            );
            assert_eq!(f.resumed_s, None, "it stays off its disk");
            assert!(
                doc.segments.iter().all(|seg| !seg.detected),
                "{} detected sensor {sensor}'s {mm} mm creep as a contact",
                config.label()
            );
        }
    }
}

/// A rod on segment 3 whose sensor was reseated before the contact: segment 3 cannot see it, and
/// segment 2, which carries its load (A3), detects it. That is the contact's effect, for the
/// sweep's `false_alarm` and `[expect] no_false_detections` alike (`Results::distal_effect`).
#[test]
fn a_proximal_detection_of_a_contact_its_masked_segment_cannot_see_is_its_effect() {
    let mut found = 0;
    for seed in 1..=6 {
        let mut s = scene("single-seg3");
        s.sensors.faults = vec![FaultSpec {
            sensor: Some(3),
            start_s: Some(1.0),
            ..FaultSpec::drawn(FaultKind::Jump)
        }];
        s.expect.no_false_detections = true;
        let trial = run_scenario(&s, 0, seed).unwrap();
        let r = &trial.results;
        let (seg2, seg3) = (&r.segments[1], &r.segments[2]);
        assert!(!seg3.detected, "seed {seed}: the masked segment detected");
        let Some(d) = seg2.detected_at_s.filter(|_| r.reading.affected.is_empty()) else {
            continue;
        };
        found += 1;
        assert!(r.distal_effect(2, d, &trial.ground_truth), "seed {seed}");
        let verdict = axode::run::check_trial(&s, &trial);
        assert!(
            !verdict
                .failures
                .iter()
                .any(|f| f.contains("segment 2: false detection")),
            "seed {seed}: {:?}",
            verdict.failures
        );
        // Without the ground truth's distal contact it would be a false detection.
        assert!(!r.distal_effect(2, d, &[]), "seed {seed}");
    }
    assert!(
        found > 0,
        "no seed had segment 2 detect behind the masked segment 3"
    );
}

/// DESectBot's tip sensor reseated mid-motion at 25 Hz: within the motion check's reach (16 mm
/// of acceleration at that rate), so it is the command check that sees it (the sensor moved
/// 5 mm more than the commanded model's tip in one sample); masked to the end (its registration
/// is lost), and `tip-twist` (which took it for a contact before the check) detects nothing.
#[test]
fn a_jump_at_25_hz_is_off_the_commanded_motion_and_no_contact() {
    let methods = [MethodConfig::parse("tip-twist").unwrap()];
    for (start_s, seed) in [(1.0, 3), (1.5, 4), (2.0, 5)] {
        let mut s = scene("desectbot-free");
        s.sensors.faults = vec![FaultSpec {
            sensor: Some(2),
            start_s: Some(start_s),
            ..FaultSpec::drawn(FaultKind::Jump)
        }];
        let trial = run_methods(&s, &methods, 0, seed, &mut NoObserver).unwrap();
        let doc = &trial.methods[0].results;
        assert_eq!(
            doc.sensor_faults.len(),
            1,
            "{start_s}: {:?}",
            doc.sensor_faults
        );
        let f = &doc.sensor_faults[0];
        assert!(f.cause.contains("off the commanded motion"), "{}", f.cause);
        // Within one sample of DESectBot's 25 Hz tracker.
        assert!(
            (f.since_s - start_s).abs() <= 1.0 / 25.0 + 1e-9,
            "{}",
            f.since_s
        );
        assert!(f.resumed_s.is_none(), "{start_s}: not trusted again");
        assert!(
            doc.segments.iter().all(|seg| !seg.detected),
            "{start_s}: a jump detected as a contact"
        );
    }
}

/// A base that moves as commanded is no fault: DESectBot inserted 20 mm and rolled 90° with
/// its base sensor mounted keeps every sensor watched (the guard once kept the first sample's
/// commanded base and called the motion a distorted field).
#[test]
fn a_base_moving_as_commanded_is_no_fault() {
    for seed in [1, 2] {
        let r = run_scenario(&scene("desectbot-insert-roll"), 0, seed)
            .unwrap()
            .results;
        assert!(
            r.sensor_faults.is_empty(),
            "seed {seed}: {:?}",
            r.sensor_faults
        );
        assert!(r
            .segments
            .iter()
            .all(|s| s.unmonitored_s.is_empty() && !s.detected));
    }
}

#[test]
fn a_run_without_faults_writes_none_of_their_fields() {
    let mut s = scene("free-motion");
    s.duration_s = 2.0;
    let json = serde_json::to_string(&run_scenario(&s, 0, 11).unwrap()).unwrap();
    for key in ["sensor_faults", "injected_faults", "unmonitored_s"] {
        assert!(!json.contains(key), "{key}");
    }
}

#[test]
fn a_scene_fault_is_checked_field_by_field() {
    let scenes = format!("{}/scenes", env!("CARGO_MANIFEST_DIR"));
    let base = std::fs::read_to_string(format!("{scenes}/free-motion.toml"))
        .unwrap()
        .replace("\"robots/", &format!("\"{scenes}/robots/"));
    let dir = tempfile::tempdir().unwrap();
    let load = |extra: &str| {
        let path = dir.path().join("s.toml");
        std::fs::write(&path, format!("{base}\n{extra}")).unwrap();
        Scenario::load(&path)
    };
    let ok = load("[[sensors.fault]]\nkind = \"jump\"\nsensor = 3\nmagnitude_mm = 2\n").unwrap();
    assert_eq!(ok.sensors.faults[0].kind, FaultKind::Jump);
    assert_eq!(ok.sensors.faults[0].magnitude_mm, Some(2.0));
    for (extra, field) in [
        (
            "[[sensors.fault]]\nkind = \"smoke\"\n",
            "sensors.fault[1].kind",
        ),
        (
            "[[sensors.fault]]\nkind = \"nan\"\nsensor = 9\n",
            "sensors.fault[1].sensor",
        ),
        (
            "[[sensors.fault]]\nkind = \"nan\"\nstart_s = -1\n",
            "sensors.fault[1].start_s",
        ),
        (
            "[[sensors.fault]]\nkind = \"jump\"\nduration_s = 1\n",
            "sensors.fault[1].duration_s",
        ),
        (
            "[[sensors.fault]]\nkind = \"nan\"\nmagnitude_mm = 1\n",
            "sensors.fault[1].magnitude_mm",
        ),
    ] {
        let err = load(extra).unwrap_err().to_string();
        assert!(err.contains(field), "{extra}: {err}");
        assert!(err.contains("s.toml:"), "{err}");
    }
}
