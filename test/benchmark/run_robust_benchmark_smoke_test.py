#!/usr/bin/python3
"""Smoke test of the robust benchmark (issue #11): runs
run_robust_benchmark.sh --no_venv on a 200-pose simulated 2D graph with 5
random and 5 grouped false loop closures (1 seed, 1 repetition; seconds; no
network, no datasets, no gtsam needed) and checks what it wrote:
  - robust.md has its sections, robust.json/robust.csv one row per graph,
    outlier set and method, every cbpgo run ok;
  - the corrupted graph keeps the original edges first and lists exactly the
    appended edges as false;
  - each f is the ORIGINAL graph's objective of the method's poses (not the
    corrupted graph's), and ratio = f / f*_clean >= 1 (f*_clean the optimum);
  - precision and recall are in [0, 1], and the conventions for empty sets;
  - without gtsam for /usr/bin/python3 the GNC peer is skipped with a note."""

import argparse
import json
import math
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "examples", "benchmark"))
import run_robust_benchmark as rb  # noqa: E402
from run_benchmarks_smoke_test import check, failures  # noqa: E402


def edge_lines(path):
    with open(path) as f:
        return [line.split() for line in f if line.startswith("EDGE")]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", required=True)
    p.add_argument("--out", required=True)
    a = p.parse_args()
    work = os.path.join(a.out, "work")

    # Pure helpers first: the metric conventions.
    check(rb.precision_recall([], []) == (1.0, 1.0), "empty sets: P=R=1")
    check(rb.precision_recall([], [3]) == (1.0, 0.0), "nothing rejected")
    check(rb.precision_recall([1, 2], [2, 3]) == (0.5, 0.5), "P/R of 1 of 2")
    check(rb.parse_set("group:10x10") == ("group", 100, 10), "group:10x10")
    check(not rb.feasible("group", 100, 10, 9), "tinyGrid3D: no room")
    check(rb.feasible("random", 1000, 1, 808), "MIT has room for 1000")

    start = time.monotonic()
    proc = subprocess.run(
        [os.path.join(REPO, "examples", "benchmark", "run_robust_benchmark.sh"),
         "--no_venv", f"--build={a.build}", f"--out={a.out}",
         f"--work={work}", "--graphs=sim2d_small",
         "--sets=random:5,group:1x5", "--seeds=0", "--repetitions=1",
         "--keep"], capture_output=True, text=True)
    print(proc.stdout[-3000:], proc.stderr[-3000:])
    print(f"run took {time.monotonic() - start:.1f} s")
    check(proc.returncode == 0, f"run_robust_benchmark.sh exited "
          f"{proc.returncode}")
    for name in ("robust.md", "robust.json", "robust.csv"):
        check(os.path.exists(os.path.join(a.out, name)), f"{name} missing")
    if failures:
        return 1
    with open(os.path.join(a.out, "robust.md")) as f:
        md = f.read()
    for section in ("Machine:", "commit", "## Success rate", "## Graphs",
                    "## Clean graphs", "## Per case", "### sim2d_small"):
        check(section in md, f"robust.md lacks '{section}'")
    with open(os.path.join(a.out, "robust.json")) as f:
        result = json.load(f)
    rows = result["rows"]
    gnc_ran = any(r["method"] == "gnc" for r in rows)
    if not gnc_ran:
        check("GTSAM GNC skipped" in md, "GNC neither ran nor was reported "
              "as skipped")
    methods = ["cb-mcb", "vb"] + (["gnc"] if gnc_ran else [])
    f_star = result["graphs"]["sim2d_small"]["f_star_clean"]
    check(math.isfinite(f_star) and f_star > 0, f"f*_clean = {f_star}")

    original = os.path.join(work, "sim2d_small.g2o")
    original_edges = edge_lines(original)
    objective = rb.RobustBench(argparse.Namespace(
        build=a.build, out=a.out, work=work, threads=0, data=a.out)).objective
    for mode, n, size, case in (("clean", 0, 1, "clean0"),
                                ("random", 5, 1, "random5"),
                                ("group", 5, 5, "group1x5")):
        case_dir = os.path.join(work, "cases", f"sim2d_small_{case}_s0")
        corrupted = (original if mode == "clean" else
                     os.path.join(case_dir, "corrupted.g2o"))
        if mode != "clean":
            edges = edge_lines(corrupted)
            false = rb.read_false_edges(corrupted + ".false.txt")
            check(edges[:len(original_edges)] == original_edges,
                  f"{case}: the original edges do not come first")
            check(false == list(range(len(original_edges), len(edges))) and
                  len(false) == n, f"{case}: false list {false} is not the "
                  f"{n} appended edges")
        for method in methods:
            sel = [r for r in rows if (r["mode"], r["outliers"], r["method"])
                   == (mode, n, method)]
            check(len(sel) == 1, f"{case} {method}: {len(sel)} rows")
            if not sel or sel[0]["status"] != "ok":
                check(False, f"{case} {method}: not ok")
                continue
            r = sel[0]
            check(r["false_edges"] == n, f"{case} {method}: false_edges")
            check(0 <= r["precision"] <= 1 and 0 <= r["recall"] <= 1,
                  f"{case} {method}: P={r['precision']} R={r['recall']}")
            check(r["ratio"] >= 1 - 1e-6 and
                  abs(r["ratio"] - r["f"] / f_star) < 1e-12,
                  f"{case} {method}: ratio {r['ratio']}")
            poses = os.path.join(case_dir, method, "poses_optimized.txt")
            f_original = objective(original, poses)
            check(abs(f_original / r["f"] - 1) < 1e-9,
                  f"{case} {method}: f={r['f']} is not the original graph's "
                  f"objective {f_original}")
            if mode != "clean":
                check(objective(corrupted, poses) > f_original,
                      f"{case} {method}: the corrupted graph scores no "
                      "higher than the original")
    print("OK" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
