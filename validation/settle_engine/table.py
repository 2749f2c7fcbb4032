"""The table of run.sh: Q and P of the rapier engine from its own pack and from the reference
engine's pack, per seed and as means over seeds, and the difference of the means in units of
their combined standard error. Writes validation/settle_engine/table.md and prints it."""
import json
import os
import statistics as st

W = "validation/settle_engine/runs"
SEEDS = sorted({int(d.split("-s")[1].split("-")[0]) for d in os.listdir(W)
                if d.startswith("own-s") and os.path.exists(os.path.join(W, d, "summary.json"))})


def summary(d):
    with open(os.path.join(W, d, "summary.json")) as f:
        return json.load(f)


rows = ["| v [sqrt(d g)] | pack | seed | Q [disks/sqrt(d/g)] | P | settle_time [sqrt(d/g)] | psi_6 |",
        "| --- | --- | --- | --- | --- | --- | --- |"]
means = []
for v in (1, 6):
    per = {}
    for pack, tag in (("rapier's own", "own"), ("reference's", "from-ref")):
        qs, ps = [], []
        for s in SEEDS:
            r = summary(f"{tag}-s{s}-v{v}")
            qs.append(r["flow_rate"])
            ps.append(r["p_belt_velocity"])
            rows.append(f"| {v} | {pack} | {s} | {r['flow_rate']:.3f} ± {r['flow_rate_err']:.3f} | "
                        f"{r['p_belt_velocity']:.3f} | {r['settle_time']:.1f} | {r.get('psi_6', float('nan')):.3f} |")
        n = len(qs)
        per[tag] = (st.mean(qs), st.stdev(qs) / n ** 0.5, st.mean(ps), st.stdev(ps) / n ** 0.5)
    (qa, ea, pa, epa), (qb, eb, pb, epb) = per["own"], per["from-ref"]
    zq = (qb - qa) / (ea ** 2 + eb ** 2) ** 0.5
    zp = (pb - pa) / (epa ** 2 + epb ** 2) ** 0.5 if epa + epb > 0 else float("nan")
    means.append(f"| {v} | {qa:.3f} ± {ea:.3f} | {qb:.3f} ± {eb:.3f} | {zq:+.2f} | "
                 f"{pa:.3f} ± {epa:.3f} | {pb:.3f} ± {epb:.3f} | {zp:+.2f} |")
out = "\n".join(rows) + f"\n\nMeans over the {len(SEEDS)} seeds (± the standard error from their spread); z = difference / combined error:\n\n"
out += "| v | Q own pack | Q reference's pack | z(Q) | P own pack | P reference's pack | z(P) |\n| --- | --- | --- | --- | --- | --- | --- |\n"
out += "\n".join(means) + "\n"
with open("validation/settle_engine/table.md", "w") as f:
    f.write(out)
print(out)
