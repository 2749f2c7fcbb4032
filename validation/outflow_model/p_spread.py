#!/usr/bin/env python3
"""Would a spread of the exit speeds fix the model's P? (validation/outflow_model/REPORT.md,
"Where the model fails".) Each lane's free exit speed U(x) = U0 sqrt(1 - (2x/W)^2) is given a Gaussian
relative spread sigma (a fourth constant; 0.097 is the measured 10-90 % spread of the crossing
speeds at one lane, A = 8 d, mu = 0.5, v = 6, validation/fields/v6/crossings.csv); a disk counts
in P when U (1 + sigma xi) >= 0.99 v, and rides at min(v, U (1 + sigma xi)). lambda as in
model_linear.json; every point of validation/paper and the new pairs (v <= 10). Then the crossings
per lane at A = 8 d, v = 1, 2, 3 (validation/fields/vV/crossings.csv): what the lanes do.

    python3 validation/outflow_model/p_spread.py
"""
import csv, json, math, os

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
R = os.path.join(ROOT, "validation", "outflow_model")
rows = (json.load(open(os.path.join(R, "paper", "comparison.json")))["rows"]
        + json.load(open(os.path.join(R, "blind_linear_packing", "comparison.json")))["rows"])
lam = json.load(open(os.path.join(R, "model_linear.json")))["constants"]["arch_height_ratio"]


def p_model(a, mu, v, sigma, tol=0.01, lanes=400, nodes=41):
    w = a - 1.0
    u0 = math.sqrt(mu * lam * w)
    num = den = 0.0
    for i in range(lanes):
        s = (i + 0.5) / lanes
        u_lane = u0 * math.sqrt(1 - s * s)
        for k in range(nodes):
            z = -4 + 8 * (k + 0.5) / nodes
            weight = math.exp(-z * z / 2)
            u = u_lane * (1 + sigma * z)
            reach = u >= v * (1 - tol) if sigma > 0 else u_lane >= v
            speed = min(v, max(u, 0.0))
            num += weight * speed * reach
            den += weight * speed
    return num / den


print("| sigma | largest abs(P_model - P_sim) | where (A [d], mu, v [sqrt(d g)]: P_sim, P_model) | mean | points above 0.1 |")
print("| --- | --- | --- | --- | --- |")
for sigma in [0.0, 0.05, 0.097, 0.15]:
    errs, worst = [], (0.0, None)
    for r in rows:
        if r["v"] > 10:
            continue
        p = p_model(r["aperture"], r["friction"], r["v"], sigma)
        e = abs(p - r["p"])
        errs.append(e)
        if e > worst[0]:
            worst = (e, f"A = {r['aperture']:g}, mu = {r['friction']:g}, v = {r['v']:g}: {r['p']:.3f}, {p:.3f}")
    print(f"| {sigma} | {worst[0]:.3f} | {worst[1]} | {sum(errs) / len(errs):.3f} | {sum(e > 0.1 for e in errs)} of {len(errs)} |")

print()
print("| v [sqrt(d g)] | \\|x\\| band [d] | crossings | median v_y [sqrt(d g)] | fraction >= 0.99 v | 10 % and 90 % of v_y |")
print("| --- | --- | --- | --- | --- | --- |")
for v in ["1", "2", "3"]:
    bands = {}
    for r in csv.DictReader(open(os.path.join(ROOT, "validation", "fields", f"v{v}", "crossings.csv"))):
        bands.setdefault(int(abs(float(r["x"]))), []).append(-float(r["vy"]))
    for b in sorted(bands):
        s = sorted(bands[b])
        n = len(s)
        reach = sum(q >= 0.99 * float(v) for q in s) / n
        print(f"| {v} | [{b}, {b + 1}) | {n} | {s[n // 2]:.2f} | {reach:.2f} | {s[n // 10]:.2f}, {s[9 * n // 10]:.2f} |")
