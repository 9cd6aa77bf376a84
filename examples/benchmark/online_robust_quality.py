#!/usr/bin/env python3
"""The online map of `cbpgo_incremental --robust` between its revisions
(issue #13 with #11): how good is the estimate a robot would read *during*
the replay of a graph with added false loop closures, not only at its end?

For each corrupted graph (cbpgo_simulate --corrupt) and its original, at
--checks evenly spaced vertices n: the corrupted file's prefix (vertices < n,
edges between them) is replayed with --robust and --robust_revise_at_end=false.
The replay is deterministic and arrives in vertex order, so its last estimate
is the one the full replay had after its update at vertex n - 1, revisions
(every --robust_revise_every gate decisions) included. That estimate is judged
on the original graph's prefix: f (cbpgo_objective) over the prefix's
outlier-free optimum f* (batch CB-MCB). A checkpoint succeeds when
f <= 1.01 f* + 1e-9, the robust benchmark's criterion (the term 1e-9 for a
prefix without a loop closure yet, where f* is 0 to roundoff).

    python3 examples/benchmark/online_robust_quality.py --build=build \\
        --original=MIT.g2o --corrupted=MIT_random_100.g2o [--checks=10]

With --method=batch the same prefixes are solved by the batch robust
pipeline instead (cbpgo_pose_graph_{2,3}d --robust --method=cb-mcb): what the
revisions decide, and a check of the batch pipeline on graphs other than the
whole files.

Prints one line per checkpoint and a summary line (JSON with --json=FILE).
"""

import argparse
import json
import os
import shlex
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_benchmarks import dimension, run  # noqa: E402
from run_robust_benchmark import vertex_ids  # noqa: E402


def prefix(path, n, out):
    """Writes the lines of `path` whose vertices are all < n."""
    with open(path) as src, open(out, "w") as dst:
        for number, line in enumerate(src, 1):
            tokens = line.split()
            if not tokens:
                continue
            tag = tokens[0]
            if tag == "FIX" or "PRIOR" in tag:
                sys.exit(f"ERROR: {path}:{number}: {tag}: robust mode takes "
                         "no fixed poses or priors")
            if tag.startswith("VERTEX"):
                ids = [int(tokens[1])]
            elif tag.startswith("EDGE"):
                ids = [int(t) for t in tokens[1:3]]
            else:
                ids = []
            if all(i < n for i in ids):
                dst.write(line)


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--build", required=True)
    p.add_argument("--original", required=True)
    p.add_argument("--corrupted", required=True)
    p.add_argument("--checks", type=int, default=10)
    p.add_argument("--json", default="")
    p.add_argument("--method", default="incremental",
                   choices=["incremental", "batch"],
                   help="incremental: the replay's estimate at vertex n "
                   "(cbpgo_incremental --robust); batch: the batch robust "
                   "solve of the prefix (cbpgo_pose_graph_{2,3}d --robust)")
    p.add_argument("--flags", default="",
                   help="more flags for the tool, e.g. "
                   "--robust_revise_every=20")
    args = p.parse_args()
    examples = os.path.join(args.build, "examples")
    d = dimension(args.original)
    solve = os.path.join(examples, "pose_graph", f"cbpgo_pose_graph_{d}d")
    replay = os.path.join(examples, "incremental", "cbpgo_incremental")
    objective = os.path.join(examples, "objective", "cbpgo_objective")
    ids = vertex_ids(args.original)
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        # At least two vertices (an edge) per prefix; a small graph has
        # fewer distinct checkpoints than --checks.
        ends = sorted({ids[max(2, c * len(ids) // args.checks) - 1] + 1
                       for c in range(1, args.checks + 1)})
        for n in ends:
            clean = os.path.join(tmp, "clean.g2o")
            corrupted = os.path.join(tmp, "corrupted.g2o")
            prefix(args.original, n, clean)
            prefix(args.corrupted, n, corrupted)
            star_dir = os.path.join(tmp, "star")
            online_dir = os.path.join(tmp, "online")
            run([solve, f"--input={clean}", "--method=cb-mcb",
                 "--progress=false", f"--output_dir={star_dir}",
                 f"--summary_json={star_dir}/s.json"])
            with open(f"{star_dir}/s.json") as f:
                f_star = json.load(f)["final_cost"]
            robust = ([replay, "--robust_revise_at_end=false"]
                      if args.method == "incremental"
                      else [solve, "--method=cb-mcb"])
            run(robust + [f"--input={corrupted}", "--robust",
                          "--progress=false", *shlex.split(args.flags),
                          f"--output_dir={online_dir}",
                          f"--summary_json={online_dir}/s.json"])
            with open(f"{online_dir}/s.json") as f:
                summary = json.load(f)
            f_online = float(run([objective, f"--input={clean}",
                                  f"--poses={online_dir}/poses_optimized.txt"]
                                 )[1].split()[-1])
            ratio = f_online / f_star if f_star > 1e-9 else float("nan")
            ok = f_online <= 1.01 * f_star + 1e-9
            rows.append({"vertices": n, "f_star": f_star, "f": f_online,
                         "ratio": ratio, "success": ok,
                         "seconds": summary.get(
                             "total_seconds", summary.get("seconds", {}).get(
                                 "total")),
                         # incremental: revisions that changed the gate's set
                         "revisions": summary.get("revisions"),
                         "rejected": len(summary.get(
                             "rejected_constraints",
                             summary.get("rejected_edges", [])))})
            print(f"vertices < {n:6d}: f {f_online:.6g}, f* {f_star:.6g}, "
                  f"ratio {ratio:.6f}, kept out {rows[-1]['rejected']}, "
                  f"revisions that changed it {rows[-1]['revisions']}, "
                  f"{rows[-1]['seconds']:.3g} s"
                  f"{'' if ok else '  FAIL'}", flush=True)
    ok = sum(r["success"] for r in rows)
    ratios = [r["ratio"] for r in rows if r["ratio"] == r["ratio"]]
    worst = max(ratios) if ratios else float("nan")
    print(f"{os.path.basename(args.corrupted)}: {ok}/{len(rows)} checkpoints "
          f"within 1.01 f*, worst f/f* {worst:.4g}, whole file "
          f"{rows[-1]['seconds']:.3g} s ({args.method})")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"original": args.original,
                       "corrupted": args.corrupted, "method": args.method,
                       "flags": args.flags, "checkpoints": rows,
                       "successes": ok, "worst": worst}, f, indent=1)


if __name__ == "__main__":
    main()
