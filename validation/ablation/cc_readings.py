#!/usr/bin/env python3
"""An analysis choice, without runs: how v_c is read off P(v) (validation/ablation/REPORT.md).
`analyze` takes the first zero of P, interpolated through the last two points before it; the
paper does not say how it read v_c. Its v_c per series is read from validation/paper/fits.json
(not computed again here). The other reading: the zero of a least-squares line through the
falling part of P(v) (the points with lo < P < hi), which ignores the small tail of P past the
steep fall (with fewer than two such points, analyze's v_c). On validation/paper's 11 (A, mu)
series (seeds averaged per v), and C_c from v_c = C_c sqrt(mu g A) (least squares through the
origin, unweighted, as analyze: its C_c is reproduced from its own v_c).

    python3 validation/ablation/cc_readings.py
"""
import json, math, os
from collections import defaultdict

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
series = defaultdict(lambda: defaultdict(list))
for f in ["aperture", "friction"]:
    for line in open(os.path.join(ROOT, "validation", "paper", f, "results.jsonl")):
        s = json.loads(line)["summary"]
        series[(s["aperture"], s["belt_friction"])][s["belt_velocity"]].append(s["p_belt_velocity"])


fits = json.load(open(os.path.join(ROOT, "validation", "paper", "fits.json")))
analyze_vc = {(g["aperture"], g["friction"]): g["v_c"]["value"] for g in fits["groups"]}


def falling_part(key, pts, lo, hi):
    sel = [(v, p) for v, p in pts if lo < p < hi]
    if len(sel) < 2:
        return analyze_vc[key]
    n = len(sel)
    mv, mp = sum(v for v, _ in sel) / n, sum(p for _, p in sel) / n
    slope = sum((v - mv) * (p - mp) for v, p in sel) / sum((v - mv) ** 2 for v, _ in sel)
    return mv - mp / slope


def c_c(vcs):
    xs = [(math.sqrt(mu * a), vc) for (a, mu), vc in vcs.items()]
    c = sum(x * y for x, y in xs) / sum(x * x for x, _ in xs)
    var = sum((y - c * x) ** 2 for x, y in xs) / (len(xs) - 1)
    return c, math.sqrt(var / sum(x * x for x, _ in xs))


pts = {k: sorted((v, sum(p) / len(p)) for v, p in d.items()) for k, d in series.items()}
print("| reading of v_c | C_c | change from analyze's |")
print("| --- | --- | --- |")
base, err = c_c(analyze_vc)
assert abs(base - fits["fits"]["critical_velocity"]["c_c"]["ours"]["value"]) < 1e-9
print(f"| first zero of P (analyze) | {base:.3f} ± {err:.3f} | – |")
for lo, hi in [(0.02, 0.6), (0.05, 0.75), (0.1, 0.9)]:
    c, e = c_c({k: falling_part(k, p, lo, hi) for k, p in pts.items()})
    print(f"| zero of a line through the points with {lo} < P < {hi} | {c:.3f} ± {e:.3f} | {c - base:+.3f} |")
