#!/usr/bin/env bash
# Q and P of every example in configs/geometries at v = 1 and v = 6 sqrt(d g), on both engines:
# one `run` each (the paper's system otherwise: N = 1000, mu = 0.5, seed 1), its summary.json,
# crossings.csv and flow.csv under validation/geometries/runs/G-E-vV/. A run whose summary.json
# exists is skipped, so the script resumes. Then prints the table of README.md.
#   bash validation/geometries/run.sh [BINARY]      (default: target/release/beltsim-rapier)
set -euo pipefail
cd "$(dirname "$0")/../.."
bin=${1:-target/release/beltsim-rapier}
out=validation/geometries/runs
# Every example on the reference engine; the flat barrier and the obstacle on rapier too (rapier
# is about 10x slower; the cross-engine check of every geometry is `validate`'s, on fewer disks).
for engine in reference rapier; do
  for v in 1 6; do
    for cfg in configs/geometries/*.json; do
      g=$(basename "$cfg" .json)
      [ "$engine" = rapier ] && [ "$g" != flat ] && [ "$g" != obstacle ] && [ ! -f "$out/$g-$engine-v$v/summary.json" ] && continue
      dir=$out/$g-$engine-v$v
      [ -f "$dir/summary.json" ] && continue
      echo "$(date -u +%H:%M:%S) $g $engine v=$v" >&2
      "$bin" run "$cfg" --engine "$engine" --set belt.velocity=$v --out "$dir" > /dev/null
    done
  done
done
python3 - "$out" <<'PY'
import json, sys, pathlib
rows = []
for f in sorted(pathlib.Path(sys.argv[1]).glob("*/summary.json")):
    s = json.loads(f.read_text())
    outlets = s.get("flow_per_outlet") or {}
    per = "; ".join(f"{k} {o['flow_rate']:.2f} ± {o['flow_rate_err']:.2f}" for k, o in outlets.items()) if len(outlets) > 1 else ""
    g = f.parent.name.rsplit("-", 2)[0]
    rows.append((g, s["belt_velocity"], s["engine"], s["flow_rate"], s["flow_rate_err"], s["p_belt_velocity"],
                 s["p_slower"], s["p_at"], s["p_faster"], s["pile_window"], s["wall_seconds"], per))
print("| geometry | v [sqrt(d g)] | engine | Q [disks/sqrt(d/g)] | P (slower / at / faster) | pile over the window | per outlet Q | wall [s] |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for r in sorted(rows, key=lambda r: (r[0], r[1], r[2])):
    print(f"| {r[0]} | {r[1]:g} | {r[2]} | {r[3]:.2f} ± {r[4]:.2f} | {r[5]:.3f} ({r[6]:.3f} / {r[7]:.3f} / {r[8]:.3f}) | {r[9][0]} -> {r[9][1]} | {r[11]} | {r[10]:.0f} |")
PY
