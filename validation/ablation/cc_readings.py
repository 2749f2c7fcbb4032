#!/usr/bin/env python3
"""An analysis choice, without runs: how v_c is read off P(v) (validation/ablation/REPORT.md).
`analyze` takes the first zero of P, interpolated through the last two points before it; the
paper does not say how it read v_c. The other reading here: the zero of a least-squares line
through the falling part of P(v) (the points with lo < P < hi), which ignores the small tail
of P past the steep fall. On validation/paper's 11 (A, mu) series (seeds averaged per v), and
C_c from v_c = C_c sqrt(mu g A) (least squares through the origin, unweighted, as analyze).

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


def first_zero(pts):
    for k, (v, p) in enumerate(pts):
        if p == 0:
            if k >= 2 and pts[k - 1][1] < pts[k - 2][1]:
                (v1, p1), (v2, p2) = pts[k - 2], pts[k - 1]
                return min(max(v2 + p2 * (v2 - v1) / (p1 - p2), v2), v)
            return v
    return None


def falling_part(pts, lo, hi):
    sel = [(v, p) for v, p in pts if lo < p < hi]
    if len(sel) < 2:
        return first_zero(pts)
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
base, _ = c_c({k: first_zero(p) for k, p in pts.items()})
print(f"| first zero of P (analyze) | {base:.3f} ± {c_c({k: first_zero(p) for k, p in pts.items()})[1]:.3f} | – |")
for lo, hi in [(0.02, 0.6), (0.05, 0.75), (0.1, 0.9)]:
    c, e = c_c({k: falling_part(p, lo, hi) for k, p in pts.items()})
    print(f"| zero of a line through the points with {lo} < P < {hi} | {c:.3f} ± {e:.3f} | {c - base:+.3f} |")
