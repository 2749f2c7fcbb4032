#!/usr/bin/env python3
"""The table of validation/sizes/README.md from the sweeps' results files: Q and P at A = 8 d,
mu = 0.5 for mono and bidisperse (ratio 1.4, half large) packs of N = 1000, per engine and belt
velocity, as the mean over the seeds run so far with its standard error (the scatter over seeds
over sqrt(n)); psi_6 of each settled pack. Run from the repository root:
    python3 validation/sizes/table.py
"""
import json, math, os, statistics as st

ROOT = os.path.dirname(os.path.abspath(__file__))
RUNS = [("mono", "reference"), ("mono", "rapier"), ("bidisperse", "reference"), ("bidisperse", "rapier")]


def mean_se(xs):
    if not xs:
        return float("nan"), float("nan")
    if len(xs) == 1:
        return xs[0], float("nan")
    return st.mean(xs), st.stdev(xs) / math.sqrt(len(xs))


def fmt(m, e, digits):
    if math.isnan(m):
        return "–"
    if math.isnan(e):
        return f"{m:.{digits}f}"
    return f"{m:.{digits}f} ± {e:.{digits}f}"


print("| disks | engine | v [sqrt(d g)] | seeds | Q [disks/sqrt(d/g)] | P | Q small / large | psi_6 of the packs |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for dist, engine in RUNS:
    path = os.path.join(ROOT, f"{dist}-{engine}", "results.jsonl")
    if not os.path.exists(path):
        continue
    lines = [json.loads(l) for l in open(path) if l.strip()]
    for v in (1.0, 6.0):
        rows = [l for l in lines if l["point"]["belt.velocity"] == v]
        rows.sort(key=lambda l: l["point"]["seed"])
        q = [r["summary"]["flow_rate"] for r in rows]
        p = [r["summary"]["p_belt_velocity"] for r in rows]
        classes = [r["summary"].get("size_classes", {}) for r in rows]
        qs = [c["small"]["flow_rate"] for c in classes if "small" in c]
        ql = [c["large"]["flow_rate"] for c in classes if "large" in c]
        psi = [r["summary"].get("psi_6") for r in rows]
        psi_s = ", ".join("–" if x is None else f"{x:.3f}" for x in psi)
        split = f"{fmt(*mean_se(qs), 2)} / {fmt(*mean_se(ql), 2)}" if qs else "–"
        print(f"| {dist} | {engine} | {v:g} | {len(rows)} | {fmt(*mean_se(q), 2)} | {fmt(*mean_se(p), 3)} | {split} | {psi_s} |")
