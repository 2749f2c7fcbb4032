#!/usr/bin/env python3
"""The table of validation/ablation/REPORT.md's fields section, from the runs of runs.py: per
variant and belt speed, Q and P from the sensor, the fields' centre speed v0 and packing phi0 of
Janda's fits across the outlet, and Q against the baseline's. Run from the repository root:
    python3 validation/ablation/fields/table.py
"""
import json, math, os

ROOT = os.path.dirname(os.path.abspath(__file__))
VARIANTS = ["baseline", "thick_square", "thick_round", "disks_surfaces", "disks_centres",
            "damping_per_unit_mass", "bidisperse_1_4", "belt_spin"]


def fit(o, name):
    f = o.get(name) or {}
    y = f.get("y0") or {}
    return y.get("value"), y.get("err")


print("| v [√(d g)] | variant | Q [disks/√(d/g)] | Q / Q_baseline | P | v0 [√(d g)] | phi0 | outlet width [d] |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for v in sorted(int(d[1:]) for d in os.listdir(ROOT) if d.startswith("v") and os.path.isdir(os.path.join(ROOT, d))):
    base = None
    for name in VARIANTS:
        d = os.path.join(ROOT, f"v{v}", name)
        if not os.path.exists(os.path.join(d, "summary.json")):
            continue
        s = json.load(open(os.path.join(d, "summary.json")))
        o = json.load(open(os.path.join(d, "fields.json")))["outlets"][0]
        q, e = s["flow_rate"], s["flow_rate_err"]
        if name == "baseline":
            base = (q, e)
        ratio = "–"
        if base and name != "baseline":
            r = q / base[0]
            re = r * math.hypot(e / q, base[1] / base[0])
            ratio = f"{r:.3f} ± {re:.3f}"
        v0, v0e = fit(o, "v_fit")
        p0, p0e = fit(o, "phi_fit")
        cell = lambda x, xe: "–" if x is None else f"{x:.3f} ± {xe:.3f}"
        print(f"| {v} | {name} | {q:.3f} ± {e:.3f} | {ratio} | {s['p_belt_velocity']:.3f} | {cell(v0, v0e)} | {cell(p0, p0e)} | {o['aperture']:g} |")
