#!/usr/bin/env bash
# One LAMMPS point of REPORT.md's N = 1000 comparison: export the deck of the paper's default scenario
# (N = 1000, A = 8, mu = 0.5) with the spring-free belt at belt velocity V and seed S, run it in
# Debian's lmp, import its crossings. Output: validation/lammps/n1000/v<V>_s<S>/summary.json (+ the
# crossings and flow tables and the LAMMPS log); the dump itself (tens of MB) is deleted afterwards.
# Usage: validation/lammps/n1000/run.sh V S   (from the repository root; BSR=path to the binary)
set -euo pipefail
V=$1; S=$2
BSR=${BSR:-target/release/beltsim-rapier}
OUT=validation/lammps/n1000/v${V}_s${S}
DECK=$(mktemp -d)
"$BSR" export lammps --set belt.shear_spring=false --set belt.velocity="$V" --set seed="$S" --out "$DECK"
start=$(date +%s)
(cd "$DECK" && lmp -in in.beltsim -log log.lammps -screen none)
end=$(date +%s)
mkdir -p "$OUT"
"$BSR" import lammps "$DECK" --out "$OUT"
cp "$DECK/log.lammps" "$OUT/log.lammps"
echo "lmp wall time: $((end - start)) s (V = $V sqrt(d g), seed $S, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg))" > "$OUT/wall.txt"
rm -rf "$DECK"
