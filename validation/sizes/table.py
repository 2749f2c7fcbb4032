#!/usr/bin/env python3
"""The tables of validation/sizes/README.md from the sweeps' results files: Q and P at A = 8 d,
mu = 0.5 for mono and bidisperse (ratio 1.4, half large) packs of N = 1000, per engine and belt
velocity, as the mean over the seeds run so far with its standard error (the project's
`stats::mean_over_runs`: the scatter over seeds over sqrt(n), never less than the runs' own errors
combined, sqrt(sum err_i^2)/n; Q's own error is its batch-means error, P's the binomial one over
the window's crossings); psi_6 of each settled pack; then the two engines against each other.
Run from the repository root:
    python3 validation/sizes/table.py
"""
import json, math, os, statistics as st

ROOT = os.path.dirname(os.path.abspath(__file__))
RUNS = [("mono", "reference"), ("mono", "rapier"), ("bidisperse", "reference"), ("bidisperse", "rapier")]


def mean_over_runs(runs):
    """(mean, error) of (value, error) pairs, as src/stats.rs does."""
    if not runs:
        return float("nan"), float("nan")
    n = len(runs)
    mean = sum(r[0] for r in runs) / n
    own = math.sqrt(sum(r[1] ** 2 for r in runs)) / n
    if n == 1:
        return mean, own
    return mean, max(st.stdev([r[0] for r in runs]) / math.sqrt(n), own)


def p_err(p, n):
    return math.sqrt(p * (1 - p) / max(n, 1))


def fmt(m, e, digits):
    if math.isnan(m):
        return "–"
    return f"{m:.{digits}f} ± {e:.{digits}f}"


results = {}
print("| disks | engine | v [sqrt(d g)] | seeds | Q [disks/sqrt(d/g)] | P | Q small / large [disks/sqrt(d/g)] | psi_6 of the packs |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for dist, engine in RUNS:
    path = os.path.join(ROOT, f"{dist}-{engine}", "results.jsonl")
    if not os.path.exists(path):
        continue
    lines = [json.loads(l) for l in open(path) if l.strip()]
    for v in (1.0, 6.0):
        rows = sorted((l for l in lines if l["point"]["belt.velocity"] == v), key=lambda l: l["point"]["seed"])
        s = [r["summary"] for r in rows]
        q = mean_over_runs([(x["flow_rate"], x["flow_rate_err"]) for x in s])
        p = mean_over_runs([(x["p_belt_velocity"], p_err(x["p_belt_velocity"], x["window_exits"])) for x in s])
        classes = [x.get("size_classes", {}) for x in s]
        split = "–"
        if classes and all("small" in c for c in classes):
            qs = mean_over_runs([(c["small"]["flow_rate"], c["small"]["flow_rate_err"]) for c in classes])
            ql = mean_over_runs([(c["large"]["flow_rate"], c["large"]["flow_rate_err"]) for c in classes])
            split = f"{fmt(*qs, 2)} / {fmt(*ql, 2)}"
        psi = ", ".join("–" if x.get("psi_6") is None else f"{x['psi_6']:.3f}" for x in s)
        results[(dist, engine, v)] = (q, p)
        print(f"| {dist} | {engine} | {v:g} | {len(rows)} | {fmt(*q, 2)} | {fmt(*p, 3)} | {split} | {psi} |")

print()
print("| disks | v [sqrt(d g)] | Q rapier - reference [disks/sqrt(d/g)] | in combined sigma | P rapier - reference | in combined sigma |")
print("| --- | --- | --- | --- | --- | --- |")
for dist in ("mono", "bidisperse"):
    for v in (1.0, 6.0):
        a, b = results.get((dist, "reference", v)), results.get((dist, "rapier", v))
        if not a or not b:
            continue
        cells = []
        for k, digits in ((0, 2), (1, 3)):
            d = b[k][0] - a[k][0]
            sig = math.hypot(a[k][1], b[k][1])
            cells += [f"{d:+.{digits}f}", f"{abs(d) / sig:.1f}" if sig > 0 else "–"]
        print(f"| {dist} | {v:g} | " + " | ".join(cells) + " |")
