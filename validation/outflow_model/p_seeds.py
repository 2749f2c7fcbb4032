"""P and Q of the seed-repeated transition points against the sweeps' seed 1 and the model.

Reads validation/outflow_model/p_seeds/*/results.jsonl (seeds 2-5), the sweeps' seed-1 points
(validation/paper/aperture/results.jsonl) and the model's values at those points
(validation/outflow_model/paper/comparison.json); prints a markdown table. Reduced units: v in
sqrt(d g), Q in disks per sqrt(d/g).
"""
import glob
import json
import statistics as st

rows = {}
for f in sorted(glob.glob("validation/outflow_model/p_seeds/*/results.jsonl")):
    for line in open(f):
        s = json.loads(line)["summary"]
        key = (s["aperture"], s["belt_friction"], s["belt_velocity"])
        rows.setdefault(key, []).append((s["seed"], s["flow_rate"], s["p_belt_velocity"]))
for line in open("validation/paper/aperture/results.jsonl"):
    s = json.loads(line)["summary"]
    key = (s["aperture"], s["belt_friction"], s["belt_velocity"])
    if key in rows:
        rows[key].append((s["seed"], s["flow_rate"], s["p_belt_velocity"]))
model = {
    (r["aperture"], r["friction"], r["v"]): r
    for r in json.load(open("validation/outflow_model/paper/comparison.json"))["rows"]
}
print("| A [d] | mu | v [sqrt(d g)] | P, seeds 1-5 | P mean (sd) | P model | model - mean | Q mean (sd) [disks/sqrt(d/g)] | Q model | error of Q [%] |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
for key in sorted(rows):
    a, mu, v = key
    runs = sorted(rows[key])
    p = [r[2] for r in runs]
    q = [r[1] for r in runs]
    m = model[key]
    print(
        f"| {a:g} | {mu:g} | {v:g} | {', '.join(f'{x:.3f}' for x in p)} | {st.mean(p):.3f} ({st.stdev(p):.3f}) "
        f"| {m['p_model']:.3f} | {m['p_model'] - st.mean(p):+.3f} | {st.mean(q):.3f} ({st.stdev(q):.3f}) "
        f"| {m['q_model']:.3f} | {100 * (m['q_model'] / st.mean(q) - 1):+.1f} |"
    )
