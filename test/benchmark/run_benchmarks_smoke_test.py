#!/usr/bin/python3
"""Smoke test of the benchmark harness: runs run_benchmarks.sh --quick
(tinyGrid3D + MIT, 1 repetition, Monte Carlo 2, one small simulated graph, no
stock Ceres build; seconds, no network) and checks what it wrote:
  - every section of results.md is there and no run FAILED;
  - CB-MCB reaches the reference optimum f* of both datasets (REFERENCE.md),
    and no method reports an f below f* (which would mean the scoring is not
    the shared objective);
  - the VERTEX-line copy given to the stock examples carries exactly cbpgo's
    odometry poses: scored by cbpgo_objective it has VB's initial cost.
Exit 77 (ctest SKIP) when the datasets folder is missing."""

import argparse
import json
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "examples", "benchmark"))
import run_benchmarks  # noqa: E402

failures = []


def check(condition, message):
    if not condition:
        failures.append(message)
        print("FAIL:", message)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--build", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--data", default=os.environ.get("CBPGO_DATA_DIR") or
                   os.path.join(REPO, "..", "shared", "datasets"))
    a = p.parse_args()
    for name in ("tinyGrid3D.g2o", "MIT.g2o", "reference.json"):
        if not os.path.exists(os.path.join(a.data, name)):
            print(f"*** DATASET MISSING: {a.data}/{name} — set CBPGO_DATA_DIR;"
                  " this test did NOT run. ***")
            return 77
    proc = subprocess.run(
        [os.path.join(REPO, "examples", "benchmark", "run_benchmarks.sh"),
         "--quick", f"--build={a.build}", f"--out={a.out}", f"--data={a.data}"],
        capture_output=True, text=True)
    print(proc.stdout[-3000:], proc.stderr[-3000:])
    check(proc.returncode == 0, f"run_benchmarks.sh exited {proc.returncode}")
    md_path = os.path.join(a.out, "results.md")
    check(os.path.exists(md_path), "results.md missing")
    if failures:
        return 1
    with open(md_path) as f:
        md = f.read()
    for section in ("## Table II", "## End to end", "## Table III",
                    "## Scaling", "## Fig. 5", "## Fig. 7", "Machine:"):
        check(section in md, f"results.md lacks '{section}'")
    check("FAILED" not in md, "a run FAILED (see results.md)")

    with open(os.path.join(a.data, "reference.json")) as f:
        reference = json.load(f)["datasets"]
    with open(os.path.join(a.out, "raw", "end_to_end.json")) as f:
        e2e = json.load(f)
    for name in ("tinyGrid3D", "MIT"):
        f_star = reference[name + ".g2o"]["f_star"]
        runs = e2e.get(name, {})
        expected = len(run_benchmarks.METHODS) - 1  # all but the stock
        check(len(runs) == expected,
              f"{name}: {len(runs)} methods ran, expected {expected}")
        for method, method_runs in runs.items():
            check(len(method_runs) == 1, f"{name} {method}: no run")
            for r in method_runs:
                check(math.isfinite(r["f"]) and r["f"] >= f_star * (1 - 1e-6),
                      f"{name} {method}: f={r['f']} below f*={f_star}")
        mcb = runs.get("cb-mcb", [{"f": math.inf}])[0]["f"]
        check(abs(mcb / f_star - 1) < 1e-6,
              f"{name} CB-MCB f={mcb} != f*={f_star}")

    # The VERTEX copy for the stock examples (kitti_00 and manhattan need it).
    with tempfile.TemporaryDirectory() as tmp:
        no_vertices = os.path.join(tmp, "mit_edges.g2o")
        with open(os.path.join(a.data, "MIT.g2o")) as src, \
                open(no_vertices, "w") as dst:
            dst.writelines(l for l in src if not l.startswith("VERTEX"))
        args = argparse.Namespace(build=a.build, out=tmp, data=tmp, threads=0)
        bench = run_benchmarks.Bench(args)
        copy, note = bench.with_vertices("mit_edges")
        check(copy != no_vertices and "added" in note, "no VERTEX copy made")
        summary = os.path.join(tmp, "vb.json")
        subprocess.run([bench.cli(no_vertices), f"--input={no_vertices}",
                        "--method=vb", "--init=odometry",
                        "--max_num_iterations=1", f"--output_dir={tmp}",
                        f"--summary_json={summary}", "--progress=false"],
                       capture_output=True)  # exit 2: not converged
        with open(summary) as f:
            f0 = json.load(f)["initial_cost"]
        vertex_poses = os.path.join(tmp, "vertex_poses.txt")
        with open(copy) as src, open(vertex_poses, "w") as dst:
            dst.writelines(" ".join(l.split()[1:]) + "\n" for l in src
                           if l.startswith("VERTEX"))
        f_copy = bench.objective(no_vertices, vertex_poses)
        check(abs(f_copy / f0 - 1) < 1e-9,
              f"VERTEX copy scores {f_copy}, VB starts at {f0}")
    print("OK" if not failures else f"{len(failures)} failure(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
