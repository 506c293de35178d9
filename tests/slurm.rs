//! scripts/slurm/sweep.sbatch on a stand-in for Slurm: a fake `sbatch` that runs each job at
//! once (every array task in turn, then the merge). The script's merged directory must hold the
//! files a single `axode sweep` writes, byte for byte.

use std::path::{Path, PathBuf};
use std::process::Command;

const FAKE_SBATCH: &str = r#"#!/usr/bin/env bash
# Runs the job now instead of queueing it: an array's tasks one after the other.
array=""; stage=""; rest=()
while [[ $# -gt 0 ]]; do
    case $1 in
        --array=*) array=${1#--array=} ;;
        --export=*) stage=${1#--export=ALL,AXODE_SWEEP_STAGE=} ;;
        --*) ;;
        *) rest+=("$1") ;;
    esac
    shift
done
if [[ -n $array ]]; then
    for i in $(seq "${array%-*}" "${array#*-}"); do
        AXODE_SWEEP_STAGE=$stage SLURM_ARRAY_TASK_ID=$i SLURM_CPUS_PER_TASK=$i \
            bash "${rest[@]}" > /dev/null 2>&1 || exit 1
    done
    echo 1001
else
    AXODE_SWEEP_STAGE=$stage bash "${rest[@]}" > /dev/null 2>&1 || exit 1
    echo 1002
fi
"#;

const SPEC: &str = r#"scenes = ["single-seg1", "free-motion"]
seeds = [3, 4]
methods = [{ name = "paper", epsilon_mm = [8, 12] }]
"#;

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| {
            let p = e.unwrap().path();
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            (name, std::fs::read(&p).unwrap())
        })
        .collect();
    out.sort();
    out
}

#[test]
fn the_slurm_script_runs_shards_and_merges_them_into_a_single_runs_files() {
    let tmp = tempfile::tempdir().unwrap();
    let bin = tmp.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    let sbatch = bin.join("sbatch");
    std::fs::write(&sbatch, FAKE_SBATCH).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&sbatch, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let spec = tmp.path().join("spec.toml");
    std::fs::write(&spec, SPEC).unwrap();
    let axode = env!("CARGO_BIN_EXE_axode");

    let whole = tmp.path().join("whole");
    let status = Command::new(axode)
        .args([
            "sweep",
            spec.to_str().unwrap(),
            "--out",
            whole.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );

    let script: PathBuf = [env!("CARGO_MANIFEST_DIR"), "scripts/slurm/sweep.sbatch"]
        .iter()
        .collect();
    let out = tmp.path().join("cluster");
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let run = Command::new("bash")
        .arg(&script)
        .args([spec.to_str().unwrap(), out.to_str().unwrap(), "3"])
        .env("PATH", path)
        .env("AXODE", axode)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&run.stdout),
        String::from_utf8_lossy(&run.stderr)
    );
    for i in 1..=3 {
        assert!(
            out.join(format!("shard-{i}/trials.csv")).exists(),
            "shard {i} ran"
        );
    }
    assert_eq!(files(&out.join("merged")), files(&whole));
}
