#!/usr/bin/python3
"""Whole-process wall time of several commands on one file, interleaved.

On a 2-core machine the 3-run medians of run_benchmarks.py swing by +-15% on
graphs solved in a few milliseconds; running the commands in turn, many
times, exposes them to the same noise. Prints each command's median wall time
and its ratio to the first command's (issue #12, docs/performance.md):

  interleaved_wall.py --input=DATA/tinyGrid3D.g2o --runs=150 \\
      build/stock_ceres/bin/pose_graph_3d \\
      build/examples/pose_graph/cbpgo_pose_graph_3d \\
      "build/examples/pose_graph/cbpgo_pose_graph_3d --method=cb-mcb"

Each command gets --input=FILE appended and runs in a temporary directory
(the tools write their pose files into the working directory).
"""
import argparse
import os
import shlex
import statistics
import subprocess
import tempfile
import time


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--input", required=True)
    p.add_argument("--runs", type=int, default=100)
    p.add_argument("commands", nargs="+")
    args = p.parse_args()
    # Paths made absolute: the commands run in another directory.
    commands = []
    for c in args.commands:
        words = shlex.split(c)
        if os.sep in words[0]:
            words[0] = os.path.abspath(words[0])
        commands.append(words + ["--input=" + os.path.abspath(args.input)])
    times = [[] for _ in commands]
    with tempfile.TemporaryDirectory() as work:
        for _ in range(args.runs):
            for command, samples in zip(commands, times):
                start = time.perf_counter()
                done = subprocess.run(command, cwd=work,
                                      stdout=subprocess.DEVNULL,
                                      stderr=subprocess.DEVNULL)
                samples.append(time.perf_counter() - start)
                if done.returncode != 0:
                    raise SystemExit(f"{shlex.join(command)}: exit "
                                     f"{done.returncode}")
    base = statistics.median(times[0])
    print(f"median wall of {args.runs} interleaved runs, ratio to the first")
    for command, samples in zip(args.commands, times):
        median = statistics.median(samples)
        print(f"{median * 1e3:9.3f} ms  {median / base:6.3f}  {command}")


if __name__ == "__main__":
    main()
