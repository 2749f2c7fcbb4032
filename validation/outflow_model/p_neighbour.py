"""P with a geometric riding condition (no fitted constant): a disk keeps the belt speed only if
the disks just downstream of it, whose centres lie half a diameter to either side in a dense
packing, ride too, i.e. the riding lanes shrink from |x| < x* to |x| < x* - delta, delta = d/2.
Also delta = 0 (the model), d/4, 3d/4 and d for comparison. Q is unchanged (the lanes' speeds
are not, to first order: a disk knocked off v leaves just below it).

A second table adds a fluctuating arch, also without a fitted constant: the height a disk leaves
the arch from is H(x) + sigma_H xi, xi a standard normal (the arch is made of disks, its line
defined to about one of them: sigma_H = d gives the measured 10-90 % spread of the exit speed at
one lane at A = 8 d), averaged over xi for the riding flux and the whole flux.

Reads assets/outflow_model.json and the comparison rows of validation/outflow_model/paper/,
blind_linear_packing/ and blind_specific_volume/ (their measured P); prints the largest and mean |P_form - P_sim| and the points above 0.1 (v <= 10).
"""
import json
import math

lam = json.load(open("assets/outflow_model.json"))["constants"]["arch_height_ratio"]


def p_form(a, mu, v, delta):
    w = a - 1.0
    u0 = math.sqrt(mu * lam * w)
    r = min(v / u0, 1.0)
    s_star = math.sqrt(1.0 - r * r)
    s_ride = max(0.0, s_star - 2.0 * delta / w)  # delta [d] in s = 2x/W
    return 2.0 * v * s_ride / (v * s_star + u0 * math.asin(r))


sets = {n: json.load(open(f"validation/outflow_model/{n}/comparison.json"))["rows"] for n in ("paper", "blind_linear_packing", "blind_specific_volume")}


def table(params, form):
    """One markdown table: per parameter tuple and set, the largest and mean |P_form - P_sim|."""
    for args in params:
        for name, rows in sets.items():
            errs = []
            for r in rows:
                if r["v"] <= 10:
                    p = form(r["aperture"], r["friction"], r["v"], *args)
                    errs.append((abs(p - r["p"]), r, p))
            e, r, p = max(errs, key=lambda x: x[0])
            mean = sum(x[0] for x in errs) / len(errs)
            above = sum(x[0] > 0.1 for x in errs)
            where = f"A = {r['aperture']:g}, mu = {r['friction']:g}, v = {r['v']:g}: {r['p']:.3f}, {p:.3f}"
            cols = " | ".join(f"{x:g}" for x in args)
            print(f"| {cols} | {name} | {e:.3f} ({where}) | {mean:.3f} | {above} of {len(errs)} |")


print("| delta [d] | set | largest abs(P_form - P_sim) (where: P_sim, P_form) | mean | above 0.1 |")
print("| --- | --- | --- | --- | --- |")
table([(d,) for d in (0.0, 0.25, 0.5, 0.75, 1.0)], p_form)


def p_fluctuating(a, mu, v, delta, sigma_h, lanes=200, nodes=40):
    """P with the lanes narrowed by delta [d] and the arch height fluctuating by sigma_h [d]."""
    w = a - 1.0
    h0 = lam * w / 2.0
    dx = w / lanes
    xs = [-w / 2 + (k + 0.5) * dx for k in range(lanes)]
    if sigma_h > 0:
        zs = [-4.0 + 8.0 * (k + 0.5) / nodes for k in range(nodes)]
        ws = [math.exp(-0.5 * z * z) for z in zs]
    else:
        zs, ws = [0.0], [1.0]
    ride = total = 0.0
    for z, wz in zip(zs, ws):
        hz = lambda x: max(h0 * (1.0 - (2.0 * x / w) ** 2) + sigma_h * z, 0.0)
        for x in xs:
            u_free = math.sqrt(2.0 * mu * hz(x))
            total += wz * min(v, u_free)
            # rides if the lanes delta to either side reach v too (and lie inside the outlet)
            if abs(x) + delta <= w / 2 and all(
                math.sqrt(2.0 * mu * hz(x + e)) >= v for e in (-delta, 0.0, delta)
            ):
                ride += wz * v
    return ride / total


print()
print("| delta [d] | sigma_H [d] | set | largest abs(P_form - P_sim) (where: P_sim, P_form) | mean | above 0.1 |")
print("| --- | --- | --- | --- | --- | --- |")
table(((0.5, 0.0), (0.5, 0.5), (0.5, 1.0), (0.0, 1.0)), p_fluctuating)
