#!/usr/bin/env python3
"""Issue #12's test of --method=auto against Fig. 5's Monte Carlo.

Merges, per dataset, a cbpgo_monte_carlo --json of the fixed methods (and of
the auto being replaced, named `auto` there) with one of the new auto alone on
the same graphs (same --seed and --graphs, so the same noisy graphs), and
writes a Markdown table and a JSON of success rates. f* of a graph becomes the
lowest f any run reached on it (VB from the truth included), and every run's
success is recomputed against it: |f/f* - 1| < the runs' --success_tolerance.

  auto_monte_carlo_report.py --dir=RAW --datasets=MIT,intel,... \\
      --md=OUT.md --json=OUT.json --header="Machine ..."

RAW/<name>.json holds the fixed methods, RAW/<name>.auto2.json the new auto;
RAW/<name>.shardK.json and RAW/<name>.shardK.auto2.json (K = 1, 2, ...), if
present, are more graphs of the same dataset (another --seed), appended.
Without any .auto2.json, auto is the `auto` of RAW/<name>.json itself (one
run of every method on the same build) and there is no "auto (before)".
"""

import argparse
import json
import os

FIXED = ["vb", "vb-chord", "cb-mcb", "cb-mcb-chord", "cb-fcb"]
LABELS = {"vb": "VB", "vb-chord": "VB-Chord", "cb-mcb": "CB-MCB",
          "cb-mcb-chord": "CB-MCB-Chord", "cb-fcb": "CB-FCB"}


def merge(base, new):
    """Per level: a list of graphs {method: run} with f* recomputed; new =
    None: auto from base."""
    if new is None:
        new = base
        base = dict(base, methods=[m if m != "auto" else "auto (same run)"
                                   for m in base["methods"]])
    levels = []
    for lb, ln in zip(base["levels"], new["levels"]):
        assert lb["rotation_noise"] == ln["rotation_noise"]
        graphs = []
        for rb, rn in zip(lb["runs"], ln["runs"]):
            assert rb["seed"] == rn["seed"], (rb["seed"], rn["seed"])
            runs = {m: r for m, r in zip(base["methods"], rb["results"])}
            runs["auto (before)"] = runs.pop("auto", None)
            runs.pop("auto (same run)", None)
            runs["auto"] = rn["results"][new["methods"].index("auto")]
            f_star = min([rb["f_star"], rn["f_star"]] +
                         [r["f"] for r in runs.values() if r])
            graphs.append({"seed": rb["seed"], "f_star": f_star,
                           "runs": runs})
        levels.append({"rotation_noise": lb["rotation_noise"],
                       "graphs": graphs})
    return levels


def load_shards(directory, name, suffix):
    """<name><suffix>, then <name>.shardK<suffix> appended level by level."""
    merged = json.load(open(os.path.join(directory, f"{name}{suffix}")))
    for k in range(1, 64):
        path = os.path.join(directory, f"{name}.shard{k}{suffix}")
        if not os.path.exists(path):
            break
        shard = json.load(open(path))
        assert shard["methods"] == merged["methods"], path
        for lm, ls in zip(merged["levels"], shard["levels"]):
            lm["runs"] += ls["runs"]
    return merged


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--dir", required=True)
    p.add_argument("--datasets", required=True)
    p.add_argument("--md", required=True)
    p.add_argument("--json", required=True)
    p.add_argument("--header", default="")
    a = p.parse_args()
    out, rows, failures, above, missing = {}, [], [], [], []
    names = a.datasets.split(",")
    before = any(os.path.exists(os.path.join(a.dir, f"{n}.auto2.json"))
                 for n in names)
    for name in names:
        base_path = os.path.join(a.dir, f"{name}.json")
        new_path = os.path.join(a.dir, f"{name}.auto2.json")
        if not (os.path.exists(base_path) and
                (os.path.exists(new_path) or not before)):
            rows.append(f"| {name} | not run |" +
                        " |" * (len(FIXED) + 4 + before))
            missing.append(name)
            continue
        base = load_shards(a.dir, name, ".json")
        new = load_shards(a.dir, name, ".auto2.json") if before else None
        tol = base["success_tolerance"]
        methods = [m for m in FIXED if m in base["methods"]]
        result = {"graphs": 0, "levels": []}
        for level in merge(base, new):
            gs = level["graphs"]
            n = len(gs)

            def ok(run, g):
                return abs(run["f"] / g["f_star"] - 1.0) < tol

            rate = {m: sum(ok(g["runs"][m], g) for g in gs) / n
                    for m in methods + ["auto (before)", "auto"]
                    if all(g["runs"].get(m) for g in gs)}
            best = max(rate[m] for m in methods)
            best_names = [LABELS[m] for m in methods if rate[m] == best]
            two = sum("from chordal)" in g["runs"]["auto"].get("reason", "")
                      for g in gs)
            ran = {}
            for g in gs:
                r = g["runs"]["auto"]["ran"]
                ran[r] = ran.get(r, 0) + 1
            # "Ends above CB-MCB's f": a worse minimum than CB-MCB's, i.e.
            # f_auto / f_cbmcb - 1 >= the success tolerance.
            ratio = [g["runs"]["auto"]["f"] / g["runs"]["cb-mcb"]["f"]
                     for g in gs]
            n_above = sum(r - 1.0 >= tol for r in ratio)
            t_auto = sum(g["runs"]["auto"]["seconds"] for g in gs) / n
            t_mcb = sum(g["runs"]["cb-mcb"]["seconds"] for g in gs) / n
            cell = f"{name} {level['rotation_noise']:.2f}"
            if rate["auto"] < best:
                failures.append(f"{cell}: auto {rate['auto']:.2f} < "
                                f"{'/'.join(best_names)} {best:.2f}")
            if n_above:
                above.append(f"{cell}: {n_above} of {n} graphs")
            fixed_cells = " | ".join(
                (f"**{rate[m]:.2f}**" if rate[m] == best else
                 f"{rate[m]:.2f}") for m in methods)
            for m in FIXED:
                if m not in methods:
                    fixed_cells += " | —"
            rows.append(
                f"| {name} | {level['rotation_noise']:.2f} | {n} | "
                f"{fixed_cells} | " +
                (f"{rate.get('auto (before)', float('nan')):.2f} | "
                 if before else "") +
                f"{rate['auto']:.2f}"
                f"{'' if rate['auto'] >= best else ' ✗'} | {two}/{n} | "
                f"{max(ratio):.6f} |")
            result["levels"].append({
                "rotation_noise": level["rotation_noise"], "graphs": n,
                "success_rate": rate, "best_fixed": best,
                "best_fixed_methods": best_names, "two_starts": two,
                "auto_ran": ran, "max_f_auto_over_f_cbmcb": max(ratio),
                "graphs_auto_above_cbmcb": n_above,
                "mean_seconds_auto": t_auto, "mean_seconds_cbmcb": t_mcb})
        result["graphs"] = min(l["graphs"] for l in result["levels"])
        out[name] = result
    verdict = not failures and not above and not missing
    md = ["# `--method=auto` in Fig. 5's Monte Carlo (issue #12)", "",
          a.header, "",
          "Cells: success rate (|f/f*−1| < 0.01, f* = the lowest f reached on "
          "the graph by VB from the truth or any run below); the best fixed "
          "method(s) in bold. " +
          ("*auto (before)*: the rule before this change "
           "(CB-MCB from the measurements unless ν > 1.3 |V|); *auto*: the "
           "rule now" if before else "*auto*: `Method::kAuto`, in the same "
           "run as the fixed methods") +
          ", ✗ where below the best fixed method. *two starts*: "
          "graphs where auto also ran CB-MCB from the chordal relaxation. "
          "*max f_auto/f_CB-MCB*: the largest ratio over the level's graphs "
          "(≥ 1.01 = auto ended in a worse minimum than CB-MCB). Mean "
          "times are in the JSON only." + (
              " The runs of auto and of the fixed methods shared the cores "
              "with different other runs." if before else ""),
          "",
          "| dataset | rot [rad] | graphs | " +
          " | ".join(LABELS[m] for m in FIXED) +
          (" | auto (before)" if before else "") +
          " | auto | two starts | max f_auto/f_CB-MCB |",
          "|" + "---|" * (len(FIXED) + 6 + before)] + rows + [""]
    counts = sorted({r["graphs"] for r in out.values()})
    md.append("**On the graphs measured (" +
              "–".join(str(c) for c in (counts[0], counts[-1])) +
              " per level): auto ≥ the best fixed method at every level of "
              "every dataset and never above CB-MCB's f: " +
              ("yes.**" if verdict else "no.**"))
    md.append("")
    if missing:
        md.append("Not measured: " + ", ".join(missing) + ".")
    if failures:
        md.append("Cells where auto is below the best fixed method: " +
                  "; ".join(failures) + ".")
    if above:
        md.append("Cells where auto ended above CB-MCB's f: " +
                  "; ".join(above) + ".")
    open(a.md, "w").write("\n".join(md) + "\n")
    json.dump({"header": a.header, "datasets": out, "failures": failures,
               "above_cbmcb": above, "missing": missing,
               "holds_on_measured_graphs": verdict},
              open(a.json, "w"), indent=1)
    print("\n".join(md))


if __name__ == "__main__":
    main()
