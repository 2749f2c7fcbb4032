#!/usr/bin/env python3
"""Point-by-point comparison of two engines' sweep results on the same scenarios.

Usage: python3 validation/paper/compare_engines.py REFERENCE.jsonl[,MORE.jsonl...] OTHER.jsonl[,MORE.jsonl...]
Matches the points of OTHER to those of REFERENCE with the same N, A, mu, v and seed and prints
a Markdown table: Q of each (batch-means error), their difference over the combined error, and P.
Where a point has several seeds on both sides, a second table compares the means over seeds as
`beltsim-rapier analyze` forms them (run on each side into a temporary directory; BSR names the
binary, default target/release/beltsim-rapier), so the statistic is the project's one.
Units: v in sqrt(d g), Q in disks per sqrt(d/g).
"""
import json
import math
import os
import subprocess
import sys
import tempfile


def points(paths):
    out = {}
    for path in paths.split(","):
        for line in open(path):
            s = json.loads(line)["summary"]
            key = (s["disks"], s["aperture"], s["belt_friction"], s["belt_velocity"], s["seed"])
            out[key] = s
    return out


def seed_means(paths):
    """(N, A, mu, v) -> (mean Q, error, seeds) from `analyze`'s fits.json for these files."""
    binary = os.environ.get("BSR", "target/release/beltsim-rapier")
    with tempfile.TemporaryDirectory() as out:
        subprocess.run([binary, "analyze", *paths.split(","), "--out", out],
                       check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        fits = json.load(open(os.path.join(out, "fits.json")))
    means = {}
    for g in fits["groups"]:
        if len(g["disks"]) != 1:
            continue
        for p in g["points"]:
            key = (g["disks"][0], g["aperture"], g["friction"], p["v"])
            means[key] = (p["q"], p["q_err"], p["seeds"])
    return means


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
    seeds = {}
    for (n, area, mu, v, seed), *_ in rows:
        seeds.setdefault((n, area, mu, v), []).append(seed)
    multi = {k: v for k, v in seeds.items() if len(v) > 1}
    if multi:
        ma, mb = seed_means(ref_path), seed_means(other_path)
        print(f"\n| N | A [d] | mu | v [sqrt(d g)] | seeds | mean Q {e_a} | mean Q {e_b} | difference / combined error |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- |")
        for key, ss in sorted(multi.items()):
            (qa, ea, na), (qb, eb, nb) = ma[key], mb[key]
            if na != len(ss) or nb != len(ss):
                print(f"{key}: the files hold other seeds of this point than the matched ones", file=sys.stderr)
            z = (qb - qa) / math.hypot(ea, eb)
            n, area, mu, v = key
            print(f"| {n} | {area:g} | {mu:g} | {v:g} | {','.join(map(str, sorted(ss)))} | {qa:.3f} ± {ea:.3f} | {qb:.3f} ± {eb:.3f} | {z:+.2f} |")

if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
