#!/bin/sh
# The continuous-mode runs of REPORT.md: A = 8 d, mu = 0.5, N = 1000, reference engine, one run
# per belt velocity, two at a time; one settled pack shared through --packs.
# Usage (from the repository root): sh validation/fields/runs.sh [BINARY]
BIN=${1:-target/release/beltsim-rapier}
OUT=validation/fields
PACKS=${PACKS:-/tmp/fields-packs}
one() { # v max_time
  nice -n 10 "$BIN" run --engine reference \
    --set belt.velocity=$1 --set run.mode=continuous --set run.max_exits=null \
    --set run.max_time=$2 --packs "$PACKS" \
    --out "$OUT/v$1" --fields "$OUT/v$1" --fields-every 1000 > "$OUT/v$1/run.txt" 2> "$OUT/v$1/run.err"
}
for v in 0.3 1 2 3 6; do mkdir -p "$OUT/v$v"; done
( one 0.3 1200; one 1 1000 ) &
( one 6 600; one 3 800; one 2 800 ) &
wait
