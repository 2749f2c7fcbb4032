#!/usr/bin/env python3
"""The coarse-grained fields of the ablation's variants at A = 8 d, mu = 0.5: one continuous-mode
run per (variant, belt speed) with each variant's own keys (its sweep file's `set`), N as in the
sweep, reference engine, seed 1, T = 150 sqrt(d/g), fields sampled every 1000 steps; then
`plot-fields` overlays the outlet profiles of the variants at each speed. Run from the
repository root after `cargo build --release`:
    python3 validation/ablation/fields/runs.py [VARIANT ...]
Each run goes to validation/ablation/fields/v{V}/{variant}/ (fields.csv is git-ignored).
"""
import json, os, subprocess, sys

ROOT = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.join(ROOT, "..", "..", "..")
BIN = os.path.join(REPO, "target", "release", "beltsim-rapier")
VARIANTS = sys.argv[1:] or ["baseline", "thick_square", "thick_round", "disks_surfaces", "disks_centres",
                            "damping_per_unit_mass", "bidisperse_1_4", "belt_spin"]
SPEEDS = [6, 1]
T = 150

for v in SPEEDS:
    for name in VARIANTS:
        sweep = json.load(open(os.path.join(REPO, "configs", "ablation", f"{name}.json")))
        out = os.path.join(ROOT, f"v{v}", name)
        if os.path.exists(os.path.join(out, "summary.json")):
            continue
        os.makedirs(out, exist_ok=True)
        sets = []
        for k, x in sweep["set"].items():
            sets += ["--set", f"{k}={json.dumps(x)}"]
        for k, x in [("barrier.aperture", 8), ("belt.friction", 0.5), ("belt.velocity", v),
                     ("run.mode", "continuous"), ("run.max_crossings", None), ("run.max_time", T)]:
            sets += ["--set", f"{k}={json.dumps(x)}"]
        cmd = [BIN, "run", os.path.join(REPO, "configs", "paper.json"), "--engine", "reference", *sets,
               "--threads", "1", "--out", out, "--fields", out, "--fields-every", "1000"]
        with open(os.path.join(out, "command.txt"), "w") as f:
            f.write(" ".join(cmd[1:]) + "\n")
        with open(os.path.join(out, "run.txt"), "w") as so, open(os.path.join(out, "run.err"), "w") as se:
            subprocess.run(["nice", "-n", "10", *cmd], stdout=so, stderr=se, check=True)
    dirs = [os.path.join(ROOT, f"v{v}", n) for n in VARIANTS]
    subprocess.run([BIN, "plot-fields", *dirs, "--out", os.path.join(ROOT, f"v{v}")], check=True)
