#!/usr/bin/env python3
"""The REPORT's table from the --fields directories given (default: validation/fields/v*):
per run, the sensor's Q and the flux integrated across the outlet, and Janda's fits of
v_y(x) = v_0 (1 - (2x/A)^2)^a and phi(x) = phi_0 (1 - (2x/A)^2)^b, with their batch errors,
and the detachment height h at the outlet's centre and at x = +-A/4."""
import csv, glob, json, os, sys

dirs = sys.argv[1:] or sorted(glob.glob("validation/fields/v*"), key=lambda d: float(d.split("/v")[-1]))
print("| v [sqrt(d g)] | samples | Q sensor [1/sqrt(d/g)] | Q fields | fields / sensor | v_0 / v | a | phi_0 | b | h(0) [d] | h(+-A/4) [d] |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for d in dirs:
    f = os.path.join(d, "fields.json")
    if not os.path.exists(f):
        print(f"| {d}: not finished | | | | | | | | | | |")
        continue
    j = json.load(open(f))
    v = j["belt_velocity"]
    o = j["outlets"][0]
    qf, qs, qse = o["flow_rate_fields"], o["flow_rate_sensor"], o["flow_rate_sensor_err"]
    vf, pf = o["v_fit"], o["phi_fit"]
    h = {}
    for r in csv.DictReader(open(os.path.join(d, "detachment.csv"))):
        if r["outlet"] == "0" and r["h"]:
            h[float(r["s"])] = float(r["h"])
    a4 = o["aperture"] / 4
    side = [h.get(s) for s in (-a4, a4) if h.get(s) is not None]
    pm = lambda e, k=3: f"{e['value']:.{k}f} ± {e['err']:.{k}f}"
    print(f"| {v} | {o['samples']} | {qs:.3f} ± {qse:.3f} | {pm(qf)} | {qf['value'] / qs:.4f} "
          f"| {vf['y0']['value'] / v:.3f} ± {vf['y0']['err'] / v:.3f} | {pm(vf['a'])} "
          f"| {pm(pf['y0'])} | {pm(pf['a'])} | {h.get(0.0, float('nan')):.2f} "
          f"| {sum(side) / len(side) if side else float('nan'):.2f} |")
