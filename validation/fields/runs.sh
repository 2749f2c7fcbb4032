#!/bin/sh
# The continuous-mode runs of REPORT.md: A = 8 d, mu = 0.5, N = 1000, reference engine, one run
# per belt velocity, two at a time; one settled pack shared through --packs.
# Usage (from the repository root): sh validation/fields/runs.sh [BINARY]
BIN=${1:-target/release/beltsim-rapier}
OUT=validation/fields
PACKS=${PACKS:-/tmp/fields-packs}
one() { # name v max_time [extra options]
  name=$1 v=$2 t=$3; shift 3; mkdir -p "$OUT/$name"
  nice -n 10 "$BIN" run --engine reference "$@" \
    --set belt.velocity=$v --set run.mode=continuous --set run.max_crossings=null \
    --set run.max_time=$t --packs "$PACKS" \
    --out "$OUT/$name" --fields "$OUT/$name" --fields-every 1000 > "$OUT/$name/run.txt" 2> "$OUT/$name/run.err"
}
( one v0.3 0.3 300; one v1 1 250; one v2 2 200 ) &
( one v6 6 150; one v3 3 200; one obstacle-v1 1 100 configs/geometries/obstacle.json ) &
wait
