#!/bin/sh
# The clogging validation: every sweep resumable (rerun this script after an interruption: the
# points recorded are kept, a running point continues from its last checkpoint).
# Run from a checkout, with the binary built: cargo build --release
# usage: nohup nice -n 10 sh validation/clogging/run.sh > validation/clogging/run.log 2>&1 &
# On two cores, two shards at once: SHARD=0/2 sh run.sh & SHARD=1/2 sh run.sh &
# The sweeps write into validation/clogging/SWEEP/ by default, and what they hold between two
# sittings is committed there: results.jsonl (the points done), avalanches/ (each point's
# avalanches), checkpoints/ (the last checkpoint of a point still running, so that a sitting on
# another machine resumes it from there). packs/ is not kept: a pack is settled again if needed.
set -e
OUT=${1:-validation/clogging}
BIN=${BIN:-./target/release/beltsim-rapier}
CONFIGS=${CONFIGS:-configs}
mkdir -p "$OUT"
for s in belt_velocity_narrow perturbations engines belt_velocity_wide; do
  "$BIN" sweep "$CONFIGS/clogging/$s.json" --out "$OUT/$s" --jobs 1 ${SHARD:+--shard $SHARD} --checkpoint-every 200 || echo "sweep $s: some points failed (see $OUT/$s/failed.jsonl)"
done
