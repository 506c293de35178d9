#!/usr/bin/env bash
# An `axode sweep` on a Slurm cluster: one shard per array task, then a merge job that starts
# when every shard has succeeded. From a login node, with `axode` on PATH (or AXODE=/path/axode):
#
#     bash scripts/slurm/sweep.sbatch SPEC.toml OUT_DIR [SHARDS]
#
# writes OUT_DIR/shard-I (I = 1..SHARDS, default 100) and then OUT_DIR/merged: the files one
# `axode sweep SPEC.toml --out DIR` writes, byte for byte. A shard that failed or was cut off
# resumes where it stopped when resubmitted (`sbatch --array=I --export=ALL,AXODE_SWEEP_STAGE=shard
# scripts/slurm/sweep.sbatch SPEC.toml OUT_DIR SHARDS`). Give scenes that are not built into axode
# as paths in the spec, or set AXODE_SCENES=DIR. Adjust the #SBATCH lines to your cluster.
#SBATCH --job-name=axode-sweep
#SBATCH --cpus-per-task=4
#SBATCH --mem-per-cpu=1G
#SBATCH --time=04:00:00
#SBATCH --output=axode-sweep-%A_%a.out
set -euo pipefail

if [[ $# -lt 2 ]]; then
    echo "usage: bash $0 SPEC.toml OUT_DIR [SHARDS]" >&2
    exit 2
fi
spec=$1
out=$2
shards=${3:-100}
axode=${AXODE:-axode}

case "${AXODE_SWEEP_STAGE:-submit}" in
submit)
    mkdir -p "$out"
    array=$(sbatch --parsable --array="1-$shards" --export=ALL,AXODE_SWEEP_STAGE=shard \
        "$0" "$spec" "$out" "$shards")
    sbatch --parsable --dependency="afterok:${array%%;*}" --job-name=axode-merge \
        --export=ALL,AXODE_SWEEP_STAGE=merge "$0" "$spec" "$out" "$shards"
    echo "submitted $shards shards (job $array) and their merge into $out/merged"
    ;;
shard)
    # Results do not depend on the thread count; use the cores the task was given.
    export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
    i=${SLURM_ARRAY_TASK_ID:?the shard stage runs as a Slurm array task}
    "$axode" sweep "$spec" --out "$out/shard-$i" --shard "$i/$shards"
    ;;
merge)
    dirs=()
    for i in $(seq 1 "$shards"); do
        dirs+=("$out/shard-$i")
    done
    "$axode" merge "${dirs[@]}" --out "$out/merged"
    ;;
*)
    echo "unknown AXODE_SWEEP_STAGE=$AXODE_SWEEP_STAGE (submit, shard or merge)" >&2
    exit 2
    ;;
esac
