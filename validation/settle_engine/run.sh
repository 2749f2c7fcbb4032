#!/usr/bin/env bash
# Does a pack settled on the reference engine discharge on the rapier engine like rapier's own?
# (The question behind settling the README's first command on the faster engine, issue #11 item 4.)
# The embedded default system (N = 1000, A = 8 d, mu = 0.5), seeds 1-3, v = 1 and 6 sqrt(d g):
# the rapier engine from its own settled pack, and from the reference engine's pack of the same
# seed (copied under the rapier pack's name in a directory of its own, read through --packs).
# Run from the repository root; results go to validation/settle_engine/runs/.
set -euo pipefail
cd "$(dirname "$0")/../.."
cargo build --release --quiet
B=./target/release/beltsim-rapier
W=validation/settle_engine/runs
mkdir -p "$W"
settle() { # $1 seed: both engines' packs (the rapier one by its v = 1 run)
  set -e  # a failed run fails the script (xargs exits non-zero), not only the last command
  s=$1
  $B run --engine reference --set seed=$s --set run.max_crossings=80 --packs "$W/ref-packs-s$s" --out "$W/ref-s$s" >/dev/null 2>&1
  $B run --engine rapier --set seed=$s --set belt.velocity=1 --packs "$W/rapier-packs-s$s" --out "$W/own-s$s-v1" >/dev/null 2>&1
}
export -f settle; export B W
printf '%s\n' 1 2 3 | xargs -P 2 -I{} bash -c 'settle {}'
for s in 1 2 3; do
  mkdir -p "$W/from-ref-packs-s$s"
  name=$(ls "$W/rapier-packs-s$s")
  cp "$W/ref-packs-s$s/"*.json "$W/from-ref-packs-s$s/$name"
done
{
  for s in 1 2 3; do
    echo "--set seed=$s --set belt.velocity=6 --packs $W/rapier-packs-s$s --out $W/own-s$s-v6"
    for v in 1 6; do
      echo "--set seed=$s --set belt.velocity=$v --packs $W/from-ref-packs-s$s --out $W/from-ref-s$s-v$v"
    done
  done
} | xargs -P 2 -L 1 bash -c '$B run --engine rapier "$@" >/dev/null 2>&1' _
python3 validation/settle_engine/table.py
