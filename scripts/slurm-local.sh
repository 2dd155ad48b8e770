#!/usr/bin/env bash
# A one-node Slurm cluster on this machine (loopback only), running an oodwatch
# batch as a job array of N shards plus a dependent summary job, and checking
# that the outcome equals a one-process batch of the same file byte for byte.
#
#   scripts/slurm-local.sh [BATCH_FILE] [SHARDS]
#
# Needs root on Debian or Ubuntu: it installs slurm-wlm and munge with apt-get
# when they are missing. The cluster's files live in a temporary folder, the
# daemons are stopped on exit. OODWATCH_BIN names the binary (default:
# target/release/oodwatch, built when missing). Prints the outcome; exits 1 when
# the sharded batch differs from the one-process batch or the cluster does not
# come up, 2 without root, 3 when the packages cannot be installed.
set -euo pipefail

cd "$(dirname "$0")/.."
ROOT=$(pwd)
SHARDS=${2:-3}
WORK=$(mktemp -d /tmp/oodwatch-slurm.XXXXXX)
BATCH=${1:-}
if [[ -z "$BATCH" ]]; then
    BATCH=$WORK/batch.toml
    cat >"$BATCH" <<'TOML'
[batch]
scenarios = ["straight-deceptive", "straight-perturbed"]
seeds = { first = 1, count = 6 }
handover = ["mix", "single"]
detectors = ["mix", "single", "zscore"]
calibration_runs = 1
calibration_hours = 2.0
validation_hours = 1.0
trials = 300
TOML
fi
BATCH=$(realpath "$BATCH")

if [[ $(id -u) -ne 0 ]]; then
    echo "slurm-local: needs root (it installs and starts slurmctld, slurmd and munged)" >&2
    exit 2
fi
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    echo "slurm-local: installing slurm-wlm and munge"
    if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
        apt-get install -y -qq slurm-wlm munge >/dev/null; }; then
        echo "slurm-local: cannot install slurm-wlm and munge (no package mirror?)" >&2
        exit 3
    fi
fi
BIN=${OODWATCH_BIN:-$ROOT/target/release/oodwatch}
if [[ ! -x "$BIN" ]]; then
    cargo build --release --quiet
fi
BIN=$(realpath "$BIN")

HOST=$(hostname)
CONF=$WORK/slurm.conf
mkdir -p "$WORK/state" "$WORK/spool" "$WORK/log" "$WORK/out"
cat >"$CONF" <<CONF
ClusterName=local
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
JobAcctGatherType=jobacct_gather/none
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$(nproc) RealMemory=4000
PartitionName=debug Nodes=$HOST Default=YES State=UP MaxTime=INFINITE
CONF
export SLURM_CONF=$CONF

STARTED_MUNGE=""
stop() {
    pkill -f "slurm(ctld|d) -f $CONF" 2>/dev/null || true
    if [[ -n "$STARTED_MUNGE" && -f /run/munge/munged.pid ]]; then
        kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true
    fi
}
trap stop EXIT

[[ -f /etc/munge/munge.key ]] || mungekey -c -k /etc/munge/munge.key
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
mkdir -p /run/munge
chown munge:munge /run/munge
if ! pgrep -x munged >/dev/null; then
    su -s /bin/sh munge -c munged
    STARTED_MUNGE=1
fi
for _ in $(seq 20); do
    [[ -S /run/munge/munge.socket.2 ]] && break
    sleep 0.5
done
slurmctld -f "$CONF"
slurmd -f "$CONF"
for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 1
done
if ! sinfo -h -o %T 2>/dev/null | grep -q idle; then
    echo "slurm-local: the node did not come up; logs in $WORK/log" >&2
    exit 1
fi
sinfo

OUT=$WORK/out/sharded
cd "$WORK"
started=$(date +%s)
JOB=$(sbatch --parsable --array=1-"$SHARDS" \
    --export=ALL,OODWATCH_BIN="$BIN",BATCH="$BATCH",OUT="$OUT",OODWATCH_CACHE_DIR= \
    "$ROOT/docs/slurm/oodwatch-batch.sbatch")
SUMMARY=$(sbatch --parsable --dependency=afterok:"$JOB" --job-name=oodwatch-summary \
    --output=oodwatch-summary-%j.out \
    --export=ALL,OODWATCH_BIN="$BIN",BATCH="$BATCH",OUT="$OUT",OODWATCH_CACHE_DIR= \
    --wrap '"$OODWATCH_BIN" batch "$BATCH" --out "$OUT" --resume -q')
echo "submitted array job $JOB ($SHARDS shards) and summary job $SUMMARY"
while squeue -h -j "$JOB,$SUMMARY" 2>/dev/null | grep -q .; do
    sleep 2
done
echo "sharded batch on Slurm: $(( $(date +%s) - started )) s"
for f in oodwatch-batch-*.out oodwatch-summary-*.out; do
    echo "--- $f"
    cat "$f"
done

started=$(date +%s)
OODWATCH_CACHE_DIR= "$BIN" batch "$BATCH" --out "$WORK/out/one" --jobs 1 -q >/dev/null
echo "one process (--jobs 1): $(( $(date +%s) - started )) s"
if diff -r "$WORK/out/one" "$OUT" >/dev/null; then
    echo "slurm-local: the sharded batch equals the one-process batch ($(find "$OUT/runs" -name result.json | wc -l) runs, every file byte for byte)"
else
    echo "slurm-local: the sharded batch differs from the one-process batch:" >&2
    diff -rq "$WORK/out/one" "$OUT" >&2 || true
    exit 1
fi
