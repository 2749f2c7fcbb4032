#!/usr/bin/env python3
"""The ablation table (validation/ablation/REPORT.md) from the sweeps' results: runs
`beltsim-rapier analyze` on each variant's results.jsonl (it writes fits.json beside it), then
tabulates the paper's constants per variant with their errors and their change from the
baseline. Run from the repository root after `cargo build --release`:
    python3 validation/ablation/table.py
"""
import glob, json, math, os, subprocess

ROOT = os.path.dirname(os.path.abspath(__file__))
BIN = os.path.join(ROOT, "..", "..", "target", "release", "beltsim-rapier")
# baseline_remeasured: the baseline measured on window_whole's record (the code since the cell
# sort, 78dcc7b: the same trajectories a run gives); baseline: its runs, 22 of them by the code
# before the cell sort.
VARIANTS = ["baseline_remeasured", "baseline", "thick_square", "thick_round", "disks_surfaces", "disks_centres", "wide_frame",
            "window_whole", "window_crossings", "window_time", "p_within", "p_within_5", "p_within_10", "dt_small",
            "damping_per_unit_mass", "bidisperse_1_2", "bidisperse_1_4", "belt_spin",
            "bidisperse_1_4_disks_centres"]
POINTS = 36
# Points whose outlet clogged for good (the sweep records no result for a run with too few
# crossings; its log says so): they are results of the variant, not work left to do.
# Those run before `sweep` wrote failed.jsonl are listed here; later ones are read from it (a
# point that failed because its outlet clogged, i.e. too few crossings for a window).
CLOGGED = {"bidisperse_1_4": ["A = 6 d, v = 0.12", "A = 6 d, v = 0.75"], "bidisperse_1_2": ["A = 6 d, v = 0.12"]}
for _v in glob.glob(os.path.join(ROOT, "*", "failed*.jsonl")):
    _name = os.path.basename(os.path.dirname(_v))
    for _line in open(_v):
        _f = json.loads(_line)
        if "clogged" in _f["error"] or "too few crossings" in _f["error"]:
            CLOGGED.setdefault(_name, []).append(_f["point"])
PAPER = {"C": 0.866, "k": 3.23, "c_low": 1.0, "k_low": 3.23, "C_c": 1.3, "P_low": 0.8}
# The paper's laws at A = 8 d, mu = 0.5: the plateau C sqrt(mu) (A - k)^(3/2) and the low-v
# slope Q/v = A - k [disks per d]. C and k are correlated (0.95 in our fits), so these two
# numbers show a variant's effect on the flow itself better than C and k apart.
PAPER["Qsat8"] = PAPER["C"] * math.sqrt(0.5) * (8 - PAPER["k"]) ** 1.5
PAPER["slope8"] = 8 - PAPER["k_low"]
# The four numbers the issue asks a variant to land on.
TARGET = ["C", "k", "C_c", "P_low"]


def est(node):
    if not node or node.get("status", "ok") != "ok":
        return None
    o = node.get("ours", node)
    return (o["value"], o["err"])


def at_a8(fits, key):
    for g in fits["groups"]:
        if g["aperture"] == 8.0 and g["friction"] == 0.5:
            return est(g[key]["value"] if g[key].get("status") == "ok" else None)
    return None


def constants(fits):
    f = fits["fits"]
    b, s, c = f["beverloo"], f["slope_vs_aperture"], f["critical_velocity"]
    ok = lambda n: n.get("status") == "ok"
    p = f["p_low"]
    return {
        "C": est(b["c"]) if ok(b) else None,
        "k": est(b["k"]) if ok(b) else None,
        "c_low": est(s["c"]) if ok(s) else None,
        "k_low": est(s["k_low"]) if ok(s) else None,
        "C_c": est(c["c_c"]) if ok(c) else None,
        # P at low v: the mean over groups, its error the groups' spread over sqrt(n).
        "P_low": (p["mean"], 0.5 * (p["max"] - p["min"]) / math.sqrt(p["groups"])) if ok(p) else None,
        "Qsat8": at_a8(fits, "q_sat"),
        "slope8": at_a8(fits, "slope"),
    }


rows = {}
for v in VARIANTS:
    # A variant run in shards (dt_small, on two lanes) has results.shard-I-of-N.jsonl instead.
    files = sorted(glob.glob(os.path.join(ROOT, v, "results.jsonl")) +
                   glob.glob(os.path.join(ROOT, v, "results.shard-*.jsonl")))
    if not files:
        continue
    n = sum(1 for f in files for l in open(f) if l.strip())
    # Paths relative to the repository's root, so that fits.json names its inputs the same on
    # every checkout.
    repo = os.path.join(ROOT, "..", "..")
    rel = [os.path.relpath(f, repo) for f in files]
    out = subprocess.run([BIN, "analyze", *rel], capture_output=True, text=True, cwd=repo)
    if out.returncode != 0:
        rows[v] = (n, None, out.stderr.strip().splitlines()[-1:])
        continue
    rows[v] = (n, constants(json.load(open(os.path.join(ROOT, v, "fits.json")))), None)

keys = ["C", "k", "c_low", "k_low", "C_c", "P_low", "Qsat8", "slope8"]
names = {"C": "C", "k": "k [d]", "c_low": "low-v slope c", "k_low": "k_low [d]", "C_c": "C_c", "P_low": "P at low v",
         "Qsat8": "Q_sat at A = 8 d [disks/√(d/g)]", "slope8": "Q/v at A = 8 d, low v [disks/d]"}
print("| variant | points | " + " | ".join(names[k] for k in keys) + " |")
print("| --- | --- | " + " | ".join("---" for _ in keys) + " |")
print("| paper | – | " + " | ".join(f"{PAPER[k]:.3g}" for k in keys) + " |")
BASE = "baseline_remeasured" if rows.get("baseline_remeasured", (0, None))[1] else "baseline"
base = rows.get(BASE, (0, None, None))[1]
for v, (n, c, err) in rows.items():
    if c is None:
        print(f"| {v} | {n}/{POINTS} | " + " | ".join("–" for _ in keys) + f" |  <!-- analyze: {err} -->")
        continue
    cells = []
    for k in keys:
        if c[k] is None:
            cells.append("–")
            continue
        val, e = c[k]
        if e is None:
            cells.append(f"{val:.3f}")
            continue
        cell = f"{val:.3f} ± {e:.3f}"
        if v != BASE and base and base.get(k):
            d = val - base[k][0]
            sig = math.hypot(e, base[k][1])
            cell += f" ({d:+.3f}, {abs(d) / sig:.1f} σ)" if sig > 0 else f" ({d:+.3f})"
        cells.append(cell)
    clogs = f" ({len(CLOGGED[v])} clogged)" if v in CLOGGED else ""
    print(f"| {v} | {n}/{POINTS}{clogs} | " + " | ".join(cells) + " |")

# How far each complete variant lands from the paper's four numbers: the sum of squared
# differences in units of our own errors (the paper gives none), and the largest relative miss.
print()
print("| variant | chi² to the paper's C, k, C_c, P (our errors) | largest relative miss |")
print("| --- | --- | --- |")
for v, (n, c, err) in rows.items():
    if c is None or n + len(CLOGGED.get(v, [])) < POINTS or any(c[k] is None or c[k][1] is None for k in TARGET):
        continue
    chi2 = sum(((c[k][0] - PAPER[k]) / c[k][1]) ** 2 for k in TARGET)
    worst = max(TARGET, key=lambda k: abs(c[k][0] / PAPER[k] - 1))
    print(f"| {v} | {chi2:.0f} | {worst} {100 * (c[worst][0] / PAPER[worst] - 1):+.0f} % |")

# Each complete variant's change from the baseline as a share of the gap to the paper (the
# paper minus the baseline): 100 % closes it, a negative share moves away; "–" where the change
# is within 1 σ (combined) of none.
print()
SHARE = ["C", "k", "C_c", "P_low", "Qsat8", "slope8"]
print("| variant | " + " | ".join(names[k].split(" [")[0] for k in SHARE) + " |")
print("| --- | " + " | ".join("---" for _ in SHARE) + " |")
print("| the gap (paper - " + BASE + ") | " + " | ".join(f"{PAPER[k] - base[k][0]:+.3f}" for k in SHARE) + " |")
for v, (n, c, err) in rows.items():
    if v == BASE or c is None or n + len(CLOGGED.get(v, [])) < POINTS:
        continue
    cells = []
    for k in SHARE:
        if c[k] is None or c[k][1] is None:
            cells.append("–")
            continue
        d = c[k][0] - base[k][0]
        if abs(d) <= math.hypot(c[k][1], base[k][1]):
            cells.append("–")
        else:
            cells.append(f"{100 * d / (PAPER[k] - base[k][0]):+.0f} %")
    print(f"| {v} | " + " | ".join(cells) + " |")
