//! Rerun recordings: a run and a replay recorded in memory and read back (every entity path of
//! docs/decisions.md is there, μ_k and ε_k hold one value per pipeline record), `--save` writes
//! a file the rrd decoder reads, and `--spawn` without a viewer says how to install one and
//! still reports.
#![cfg(feature = "rerun")]

use axode::replay::read_log;
use axode::robot::Robot;
use axode::run::{run_scenario_observed, run_stream_observed, RunObserver, StreamSource};
use axode::scenario::Scenario;
use axode::sinks::rerun::RerunSink;
use rerun::external::re_log_encoding::DecoderApp;
use rerun::external::re_log_types::StoreKind;
use rerun::log::{Chunk, LogMsg};
use std::collections::BTreeMap;
use std::path::Path;
use std::process::Command;
use std::time::Duration;

const ROBOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/robots/bajo2012.toml");
const LOG: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/logs/bajo2012-seg2-disk4.csv"
);

/// What a recording holds, per entity path of the recording store (not the blueprint's).
#[derive(Default)]
struct Contents {
    /// Entity path → (rows, scalar values, text log entries, whether any row is on sim_time).
    entities: BTreeMap<String, (u64, u64, u64, bool)>,
}

impl Contents {
    fn from_msgs(msgs: impl IntoIterator<Item = LogMsg>) -> Self {
        let mut c = Contents::default();
        let scalar = rerun::Scalars::descriptor_scalars().component;
        let text = rerun::TextLog::descriptor_text().component;
        for msg in msgs {
            let LogMsg::ArrowMsg(store, arrow) = msg else {
                continue;
            };
            if store.kind() != StoreKind::Recording {
                continue;
            }
            let chunk = Chunk::from_arrow_msg(&arrow).expect("a valid chunk");
            let e = c
                .entities
                .entry(
                    chunk
                        .entity_path()
                        .to_string()
                        .trim_start_matches('/')
                        .to_string(),
                )
                .or_default();
            e.0 += chunk.num_rows() as u64;
            e.1 += chunk.num_events_for_component(scalar).unwrap_or(0);
            e.2 += chunk.num_events_for_component(text).unwrap_or(0);
            e.3 |= chunk.timelines().keys().any(|t| t.as_str() == "sim_time");
        }
        c
    }

    fn has(&self, path: &str) -> bool {
        self.entities.contains_key(path)
    }

    fn has_under(&self, prefix: &str) -> bool {
        let p = format!("{prefix}/");
        self.entities.keys().any(|k| k.starts_with(&p))
    }

    fn scalars(&self, path: &str) -> u64 {
        self.entities.get(path).map_or(0, |e| e.1)
    }

    fn texts(&self, path: &str) -> u64 {
        self.entities.get(path).map_or(0, |e| e.2)
    }

    fn missing<'a>(&self, paths: &[&'a str]) -> Vec<&'a str> {
        paths.iter().copied().filter(|p| !self.has(p)).collect()
    }
}

/// A sink writing into memory, and the storage to read it back from.
fn memory_sink() -> (RerunSink, rerun::sink::MemorySinkStorage) {
    let (rec, storage) = rerun::RecordingStreamBuilder::new("axode-test")
        .memory()
        .expect("a memory recording");
    (RerunSink::new(rec), storage)
}

fn finish(mut sink: RerunSink, storage: &rerun::sink::MemorySinkStorage) -> Contents {
    sink.finish(Duration::from_secs(30))
        .expect("the recording is written");
    drop(sink);
    Contents::from_msgs(storage.take())
}

#[test]
fn a_run_records_robot_obstacles_sensors_axodes_contacts_and_one_smd_value_per_record() {
    let path = format!("{}/scenes/single-seg2.toml", env!("CARGO_MANIFEST_DIR"));
    let mut scenario = Scenario::load(path.as_ref()).unwrap();
    // Long enough for the contact (3.0 s), its detection and localization.
    scenario.duration_s = 5.0;
    let (mut sink, storage) = memory_sink();
    let result = run_scenario_observed(&scenario, 0, scenario.seed, &mut sink).unwrap();
    let c = finish(sink, &storage);

    let robot = Robot::load(&scenario.robot_file).unwrap();
    let mut paths = vec![
        "world/robot/seg1/disk0".to_string(),
        "world/robot/backbone".into(),
        "world/obstacles/rod".into(),
        "world/contacts/truth".into(),
        "events".into(),
    ];
    for (i, seg) in robot.segments.iter().enumerate() {
        let k = i + 1;
        paths.extend((1..=seg.disks).map(|j| format!("world/robot/seg{k}/disk{j}")));
        paths.push(format!("plots/smd/seg{k}"));
        paths.push(format!("plots/smd/seg{k}/epsilon"));
    }
    for s in &robot.sensors {
        paths.push(format!("world/sensors/{}", s.id));
        paths.push(format!("world/sensors_truth/{}", s.id));
    }
    let paths: Vec<&str> = paths.iter().map(String::as_str).collect();
    assert_eq!(c.missing(&paths), Vec::<&str>::new());
    for k in 1..=robot.n_segments() {
        for which in ["expected", "sensed"] {
            assert!(
                c.has_under(&format!("world/axode/seg{k}/{which}")),
                "seg{k} {which}"
            );
        }
        let records = result.mu[k - 1].len() as u64;
        assert!(records > 100, "segment {k}: {records} records");
        assert_eq!(c.scalars(&format!("plots/smd/seg{k}")), records, "μ_{k}");
        assert_eq!(
            c.scalars(&format!("plots/smd/seg{k}/epsilon")),
            records,
            "ε_{k}"
        );
    }
    let localized = result
        .results
        .segments
        .iter()
        .any(|s| s.localization.is_some());
    assert!(localized, "single-seg2 localizes a contact");
    assert!(c.has("world/contacts/estimate"));
    // First true contact, a window start, a detection, a localization at least.
    assert!(c.texts("events") >= 4, "{} events", c.texts("events"));
    assert!(
        c.entities["world/robot/seg2/disk4"].3,
        "poses are on sim_time"
    );
}

#[test]
fn a_replay_records_the_measured_disks_model_backbone_axodes_and_smd() {
    let robot = Robot::load(Path::new(ROBOT)).unwrap();
    let log = read_log(Path::new(LOG), robot.n_segments()).unwrap();
    let (mut sink, storage) = memory_sink();
    let source = StreamSource {
        robot_file: ROBOT.into(),
        log_file: Some(LOG.into()),
        dropouts: log.dropouts,
    };
    let config = axode::pipeline::PipelineConfig::default();
    let run =
        run_stream_observed(&robot, &log.samples, &config, source, |_| {}, &mut sink).unwrap();
    let c = finish(sink, &storage);

    let mut paths = vec![
        "world/robot/seg1/disk0".to_string(),
        "world/robot/backbone".into(),
        "world/contacts/estimate".into(),
        "events".into(),
    ];
    for (i, seg) in robot.segments.iter().enumerate() {
        let k = i + 1;
        paths.push(format!("world/robot/seg{k}/disk{}", seg.disks));
        paths.push(format!("plots/smd/seg{k}"));
        paths.push(format!("plots/smd/seg{k}/epsilon"));
    }
    for s in &robot.sensors {
        paths.push(format!("world/sensors/{}", s.id));
    }
    let paths: Vec<&str> = paths.iter().map(String::as_str).collect();
    assert_eq!(c.missing(&paths), Vec::<&str>::new());
    // Only what was measured: no simulator truth, no untracked intermediate disks.
    assert!(!c.has_under("world/sensors_truth"));
    assert!(!c.has("world/contacts/truth"));
    assert!(!c.has("world/robot/seg2/disk3"));
    for k in 1..=robot.n_segments() {
        assert!(c.has_under(&format!("world/axode/seg{k}/expected")));
        assert!(c.has_under(&format!("world/axode/seg{k}/sensed")));
        let records = run.pipeline.records(k).len() as u64;
        assert!(records > 100);
        assert_eq!(c.scalars(&format!("plots/smd/seg{k}")), records, "μ_{k}");
        assert_eq!(
            c.scalars(&format!("plots/smd/seg{k}/epsilon")),
            records,
            "ε_{k}"
        );
    }
    // Window start, detection, localization of segment 2.
    assert!(c.texts("events") >= 3);
}

/// The observer changes nothing: the results are the same with and without a recording.
#[test]
fn recording_a_replay_does_not_change_its_results() {
    let robot = Robot::load(Path::new(ROBOT)).unwrap();
    let log = read_log(Path::new(LOG), robot.n_segments()).unwrap();
    let config = axode::pipeline::PipelineConfig::default();
    let source = || StreamSource {
        robot_file: ROBOT.into(),
        log_file: Some(LOG.into()),
        dropouts: log.dropouts,
    };
    let plain = axode::run::run_stream(&robot, &log.samples, &config, source(), |_| {}).unwrap();
    let (mut sink, _storage) = memory_sink();
    let recorded: &mut dyn RunObserver = &mut sink;
    let seen =
        run_stream_observed(&robot, &log.samples, &config, source(), |_| {}, recorded).unwrap();
    assert_eq!(plain.results.to_json(), seen.results.to_json());
}

fn axode_cmd() -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_axode"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
    cmd
}

#[test]
fn replay_save_writes_an_rrd_file_the_decoder_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let rrd = dir.path().join("replay.rrd");
    let out = axode_cmd()
        .args(["replay", "--robot", ROBOT, "--log", LOG, "--save"])
        .arg(&rrd)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("segment 2: DETECTED"), "{stdout}");
    assert!(stdout.contains("Rerun recording written to"), "{stdout}");
    let file = std::io::BufReader::new(std::fs::File::open(&rrd).unwrap());
    let msgs: Vec<LogMsg> = DecoderApp::decode_eager(file)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    let c = Contents::from_msgs(msgs);
    assert_eq!(
        c.missing(&["world/robot/backbone", "plots/smd/seg2", "events"]),
        Vec::<&str>::new()
    );
    assert!(c.has_under("world/axode/seg2/sensed"));
}

#[test]
fn save_to_an_unwritable_place_names_the_file() {
    let out = axode_cmd()
        .args(["replay", "--robot", ROBOT, "--log", LOG])
        .args(["--save", "/nonexistent-dir/x.rrd"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("/nonexistent-dir/x.rrd"), "{stderr}");
}

/// PATH without any directory holding a `rerun` executable.
fn path_without_rerun() -> String {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let kept: Vec<_> = std::env::split_paths(&path)
        .filter(|d| !d.join("rerun").exists())
        .collect();
    std::env::join_paths(kept)
        .unwrap()
        .into_string()
        .unwrap_or_default()
}

#[test]
fn spawn_without_a_viewer_gives_the_install_hint_and_still_reports() {
    let out = axode_cmd()
        .args(["replay", "--robot", ROBOT, "--log", LOG, "--spawn"])
        .env("PATH", path_without_rerun())
        // A debug SDK also looks for $CARGO_TARGET_DIR/debug/rerun.
        .env_remove("CARGO_TARGET_DIR")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("pip install rerun-sdk==0.36.3"), "{stderr}");
    assert!(stdout.contains("segment 2: DETECTED"), "{stdout}");
}
