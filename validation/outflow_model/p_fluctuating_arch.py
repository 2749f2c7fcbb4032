#!/usr/bin/env python3
"""P with a fluctuating arch (validation/outflow_model/REPORT.md, "Where the model fails"):
an exploration after every point of validation/paper and the first new pairs had been seen, not
part of `predict`. Two changes to the P of the model, each on the scale of one disk diameter d
(no fitted constant; other scales are shown for what they do):
  - the height a disk leaves the arch from fluctuates, H(x) + sigma_H xi (xi Gaussian): the arch
    is made of disks, its line is defined to within about one of them (sigma_H = 1.1 d gives
    the measured 10-90 % spread of the exit speed at one lane, A = 8 d, v = 6);
  - a disk counts in P (>= 0.99 v) only if it rode at the belt speed for a while: having
    reached it h_v = H' - (0.99 v)^2/(2 mu g) above the exit line, it counts with probability
    1 - exp(-h_v/ell) (a disk that just reached v is knocked off it by its slower neighbours).
Q is left as the model has it (a disk at 0.98 v carries 0.98 of the flow). lambda from the
committed assets/outflow_model.json. Judged on the points seen (validation/paper and
blind_linear_packing/, v <= 10) and, separately, on the blind pairs of blind_specific_volume/
(their P not looked at when the form was chosen).

    python3 validation/outflow_model/p_fluctuating_arch.py
"""
import glob, json, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
seen = (json.load(open(os.path.join(HERE, "paper", "comparison.json")))["rows"]
        + json.load(open(os.path.join(HERE, "blind_linear_packing", "comparison.json")))["rows"])
blind = []
for f in sorted(glob.glob(os.path.join(HERE, "blind_specific_volume", "*", "results.jsonl"))):
    for line in open(f):
        s = json.loads(line)["summary"]
        blind.append(dict(aperture=s["aperture"], friction=s["belt_friction"], v=s["belt_velocity"], p=s["p_belt_velocity"]))
lam = json.load(open(os.path.join(HERE, "..", "..", "assets", "outflow_model.json")))["constants"]["arch_height_ratio"]
NODES = [-4 + 8 * (k + 0.5) / 41 for k in range(41)]
WEIGHTS = [math.exp(-z * z / 2) for z in NODES]


def p_model(a, mu, v, ell, sigma_h, lanes=200, tol=0.01):
    h0 = lam * (a - 1.0) / 2
    h_reach = (v * (1 - tol)) ** 2 / (2 * mu)
    num = den = 0.0
    for i in range(lanes):
        s = (i + 0.5) / lanes
        h = h0 * (1 - s * s)
        for z, w in zip(NODES, WEIGHTS):
            hp = max(h + sigma_h * z, 0.0)
            speed = min(v, math.sqrt(2 * mu * hp))
            den += w * speed
            if hp > h_reach:
                num += w * speed * ((1 - math.exp(-(hp - h_reach) / ell)) if ell > 0 else 1.0)
    return num / den


def p_model_relative(a, mu, v, ell, sigma_u, lanes=200, tol=0.01):
    """The same ride condition with a relative spread sigma_u of each lane's exit speed instead
    (U (1 + sigma_u xi); 0.097 is the measured one) in place of the arch height's."""
    h0 = lam * (a - 1.0) / 2
    h_reach = (v * (1 - tol)) ** 2 / (2 * mu)
    num = den = 0.0
    for i in range(lanes):
        s = (i + 0.5) / lanes
        u_lane = math.sqrt(2 * mu * h0 * (1 - s * s))
        for z, w in zip(NODES, WEIGHTS):
            u = max(u_lane * (1 + sigma_u * z), 0.0)
            speed = min(v, u)
            den += w * speed
            hp = u * u / (2 * mu)
            if hp > h_reach:
                num += w * speed * ((1 - math.exp(-(hp - h_reach) / ell)) if ell > 0 else 1.0)
    return num / den


def judge(rows, ell, sigma_h, law=None):
    law = law or p_model
    errs, worst = [], (0.0, "")
    for r in rows:
        if r["v"] > 10:
            continue
        p = law(r["aperture"], r["friction"], r["v"], ell, sigma_h)
        e = abs(p - r["p"])
        errs.append(e)
        if e > worst[0]:
            worst = (e, f"A = {r['aperture']:g}, mu = {r['friction']:g}, v = {r['v']:g}: {r['p']:.3f}, {p:.3f}")
    return f"{worst[0]:.3f} ({worst[1]}) | {sum(errs) / len(errs):.3f} | {sum(e > 0.1 for e in errs)} of {len(errs)}"


print("| ell [d] | sigma_H [d] | seen: largest abs(P_model - P_sim) (where: P_sim, P_model) | mean | above 0.1 | blind (blind_specific_volume): largest | mean | above 0.1 |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for ell, sigma_h in [(0, 0), (0, 1), (0.5, 0), (1, 0), (0.5, 1), (1, 1), (1, 1.5), (2, 1)]:
    print(f"| {ell} | {sigma_h} | {judge(seen, ell, sigma_h)} | {judge(blind, ell, sigma_h)} |", flush=True)

print()
print("With a relative spread of the exit speed (sigma_u) instead of the arch height's:")
print()
print("| ell [d] | sigma_u | seen: largest (where) | mean | above 0.1 | blind: largest | mean | above 0.1 |")
print("| --- | --- | --- | --- | --- | --- | --- | --- |")
for ell, sigma_u in [(1, 0.097), (0.5, 0.097), (0.5, 0.05)]:
    print(f"| {ell} | {sigma_u} | {judge(seen, ell, sigma_u, p_model_relative)} | {judge(blind, ell, sigma_u, p_model_relative)} |", flush=True)
