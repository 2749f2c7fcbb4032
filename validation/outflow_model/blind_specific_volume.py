#!/usr/bin/env python3
"""The revision's blind test: prediction_specific_volume.json (committed before the runs) against the runs
of configs/outflow_model/blind_{a12_mu04,a15_mu03,a55_mu07}.json
(validation/outflow_model/blind_specific_volume/*/results.jsonl), point by point, and the
largest and mean errors of Q; also the committed (linear) model's Q at the same points.

    python3 validation/outflow_model/blind_specific_volume.py
"""
import glob, json, math, os

HERE = os.path.dirname(os.path.abspath(__file__))
pred = json.load(open(os.path.join(HERE, "prediction_specific_volume.json")))
lin = json.load(open(os.path.join(HERE, "model_linear.json")))["constants"]
P = {(p["aperture"], p["friction"], q["belt_velocity"]): q for p in pred["predictions"] for q in p["points"]}


def linear_q(a, mu, v):
    w = a - 1.0
    u0 = math.sqrt(mu * lin["arch_height_ratio"] * w)
    r = min(v / u0, 1.0)
    n = lin["density"] * (1 - lin["dilatancy"] * r / w)
    return n * w / 2 * (v * math.sqrt(1 - r * r) + u0 * math.asin(r))


print("| A [d] | mu | v [sqrt(d g)] | Q predicted | Q simulated [disks/sqrt(d/g)] | error [%] | committed linear model's error [%] | P predicted | P simulated |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
errs, lin_errs = {}, {}
for f in sorted(glob.glob(os.path.join(HERE, "blind_specific_volume", "*", "results.jsonl"))):
    for line in open(f):
        s = json.loads(line)["summary"]
        k = (s["aperture"], s["belt_friction"], s["belt_velocity"])
        q = P[k]
        e = 100 * (q["flow_rate"] / s["flow_rate"] - 1)
        el = 100 * (linear_q(*k) / s["flow_rate"] - 1)
        errs.setdefault(k[:2], []).append(abs(e))
        lin_errs.setdefault(k[:2], []).append(abs(el))
        print(f"| {k[0]:g} | {k[1]:g} | {k[2]:g} | {q['flow_rate']:.3f} | {s['flow_rate']:.3f} ± {s['flow_rate_err']:.3f} | "
              f"{e:+.1f} | {el:+.1f} | {q['p_belt_velocity']:.3f} | {s['p_belt_velocity']:.3f} |")
print()
print("| pair | points | largest error of Q, revision [%] | mean [%] | largest, committed linear model [%] |")
print("| --- | --- | --- | --- | --- |")
for g in errs:
    print(f"| A = {g[0]:g} d, mu = {g[1]:g} | {len(errs[g])} | {max(errs[g]):.1f} | {sum(errs[g]) / len(errs[g]):.1f} | {max(lin_errs[g]):.1f} |")
every = [e for g in errs for e in errs[g]]
print(f"| all | {len(every)} | {max(every):.1f} | {sum(every) / len(every):.1f} | {max(e for g in lin_errs for e in lin_errs[g]):.1f} |")
