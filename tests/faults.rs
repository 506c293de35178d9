//! Sensor faults are not contacts: each fault class injected into a free-motion run is reported
//! by the guard (`sensor_faults`, the segments' unmonitored intervals) and detected by no
//! method as a contact; a run without faults carries none of the new fields; a scene's
//! `[[sensors.fault]]` is checked with errors that name the field. The rates over seeds are in
//! docs/methods.md ("Sensor faults"), from `sweeps/faults.toml`.

use axode::run::run_scenario;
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

#[test]
fn every_sensor_local_fault_is_reported_masked_and_never_a_contact() {
    for (kind, duration_s, cause) in [
        (FaultKind::DropoutBurst, Some(0.5), "no samples"),
        (FaultKind::Nan, Some(0.2), "non-finite"),
        (FaultKind::OutOfRange, Some(0.2), "beyond its range"),
        (FaultKind::NonUnit, Some(0.2), "quaternion"),
        (FaultKind::Jump, None, "off its course"),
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
        let resumed = f.resumed_s.expect("it ends within the run");
        // Sensor 2 serves segments 2 and 3; segment 1 stays watched.
        assert!(r.segments[0].unmonitored_s.is_empty(), "{kind:?}");
        for k in [1, 2] {
            assert_eq!(
                r.segments[k].unmonitored_s,
                [[f.since_s, resumed]],
                "{kind:?}"
            );
        }
        assert!(
            r.segments.iter().all(|s| !s.detected),
            "{kind:?}: a fault detected as a contact"
        );
        let json = serde_json::to_string(&trial).unwrap();
        assert!(json.contains("\"sensor_faults\"") && json.contains("\"injected_faults\""));
    }
}

#[test]
fn a_metal_object_near_the_base_suspends_the_whole_tracker() {
    let mut s = free_with(FaultKind::Metal, Some(1.0));
    s.sensors.faults[0].sensor = Some(0);
    let r = run_scenario(&s, 0, 11).unwrap().results;
    assert_eq!(r.sensor_faults.len(), 1, "{:?}", r.sensor_faults);
    let f = &r.sensor_faults[0];
    assert!(f.cause.contains("base sensor"), "{}", f.cause);
    assert_eq!(f.sensors, [0, 1, 2, 3]);
    assert_eq!(f.resumed_s, None, "the object stays");
    assert!(r.segments.iter().all(|s| !s.detected));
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
