"""The obstacle_clogging study against the bare outlet: every run, and every design's mean
avalanche size against the bare outlet's in combined errors.

A run in `run.mode = "avalanches"` stops after `clogging.avalanches` avalanches or at
`run.max_time`. When it stops at the time limit, the time since its last clog is time the outlet
spent clogged while the jet kept failing to open it (`stuck`): the avalanche sizes, which are
counted between clogs that were opened, do not see it, so it is listed apart.

usage: python3 validation/design/compare_clogging.py STUDY_DIR BARE_DIR
  STUDY_DIR: an `optimize --out` directory with its runs (runs/batch-*/results.jsonl and
             runs/batch-*/avalanches/point-K.csv);
  BARE_DIR:  seed*/summary.json and seed*/avalanches.csv of `run` on the bare outlet.
prints markdown tables: lengths in d, times in sqrt(d/g), sizes in disks.
"""
import csv
import glob
import json
import math
import os
import sys


def mean_over_runs(runs):
    """As the simulator's stats::mean_over_runs: the seeds' spread, never less than their own
    errors combined."""
    n = len(runs)
    mean = sum(r[0] for r in runs) / n
    own = math.sqrt(sum(r[1] ** 2 for r in runs)) / n
    if n == 1:
        return mean, own
    var = sum((r[0] - mean) ** 2 for r in runs) / (n - 1)
    return mean, max(math.sqrt(var / n), own)


def last_clog(avalanches_csv):
    with open(avalanches_csv) as f:
        rows = list(csv.DictReader(f))
    return max((float(r["t_clog"]) for r in rows), default=0.0)


def run_row(summary, avalanches_csv):
    a = summary["avalanches"]
    stuck = summary["discharge_time"] - last_clog(avalanches_csv) if summary["stop"] == "max_time" else 0.0
    return {
        "seed": summary["seed"],
        "exits": summary["exits"],
        "count": a["count"],
        "mean": a["mean_size"],
        "err": a["mean_size_err"],
        "clog_p": a["clog_probability"],
        "arch": a["mean_arch_disks"],
        "stop": summary["stop"],
        "stuck": stuck,
        "time": summary["discharge_time"],
        "cpu": summary["wall_seconds"],
    }


def study_runs(study):
    designs = {}
    for results in sorted(glob.glob(os.path.join(study, "runs", "batch-*", "results.jsonl"))):
        batch = os.path.dirname(results)
        for line in open(results):
            r = json.loads(line)
            p = r["point"]
            key = (p["barrier.obstacle_diameter"], p["barrier.obstacle_distance"])
            csv_path = os.path.join(batch, "avalanches", "point-%d.csv" % r["index"])
            designs.setdefault(key, []).append(run_row(r["summary"], csv_path))
    return designs


def bare_runs(bare):
    rows = []
    for s in sorted(glob.glob(os.path.join(bare, "seed*", "summary.json"))):
        rows.append(run_row(json.load(open(s)), os.path.join(os.path.dirname(s), "avalanches.csv")))
    return rows


def main():
    study, bare = sys.argv[1], sys.argv[2]
    designs = study_runs(study)
    ref = bare_runs(bare)
    ref_mean, ref_err = mean_over_runs([(r["mean"], r["err"]) for r in ref])
    print("| obstacle D [d] | distance L [d] | seed | crossings | avalanches | <s> [disks] | clog probability [per disk] | arch [disks] | stop | clogged at the end [sqrt(d/g)] | CPU [s] |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    rows = [("bare", "", r) for r in ref] + [(d, l, r) for (d, l), rs in sorted(designs.items()) for r in rs]
    num = lambda x, f: "-" if x is None else f % x
    for d, l, r in rows:
        print("| %s | %s | %d | %d | %d | %s ± %s | %s | %s | %s | %.0f of %.0f | %.0f |" % (
            d, l, r["seed"], r["exits"], r["count"], num(r["mean"], "%.1f"), num(r["err"], "%.1f"),
            num(r["clog_p"], "%.4f"), num(r["arch"], "%.1f"), r["stop"], r["stuck"], r["time"], r["cpu"]))
    print()
    print("bare outlet: <s> = %.2f ± %.2f disks over %d seeds" % (ref_mean, ref_err, len(ref)))
    print()
    print("| evaluation | obstacle D [d] | distance L [d] | <s> over the seeds [disks] | <s> / <s>_bare | (<s> - <s>_bare) / combined error |")
    print("| --- | --- | --- | --- | --- | --- |")
    for line in open(os.path.join(study, "evaluations.jsonl")):
        e = json.loads(line)
        p = e["parameters"]
        d, l = p["barrier.obstacle_diameter"], p["barrier.obstacle_distance"]
        if e["status"] != "ok":
            print("| %d | %s | %s | %s: %s | | |" % (e["index"], d, l, e["status"], e.get("reason", "").split(";")[0]))
            continue
        m, err = e["summary"]["avalanches.mean_size"], e["summary"]["avalanches.mean_size_err"]
        print("| %d | %s | %s | %.2f ± %.2f | %.2f | %+.1f |" % (
            e["index"], d, l, m, err, m / ref_mean, (m - ref_mean) / math.hypot(err, ref_err)))

main()
