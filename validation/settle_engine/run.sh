#!/usr/bin/env bash
# Does a pack settled on the reference engine discharge on the rapier engine like rapier's own?
# (The question behind `settle.engine`, whose default is the reference engine: settling that
# does not dominate a run.)
# The embedded default system (N = 1000, A = 8 d, mu = 0.5), seeds 1-8 (SEEDS to choose), v = 1
# and 6 sqrt(d g): the rapier engine from its own settled pack (--set settle.engine=rapier) and
# from the reference engine's pack of the same seed (the default). Resumable: a run whose
# summary.json exists is not run again. Run from the repository root; results go to
# validation/settle_engine/runs/ (packs, crossings.csv and flow.csv are not committed).
#
# Seeds 1-3 were first run (2026-12-18, cd228cc) by copying the reference engine's pack under the rapier
# pack's name, before `settle.engine` existed; the key gives the same pack and the same run to
# the bit (checked for seed 1 at v = 1: crossings.csv identical).
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
B=./target/release/beltsim-rapier
W=validation/settle_engine/runs
SEEDS=${SEEDS:-1 2 3 4 5 6 7 8}
mkdir -p "$W"
one() { # $1 own|from-ref  $2 seed  $3 v
  set -e
  out="$W/$1-s$2-v$3"
  [ -f "$out/summary.json" ] && return 0
  engine=reference
  [ "$1" = own ] && engine=rapier
  $B run --engine rapier --set seed="$2" --set belt.velocity="$3" --set settle.engine=$engine \
    --packs "$W/packs" --out "$out" >/dev/null 2>&1
}
export -f one; export B W
# v = 1 first: each (seed, settling engine) pack is settled by one run, then read by the v = 6 one.
for v in 1 6; do
  for s in $SEEDS; do
    for p in own from-ref; do echo "$p $s $v"; done
  done | xargs -P 2 -L 1 bash -c 'one "$@"' _
done
python3 validation/settle_engine/table.py
