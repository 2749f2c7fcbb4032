#!/usr/bin/env python3
"""Point-by-point comparison of two engines' sweep results on the same scenarios.

Usage: python3 validation/paper/compare_engines.py REFERENCE.jsonl[,MORE.jsonl...] OTHER.jsonl[,MORE.jsonl...]
Matches the points of OTHER to those of REFERENCE with the same N, A, mu, v and seed and prints
a Markdown table: Q of each (batch-means error), their difference over the combined error, and P.
Where a point has several seeds on both sides, a second table compares the means over seeds
(error: the seeds' spread over sqrt(n), never below the runs' own errors combined, as
`stats::mean_over_runs`). Units: v in sqrt(d g), Q in disks per sqrt(d/g).
"""
import json
import math
import sys


def points(paths):
    out = {}
    for path in paths.split(","):
        for line in open(path):
            s = json.loads(line)["summary"]
            key = (s["disks"], s["aperture"], s["belt_friction"], s["belt_velocity"], s["seed"])
            out[key] = s
    return out


def mean_over_runs(runs):
    n = len(runs)
    mean = sum(q for q, _ in runs) / n
    own = math.sqrt(sum(e * e for _, e in runs)) / n
    if n == 1:
        return mean, own
    var = sum((q - mean) ** 2 for q, _ in runs) / (n - 1)
    return mean, max(math.sqrt(var / n), own)


def main(ref_path, other_path):
    ref, other = points(ref_path), points(other_path)
    rows = []
    for key in sorted(other):
        if key not in ref:
            print(f"no reference point for N, A, mu, v, seed = {key}", file=sys.stderr)
            continue
        a, b = ref[key], other[key]
        err = math.hypot(a["flow_rate_err"], b["flow_rate_err"])
        z = (b["flow_rate"] - a["flow_rate"]) / err
        rows.append((key, a, b, z))
    e_a = rows[0][1]["engine"] if rows else "reference"
    e_b = rows[0][2]["engine"] if rows else "other"
    print(f"| N | A [d] | mu | v [sqrt(d g)] | seed | Q {e_a} | Q {e_b} | ({e_b} - {e_a}) / combined error | P {e_a} | P {e_b} | wall s {e_a} / {e_b} |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for (n, area, mu, v, seed), a, b, z in rows:
        print(
            f"| {n} | {area:g} | {mu:g} | {v:g} | {seed} | {a['flow_rate']:.3f} ± {a['flow_rate_err']:.3f} "
            f"| {b['flow_rate']:.3f} ± {b['flow_rate_err']:.3f} | {z:+.2f} "
            f"| {a['p_belt_velocity']:.3f} | {b['p_belt_velocity']:.3f} "
            f"| {a['wall_seconds']:.0f} / {b['wall_seconds']:.0f} |"
        )
    if rows:
        chi2 = sum(z * z for *_, z in rows)
        print(f"\n{len(rows)} points; sum of z^2 = {chi2:.2f} for {len(rows)} degrees of freedom")
    groups = {}
    for (n, area, mu, v, seed), a, b, _ in rows:
        groups.setdefault((n, area, mu, v), []).append((seed, a, b))
    multi = {k: g for k, g in groups.items() if len(g) > 1}
    if multi:
        print(f"\n| N | A [d] | mu | v [sqrt(d g)] | seeds | mean Q {e_a} | mean Q {e_b} | difference / combined error |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for (n, area, mu, v), g in sorted(multi.items()):
            qa = mean_over_runs([(a["flow_rate"], a["flow_rate_err"]) for _, a, _ in g])
            qb = mean_over_runs([(b["flow_rate"], b["flow_rate_err"]) for _, _, b in g])
            z = (qb[0] - qa[0]) / math.hypot(qa[1], qb[1])
            seeds = ",".join(str(seed) for seed, _, _ in g)
            print(f"| {n} | {area:g} | {mu:g} | {v:g} | {seeds} | {qa[0]:.3f} ± {qa[1]:.3f} | {qb[0]:.3f} ± {qb[1]:.3f} | {z:+.2f} |")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
