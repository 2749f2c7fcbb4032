#!/usr/bin/env python3
"""What P depends on, and how far a lane-threshold form of P can reach
(validation/outflow_model/REPORT.md, "Where the model fails"). Written after the data were seen:
an exploration, not in `predict`.

1. The profile of P across the outlet, from the crossings of the ablation's baseline runs
   (validation/ablation/window_whole/crossings, the baseline_remeasured steady windows;
   A = 6 ... 13 d, mu = 0.1 ... 1): P in bands of s = 2x/W, W = A - d, at v/U0 = 0.35 and 0.70
   (U0 from assets/outflow_model.json).
2. Three forms of P built on the model's lanes (U(x) = U0 sqrt(1 - s^2); the flux weights of
   the Q model): (a) a ceiling c times the lanes' P with a Gaussian relative spread sigma of U;
   (b) c times the fraction of the flux in lanes with U >= kappa v (a disk keeps the belt speed
   only with a margin); (c) both. Each fitted on A = 8 d, mu = 0.5 (as assets/outflow_model.json),
   then every point seen (validation/outflow_model/paper, blind_linear_packing) and the blind
   points (blind_specific_volume); and (c) fitted minimax on every point seen: the best this
   family can do at all.

    python3 validation/outflow_model/p_collapse.py
"""
import csv, functools, json, math, os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
R = os.path.join(ROOT, "validation", "outflow_model")
AB = os.path.join(ROOT, "validation", "ablation")
lam = json.load(open(os.path.join(ROOT, "assets", "outflow_model.json")))["constants"]["arch_height_ratio"]
seen = (json.load(open(os.path.join(R, "paper", "comparison.json")))["rows"]
        + json.load(open(os.path.join(R, "blind_linear_packing", "comparison.json")))["rows"])
blind = json.load(open(os.path.join(R, "blind_specific_volume", "comparison.json")))["rows"]
seen = [x for x in seen if x["v"] <= 10]
blind = [x for x in blind if x["v"] <= 10]
group = [x for x in seen if x["aperture"] == 8 and x["friction"] == 0.5]


def u0(a, mu):
    return math.sqrt(mu * lam * (a - 1.0))


# 1. The profiles.
print("P in bands of s = 2x/W across the outlet (crossings in the steady window; in brackets the")
print("model's U(x)/v at the band's centre: a lane rides in the model when it is >= 1)")
print()
print("| A [d] | mu | v [sqrt(d g)] | v/U0 | s in [0, 0.2) | [0.2, 0.4) | [0.4, 0.6) | [0.6, 0.8) | [0.8, 1.2) |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
base = {}
for line in open(os.path.join(AB, "baseline_remeasured", "results.jsonl")):
    d = json.loads(line)
    base[d["index"]] = d
for i in [1, 7, 13, 19, 25, 31, 2, 8, 14, 20, 26, 32]:
    d = base[i]
    t0, t1 = d["summary"]["steady_window"]
    a, mu, v = (d["point"][k] for k in ("barrier.aperture", "belt.friction", "belt.velocity"))
    w, r = a - 1.0, v / u0(a, mu)
    rows = [c for c in csv.DictReader(open(os.path.join(AB, "window_whole", "crossings", f"point-{i}.csv")))
            if t0 <= float(c["t"]) <= t1]
    cells = []
    for lo, hi in [(0, 0.2), (0.2, 0.4), (0.4, 0.6), (0.6, 0.8), (0.8, 1.2)]:
        band = [c for c in rows if lo <= abs(2 * float(c["x"]) / w) < hi]
        p = sum(int(c["at_belt_velocity"]) for c in band) / len(band)
        s = 0.5 * (lo + hi)
        ux = math.sqrt(max(0.0, 1 - s * s)) / r
        cells.append(f"{p:.2f} ({ux:.2f})")
    print(f"| {a:g} | {mu:g} | {v:g} | {r:.2f} | " + " | ".join(cells) + " |")


# 2. The forms.
@functools.lru_cache(None)
def lanes_p(r, kappa, sigma, lanes=200, nodes=25):
    """Flux-weighted fraction of disks whose lane's free speed U (1 + sigma z) reaches kappa v."""
    num = den = 0.0
    for i in range(lanes):
        s = (i + 0.5) / lanes
        ul = math.sqrt(1 - s * s) / r  # U(x)/v
        flux = min(1.0, ul)
        if sigma == 0:
            hold = 1.0 if ul >= kappa else 0.0
        else:
            tw = hw = 0.0
            for k in range(nodes):
                z = -4 + 8 * (k + 0.5) / nodes
                wgt = math.exp(-z * z / 2)
                tw += wgt
                hw += wgt * (ul * (1 + sigma * z) >= kappa)
            hold = hw / tw
        num += flux * hold
        den += flux
    return num / den


def p_form(x, c, kappa, sigma):
    return c * lanes_p(round(x["v"] / u0(x["aperture"], x["friction"]), 3), kappa, sigma)


def errors(rows, c, kappa, sigma):
    e = sorted(((abs(p_form(x, c, kappa, sigma) - x["p"]), x) for x in rows), key=lambda t: -t[0])
    worst = e[0][1]
    where = f"A = {worst['aperture']:g}, mu = {worst['friction']:g}, v = {worst['v']:g}: {worst['p']:.3f}, {p_form(worst, c, kappa, sigma):.3f}"
    return f"{e[0][0]:.3f} ({where}) | {sum(t[0] for t in e) / len(e):.3f} | {sum(t[0] > 0.1 for t in e)} of {len(e)}"


cs = [0.88 + 0.01 * i for i in range(9)]
forms = {
    "(a) c, sigma": [(c, 0.99, s) for c in cs for s in [0.05, 0.1, 0.15, 0.2, 0.25, 0.3]],
    "(b) c, kappa": [(c, k, 0.0) for c in cs for k in [1.0 + 0.02 * i for i in range(16)]],
    "(c) c, kappa, sigma": [(c, k, s) for c in cs[::2] for k in [1.0, 1.05, 1.1, 1.15, 1.2] for s in [0.05, 0.1, 0.15, 0.2]],
}
print()
print("| form | fitted on | c | kappa | sigma | seen: largest abs(P_form - P_sim) (where: P_sim, P_form) | mean | above 0.1 | blind: largest | mean | above 0.1 |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
print(f"| the model (c = 1, kappa = 1, sigma = 0) | - | 1 | 1 | 0 | {errors(seen, 1.0, 1.0, 0.0)} | {errors(blind, 1.0, 1.0, 0.0)} |")
for name, grid in forms.items():
    c, k, s = min(grid, key=lambda p: sum((p_form(x, *p) - x["p"]) ** 2 for x in group))
    print(f"| {name} | A = 8 d, mu = 0.5 (least squares) | {c:.2f} | {k:.2f} | {s:.2f} | {errors(seen, c, k, s)} | {errors(blind, c, k, s)} |")
c, k, s = min(forms["(c) c, kappa, sigma"], key=lambda p: max(abs(p_form(x, *p) - x["p"]) for x in seen))
print(f"| (c) c, kappa, sigma | every point seen (minimax) | {c:.2f} | {k:.2f} | {s:.2f} | {errors(seen, c, k, s)} | {errors(blind, c, k, s)} |")
