#!/usr/bin/env python3
"""The first implementation of the arch-and-belt model (validation/outflow_model/REPORT.md), in
plain Python (no packages), written before the Rust one (src/outflow_model/) to make the pre-run
predictions of the new points: it fits the three constants on the A = 8 d, mu = 0.5 group of
validation/paper/ (Q) and on the outlet densities of validation/fields/ (same group), then
prints the predictions for the new (A, mu) pairs as JSON.

    python3 validation/outflow_model/prototype.py > validation/outflow_model/prediction.json

`--packing specific_volume` is the committed model's packing law (REPORT.md, "The packing law: chosen by a blind test"):
the area per disk, not the packing, grows linearly with the inertial number,
n = n0 / (1 + beta r d/W) (the same law to first order); it prints the predictions for the
second set of new pairs (prediction_specific_volume.json), made before they were run.

Reduced units: d = m = g = 1; A in d, v in sqrt(d g), Q in disks per sqrt(d/g).
"""
import json
import math
import sys

ARGS = sys.argv[1:]
PACKING = "linear"
if "--packing" in ARGS:
    k = ARGS.index("--packing")
    PACKING = ARGS[k + 1]
    del ARGS[k:k + 2]
if PACKING not in ("linear", "specific_volume"):
    sys.exit(f"--packing = {PACKING}: unknown, expected linear or specific_volume")
ROOT = ARGS[0] if ARGS else "."


def packing(x):
    """The packing factor at x = beta r d / W: 1 - x (the committed model) or 1 / (1 + x)."""
    return 1.0 / (1.0 + x) if PACKING == "specific_volume" else 1.0 - x


def arch_speed(a, mu, lam):
    """U0 = sqrt(2 mu g H0), H0 = lam (A - d) / 2: the exit speed under the arch's apex."""
    return math.sqrt(mu * lam * (a - 1.0))


def flow(a, mu, v, n0, lam, beta):
    """Q = n(v) (W/2) [v sqrt(1 - r^2) + U0 asin r], r = min(v/U0, 1), n = n0 (1 - beta r d/W)."""
    w = a - 1.0
    u0 = arch_speed(a, mu, lam)
    r = min(v / u0, 1.0)
    s = math.sqrt(1.0 - r * r)
    return n0 * packing(beta * r / w) * w / 2.0 * (v * s + u0 * math.asin(r))


def p_belt(a, mu, v, lam):
    u0 = arch_speed(a, mu, lam)
    r = min(v / u0, 1.0)
    s = math.sqrt(1.0 - r * r)
    return 2.0 * v * s / (v * s + u0 * math.asin(r))


def nelder_mead(f, x0, iters=20000, tol=1e-16):
    n = len(x0)
    pts = [list(x0)] + [[x + (0.1 * x if i == j else 0.0) for j, x in enumerate(x0)] for i in range(n)]
    vals = [f(p) for p in pts]
    for _ in range(iters):
        order = sorted(range(n + 1), key=lambda i: vals[i])
        pts, vals = [pts[i] for i in order], [vals[i] for i in order]
        if abs(vals[-1] - vals[0]) < tol:
            break
        c = [sum(p[j] for p in pts[:-1]) / n for j in range(n)]
        xr = [c[j] + (c[j] - pts[-1][j]) for j in range(n)]
        fr = f(xr)
        if fr < vals[0]:
            xe = [c[j] + 2 * (c[j] - pts[-1][j]) for j in range(n)]
            fe = f(xe)
            pts[-1], vals[-1] = (xe, fe) if fe < fr else (xr, fr)
        elif fr < vals[-2]:
            pts[-1], vals[-1] = xr, fr
        else:
            xc = [c[j] + 0.5 * (pts[-1][j] - c[j]) for j in range(n)]
            fc = f(xc)
            if fc < vals[-1]:
                pts[-1], vals[-1] = xc, fc
            else:
                for i in range(1, n + 1):
                    pts[i] = [pts[0][j] + 0.5 * (pts[i][j] - pts[0][j]) for j in range(n)]
                    vals[i] = f(pts[i])
    return pts[0], vals[0]


def main():
    sweep = []
    for line in open(f"{ROOT}/validation/paper/aperture/results.jsonl"):
        s = json.loads(line)["summary"]
        if s["aperture"] == 8 and s["belt_friction"] == 0.5:
            sweep.append((s["aperture"], s["belt_friction"], s["belt_velocity"], s["flow_rate"], s["flow_rate_err"]))
    fields = []
    for v in ["0.3", "1", "2", "3", "6"]:
        j = json.load(open(f"{ROOT}/validation/fields/v{v}/fields.json"))
        o = j["outlets"][0]
        fields.append((o["aperture"], 0.5, j["belt_velocity"], o["phi_fit"]["y0"]["value"], o["phi_fit"]["y0"]["err"]))

    def chi2(p):
        n0, lam, beta, phi0 = p
        if lam <= 0:
            return 1e30
        c = sum(((flow(a, mu, v, n0, lam, beta) - q) / e) ** 2 for a, mu, v, q, e in sweep)
        for a, mu, v, phi, e in fields:
            r = min(v / arch_speed(a, mu, lam), 1.0)
            c += ((phi0 * packing(beta * r / (a - 1.0)) - phi) / e) ** 2
        return c

    x, c = nelder_mead(chi2, [1.08, 1.5, 1.5, 0.83])
    x, c = nelder_mead(chi2, x)
    n0, lam, beta, phi0 = x
    pairs = [(11.0, 0.7, [0.5, 1.0, 2.0, 3.0, 4.0, 6.0]), (7.0, 0.2, [0.2, 0.4, 0.7, 1.0, 1.5, 2.5])]
    if PACKING == "specific_volume":
        # The second set, chosen before the revision's predictions were looked at: a wide
        # outlet at low friction, a mid one, a small one at high friction; six velocities at
        # 0.15, 0.35, 0.6, 0.85, 1.2 and 2 times the predicted v_c (two significant digits).
        pairs = []
        for a, mu in [(15.0, 0.3), (12.0, 0.4), (5.5, 0.7)]:
            vc = arch_speed(a, mu, lam)
            pairs.append((a, mu, [float(f"{f * vc:.2g}") for f in [0.15, 0.35, 0.6, 0.85, 1.2, 2.0]]))
    out = {
        "made_by": "validation/model/prototype.py --packing " + PACKING + " (before the runs of configs/model/)",
        "packing": PACKING,
        "units": {"aperture": "d", "belt_velocity": "sqrt(d g)", "flow_rate": "disks per sqrt(d/g)"},
        "constants": {"density": n0, "arch_height_ratio": lam, "dilatancy": beta, "reference_packing": phi0, "chi2": c,
                      "points": len(sweep) + len(fields)},
        "fitted_friction": [0.5, 0.5],
        "predictions": [],
    }
    for a, mu, vs in pairs:
        out["predictions"].append({
            "aperture": a, "friction": mu, "critical_velocity": arch_speed(a, mu, lam),
            "in_fitted_range": 0.25 <= mu <= 1.0,
            "points": [{"aperture": a, "friction": mu, "belt_velocity": v, "flow_rate": flow(a, mu, v, n0, lam, beta),
                        "p_belt_velocity": p_belt(a, mu, v, lam)} for v in vs],
        })
    json.dump(out, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
