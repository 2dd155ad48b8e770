#!/bin/bash
# One shard of an oodwatch batch per array task, all writing into one shared
# folder. Submit N shards, then the summary once they have all succeeded:
#
#   JOB=$(sbatch --parsable --array=1-N \
#       --export=ALL,OODWATCH_BIN=/path/to/oodwatch,BATCH=batch.toml,OUT=/shared/out \
#       oodwatch-batch.sbatch)
#   sbatch --dependency=afterok:$JOB \
#       --export=ALL,OODWATCH_BIN=/path/to/oodwatch,BATCH=batch.toml,OUT=/shared/out \
#       --wrap '"$OODWATCH_BIN" batch "$BATCH" --out "$OUT" --resume -q'
#
# OUT must be on a file system every node sees. The array must be a range
# (--array=A-B, optionally with a step): the shard is read from
# SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_MIN and SLURM_ARRAY_TASK_COUNT.
#SBATCH --job-name=oodwatch-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=oodwatch-batch-%A_%a.out
set -euo pipefail
: "${BATCH:?set BATCH to the batch file}"
: "${OUT:?set OUT to the shared output folder}"
exec "${OODWATCH_BIN:-oodwatch}" batch "$BATCH" --out "$OUT" \
    --shard slurm --jobs "${SLURM_CPUS_PER_TASK:-1}" -q
