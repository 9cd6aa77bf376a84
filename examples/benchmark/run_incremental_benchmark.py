#!/usr/bin/env python3
"""Incremental benchmark (issue #13): cbpgo_incremental against GTSAM's iSAM2
and against re-solving the batch CB-MCB after every loop closure, on the same
replay (vertices in id order, each edge with the later of its two vertices,
one update per arrival, the newest pose read after each).

Per graph (one run each):
  cbpgo        cbpgo_incremental --check_steps=N: total replay time, per-update
               latency (median, p99, max), final f / f*; at N evenly spaced
               updates (untimed) |f - f_batch| / f_batch against Solve() on
               the graph so far and the basis weight / exact MCB weight;
  iSAM2        gtsam_isam2_peer.py with --gtsam_python (skipped without);
  batch        cbpgo_incremental --baseline=batch, on --baseline_graphs;
  memory       (--memory=1) peak RSS of a replay without the checks (their
               batch solves would add to it) and of cbpgo_pose_graph_{2,3}d
               on the final graph, from the kernel's rusage of each process.

Writes OUT/incremental.md, OUT/incremental.json and (with matplotlib)
OUT/incremental_latency.png: latency of every update over the replay. The
tools' own JSON files go to BUILD/incremental_benchmark_raw.

    /work/main/build/robust_venv/bin/python \\
        examples/benchmark/run_incremental_benchmark.py \\
        --graphs=MIT,intel,kitti_00,manhattan --baseline_graphs=MIT \\
        --gtsam_python=/work/main/build/robust_venv/bin/python
"""

import datetime
import json
import os
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_benchmarks import (fmt, log, machine_header, parser, run,  # noqa
                            source_commit, table, write_atomically)

REPO = os.path.dirname(os.path.dirname(os.path.dirname(
    os.path.abspath(__file__))))


def load(path):
    with open(path) as f:
        return json.load(f)


def peak_rss_mb(cmd, timeout):
    """Runs cmd; its peak resident set size in MB (ru_maxrss of this one
    child, not the maximum over all children that RUSAGE_CHILDREN gives)."""
    # stderr to a file: an undrained pipe would stall a talkative child.
    stderr_file = tempfile.TemporaryFile()
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL,
                            stderr=stderr_file)
    deadline = time.monotonic() + timeout
    while True:
        pid, status, usage = os.wait4(proc.pid, os.WNOHANG)
        if pid != 0:
            break
        if time.monotonic() > deadline:
            proc.kill()
            os.wait4(proc.pid, 0)
            raise subprocess.TimeoutExpired(cmd, timeout)
        time.sleep(0.05)
    proc.returncode = os.waitstatus_to_exitcode(status)
    stderr_file.seek(0)
    stderr = stderr_file.read().decode(errors="replace")
    stderr_file.close()
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}:\n"
                           f"{stderr[-2000:]}")
    return usage.ru_maxrss / 1024.0  # KB on Linux


def main():
    p = parser(__doc__, REPO)
    p.add_argument("--graphs", default="MIT,intel,kitti_00,manhattan")
    p.add_argument("--baseline_graphs", default="MIT")
    p.add_argument("--gtsam_python", default="")
    p.add_argument("--check_steps", type=int, default=20)
    p.add_argument("--timeout", type=int, default=3600)
    p.add_argument("--memory", type=int, default=1)
    p.add_argument("--out", default=os.path.join(
        REPO, "examples", "benchmark", "results"))
    args = p.parse_args()
    raw = os.path.join(args.build, "incremental_benchmark_raw")  # not committed
    os.makedirs(raw, exist_ok=True)
    os.makedirs(args.out, exist_ok=True)
    tool = os.path.join(args.build, "examples", "incremental",
                        "cbpgo_incremental")
    peer = os.path.join(REPO, "examples", "benchmark", "gtsam_isam2_peer.py")
    reference = load(os.path.join(args.data, "reference.json"))["datasets"]

    load_before = os.getloadavg()
    results = {}
    for graph in args.graphs.split(","):
        path = os.path.join(args.data, graph + ".g2o")
        f_star = reference[graph + ".g2o"]["f_star"]
        entry = {"f_star": f_star}
        out = os.path.join(raw, graph + ".json")
        log(f"{graph}: cbpgo_incremental")
        run([tool, "--input=" + path, "--progress=false",
             f"--check_steps={args.check_steps}", "--output_dir=" + raw,
             "--summary_json=" + out], timeout=args.timeout)
        entry["cbpgo"] = load(out)
        if args.memory:
            log(f"{graph}: peak memory, replay and batch solve")
            batch_tool = os.path.join(
                args.build, "examples", "pose_graph",
                f"cbpgo_pose_graph_{entry['cbpgo']['dimension']}d")
            entry["peak_rss_mb"] = {
                "cbpgo": peak_rss_mb(
                    [tool, "--input=" + path, "--progress=false",
                     "--output_dir=" + raw], args.timeout),
                "batch": peak_rss_mb(
                    [batch_tool, "--input=" + path, "--output_dir=" + raw],
                    args.timeout)}
        if graph in args.baseline_graphs.split(","):
            out = os.path.join(raw, graph + "_batch.json")
            log(f"{graph}: batch CB-MCB per loop closure")
            run([tool, "--input=" + path, "--progress=false",
                 "--baseline=batch", "--output_dir=" + raw,
                 "--summary_json=" + out], timeout=args.timeout)
            entry["batch"] = load(out)
        if args.gtsam_python:
            out = os.path.join(raw, graph + "_isam2.json")
            log(f"{graph}: GTSAM iSAM2")
            try:
                run([args.gtsam_python, peer, "--input=" + path,
                     "--json=" + out], timeout=args.timeout)
                entry["isam2"] = load(out)
            except (RuntimeError, subprocess.TimeoutExpired) as error:
                entry["isam2"] = {"error": str(error)[:300]}
        results[graph] = entry

    rows = []
    for graph, e in results.items():
        c = e["cbpgo"]
        checks = c["checks"]
        # Relative, with cbpgo_incremental's absolute floor (f ~ 1e-30
        # before the first cycle).
        cost_gap = max((abs(k["cost"] - k["batch_cost"]) /
                        (k["batch_cost"] + 1e-12) for k in checks),
                       default=None)
        weight_ratio = max((k["basis_weight"] / k["mcb_weight"]
                            for k in checks if k["mcb_weight"] > 0),
                           default=None)
        i = e.get("isam2", {})
        if "total_seconds" in i:
            isam = [fmt(i["total_seconds"]),
                    fmt(i["latency_seconds"]["median"]),
                    fmt(i["latency_seconds"]["p99"]),
                    f"{i['final_cost'] / e['f_star']:.6f}"]
        elif "failed_at_step" in i:
            isam = [f"failed at update {i['failed_at_step']}", "–", "–", "–"]
        else:
            isam = ["–"] * 4
        if "total_seconds" in i:
            isam.append(f"{c['total_seconds'] / i['total_seconds']:.2f}")
        else:
            isam.append("–")
        b = e.get("batch")
        batch = ([fmt(b["total_seconds"]),
                  f"{b['total_seconds'] / c['total_seconds']:.1f}x"]
                 if b else ["–", "–"])
        m = e.get("peak_rss_mb")
        memory = ([f"{m['cbpgo']:.1f} / {m['batch']:.1f} "
                   f"({m['cbpgo'] / m['batch']:.2f}x)"] if m else ["–"])
        rows.append([graph, c["num_vertices"], c["num_edges"],
                     c["loop_closures"], fmt(c["total_seconds"]),
                     fmt(c["latency_seconds"]["median"]),
                     fmt(c["latency_seconds"]["p99"]),
                     fmt(c["latency_seconds"]["max"]),
                     f"{c['final_cost'] / e['f_star']:.6f}",
                     fmt(cost_gap), f"{weight_ratio:.4f}"
                     if weight_ratio else "–"] + isam + batch + memory)
    header = ["graph", "V", "E", "loop closures", "cbpgo total s",
              "median s", "p99 s", "max s", "f/f*",
              f"max prefix gap ({args.check_steps} checks)",
              "max basis/MCB weight", "iSAM2 total s", "iSAM2 median s",
              "iSAM2 p99 s", "iSAM2 f/f*", "cbpgo / iSAM2 time",
              "batch per closure s",
              "batch / cbpgo", "peak RSS MB cbpgo / batch solve"]
    commit = source_commit()
    md = (f"# Incremental replay benchmark\n\n"
          f"{datetime.date.today()}, commit {commit}, "
          f"`{' '.join(sys.argv[1:])}`. One run per cell; wall times; "
          f"cbpgo_incremental on one thread (its default; the threads "
          f"below are its), iSAM2 from GTSAM's Python wheel; per graph "
          f"cbpgo, the batch per closure, then iSAM2, back to back. "
          f"1-minute load average "
          f"{load_before[0]:.2f} before the run, {os.getloadavg()[0]:.2f} "
          f"after.\n\n{machine_header(1)}\n\n" + table(header, rows))
    write_atomically(os.path.join(args.out, "incremental.md"), md)
    # Without the per-update latencies (they are in raw/ and the figure).
    summary = {g: {k: ({f: v for f, v in r.items() if f != "step_latencies"}
                       if isinstance(r, dict) else r)
                   for k, r in e.items()} for g, e in results.items()}
    write_atomically(os.path.join(args.out, "incremental.json"),
                     json.dumps({"commit": commit, "results": summary},
                                indent=1))
    print(md)

    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        log("no matplotlib: no figure")
        return
    fig, axes = plt.subplots(len(results), 1, figsize=(8, 2.6 * len(results)),
                             squeeze=False)
    for ax, (graph, e) in zip(axes[:, 0], results.items()):
        ax.semilogy(e["cbpgo"]["step_latencies"], ".", ms=2,
                    label="cbpgo incremental", color="tab:red")
        if "step_latencies" in e.get("isam2", {}):
            ax.semilogy(e["isam2"]["step_latencies"], ".", ms=2,
                        label="GTSAM iSAM2", color="tab:blue", alpha=0.6)
        if "batch" in e:
            ax.semilogy(e["batch"]["step_latencies"], ".", ms=2,
                        label="batch CB-MCB per closure", color="tab:gray",
                        alpha=0.6)
        ax.set_title(graph)
        ax.set_ylabel("update latency (s)")
        ax.legend(loc="upper left", fontsize=7, markerscale=4)
    axes[-1, 0].set_xlabel("update (arrival of a vertex and its edges)")
    fig.tight_layout()
    fig.savefig(os.path.join(args.out, "incremental_latency.png"), dpi=110)


if __name__ == "__main__":
    main()
