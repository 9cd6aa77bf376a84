#!/usr/bin/env python3
"""Robust-SLAM benchmark (issue #11): the protocol of Suenderhauf & Protzel's
switchable-constraints benchmark. False loop closures are ADDED to a graph
(cbpgo_simulate --corrupt: random, local or in groups), the robust solvers run
on the corrupted graph, and each result is judged on the ORIGINAL graph:

  ratio      f(result on the original graph, cbpgo_objective) / f*_clean,
             f*_clean = the plain CB-MCB optimum of the original graph;
  precision  |rejected ∩ false| / |rejected|  (1 when nothing is rejected);
  recall     |rejected ∩ false| / |false|     (1 when nothing is false);
  time       wall time of the whole process (median of --repetitions for
             cbpgo; one run for GTSAM);
  success    ratio <= 1.01.

Methods side by side: robust CB-MCB, robust VB (cbpgo_pose_graph_2d|3d with
--robust_flags) and GTSAM's GNC (gtsam_gnc_peer.py; skipped with a note when
gtsam is not importable by this Python). Plus every graph without false edges,
solved robustly: how many true edges each method rejects, and f/f*.

Writes OUT/robust.md, OUT/robust.json, OUT/robust.csv and (with matplotlib)
OUT/robust_success.png. Run through run_robust_benchmark.sh, which makes the
venv with gtsam; see README.md, "Robust benchmark"."""

import csv
import datetime
import json
import os
import shlex
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from run_benchmarks import (Bench, fmt, log, median, parser, run,  # noqa
                            source_commit, table, write_atomically)

# The cbpgo flags that make a solve robust: the whole pipeline of
# cbpgo/robust/robust_solver.h.
ROBUST_FLAGS = ["--robust"]

# Every dataset of REFERENCE.md (2D: MIT, intel, kitti_00, manhattan,
# city10000; 3D: tinyGrid3D, smallGrid3D, sphere2500, torus3D) and the two
# simulated graphs, smallest first, so that a stopped run has the most cases.
DEFAULT_GRAPHS = ["tinyGrid3D", "smallGrid3D", "MIT", "sim2d", "sim3d",
                  "intel", "sphere2500", "kitti_00", "manhattan", "torus3D",
                  "city10000"]
# Simulated graphs: name -> cbpgo_simulate flags.
SIMULATED = {
    "sim2d": ["--dimension=2", "--poses=2000", "--cycle_ratio=0.1",
              "--seed=11"],
    "sim3d": ["--dimension=3", "--poses=2000", "--cycle_ratio=0.1",
              "--seed=11"],
    "sim2d_small": ["--dimension=2", "--poses=200", "--cycle_ratio=0.1",
                    "--seed=11"],
}
# Outlier sets: (mode, number of false edges, group size).
DEFAULT_SETS = ["random:10", "random:100", "random:1000", "local:100",
                "local:1000", "group:10x10", "group:100x10"]
FULL_SETS = ["random:10", "random:30", "random:100", "random:300",
             "random:1000", "local:10", "local:100", "local:1000",
             "group:1x10", "group:10x10", "group:30x10", "group:100x10"]
QUICK_SETS = ["random:10", "random:100", "local:100", "group:10x10"]

# "incremental": cbpgo_incremental --robust, the online gate (issue #13),
# replaying the corrupted file in vertex order; not in the default --methods.
METHODS = ["cb-mcb", "vb", "incremental", "gnc"]
DEFAULT_METHODS = ["cb-mcb", "vb", "gnc"]
LABELS = {"cb-mcb": "robust CB-MCB", "vb": "robust VB",
          "incremental": "online gate (replay)", "gnc": "GTSAM GNC"}
COLORS = {"cb-mcb": "tab:red", "vb": "tab:blue", "incremental": "tab:green",
          "gnc": "black"}
# Overlapping lines stay visible: big hollow, medium, small filled markers.
MARKERS = {"cb-mcb": ("o", 9), "vb": ("s", 6), "incremental": ("D", 5),
           "gnc": ("^", 4)}
SUCCESS_RATIO = 1.01
# Issue #11's time points: robust CB-MCB within TIME_FACTOR x the plain
# CB-MCB solve of the clean graph + TIME_SLACK s, and GNC_FACTOR x faster
# than GNC; the plain solve is a median of at least PLAIN_REPETITIONS runs.
TIME_FACTOR = 3.0
TIME_SLACK = 0.5
GNC_FACTOR = 10.0
PLAIN_REPETITIONS = 3


def parse_set(spec):
    """'random:100' -> ('random', 100, 1); 'group:10x10' -> ('group', 100,
    10): 10 groups of 10 false edges."""
    mode, _, count = spec.partition(":")
    if mode not in ("random", "local", "group") or not count:
        raise ValueError(f"bad outlier set '{spec}' (random:N, local:N, "
                         "group:GROUPSxSIZE)")
    if mode == "group":
        groups, _, size = count.partition("x")
        return mode, int(groups) * int(size or 10), int(size or 10)
    return mode, int(count), 1


def set_name(mode, n, group_size):
    return f"group {n // group_size}×{group_size}" if mode == "group" else \
        f"{mode} {n}"


def feasible(mode, n, group_size, vertices):
    """Whether the graph has room for n false edges: at least 4n candidate
    pairs (v1 < v2, v2 != v1 + 1; local: v2 - v1 <= 20), for groups 4 per
    group and room for a group at both ends."""
    if mode == "local":
        pairs = sum(max(0, min(20, vertices - 1 - v) - 1)
                    for v in range(vertices))
        return pairs >= 4 * n
    if mode == "group":
        if vertices < 3 * group_size:
            return False
        n = n // group_size
    return vertices * (vertices - 1) // 2 - (vertices - 1) >= 4 * n


def precision_recall(rejected, false):
    rejected, false = set(rejected), set(false)
    hit = len(rejected & false)
    precision = hit / len(rejected) if rejected else 1.0
    recall = hit / len(false) if false else 1.0
    return precision, recall


def ratio_text(ratio):
    return f"{ratio:.4f}" if ratio < 10 else fmt(ratio, 4)


def read_false_edges(path):
    with open(path) as f:
        return [int(line.split()[0]) for line in f
                if line.strip() and not line.startswith("#")]


def vertex_ids(g2o):
    """The sorted ids of a g2o file's vertices: VERTEX lines and edge ends
    (several files have no VERTEX lines)."""
    ids = set()
    with open(g2o) as f:
        for line in f:
            t = line.split()
            if t and t[0].startswith("VERTEX"):
                ids.add(int(t[1]))
            elif t and t[0].startswith("EDGE"):
                ids.update((int(t[1]), int(t[2])))
    return sorted(ids)


def gtsam_available(python):
    return subprocess.run([python, "-c", "import gtsam"],
                          capture_output=True).returncode == 0


class RobustBench(Bench):
    """Reuses Bench's tool lookup, machine header, objective scoring,
    dimension detection and figure saving; working files go to --work."""

    def __init__(self, args):
        super().__init__(args, raw=args.work)
        self.work = self.raw
        self.graphs = {}  # name -> info (path, dimension, f*_clean, ...)
        self.rows = []    # one per (graph, outlier set, seed, method)

    # ---- graphs ------------------------------------------------------------
    def prepare_graph(self, name):
        if name in SIMULATED:
            path = os.path.join(self.work, name + ".g2o")
            run([self.tool("simulate", "cbpgo_simulate"), *SIMULATED[name],
                 f"--output={path}"])
        else:
            path = self.dataset(name)
        info = {"path": path, "dimension": self.dimension(path),
                "vertices": len(vertex_ids(path))}
        with open(path) as f:
            info["edges"] = sum(1 for line in f if line.startswith("EDGE"))
        work = os.path.join(self.work, "clean", name)
        os.makedirs(work, exist_ok=True)
        # The time bound's denominator for every case of the graph: a median
        # of at least PLAIN_REPETITIONS runs, not one.
        walls = []
        for _ in range(max(PLAIN_REPETITIONS, self.args.repetitions)):
            wall, _ = run([self.cli(path), f"--input={path}",
                           "--method=cb-mcb", f"--threads={self.args.threads}",
                           f"--output_dir={work}", "--progress=false"],
                          ok_codes=(0, 2), timeout=self.args.timeout)
            walls.append(wall)
        wall = median(walls)
        info["f_star_clean"] = self.objective(
            path, os.path.join(work, "poses_optimized.txt"))
        info["f_star_seconds"] = wall
        info["f_star_walls"] = walls
        shutil.rmtree(work, ignore_errors=True)
        info["f_star_reference"] = self.reference.get(
            name + ".g2o", {}).get("f_star")
        self.graphs[name] = info
        log(f"{name}: {info['vertices']} vertices, {info['edges']} edges, "
            f"f*_clean = {info['f_star_clean']:.10g} ({wall:.2f} s)")
        return info

    def corrupt(self, info, mode, n, group_size, seed, out):
        cmd = (shlex.split(self.args.corrupt_cmd) if self.args.corrupt_cmd
               else [self.tool("simulate", "cbpgo_simulate")])
        run(cmd + [f"--corrupt={info['path']}", f"--output={out}",
                   f"--outliers={n}", f"--outlier_mode={mode}",
                   f"--group_size={group_size}", f"--seed={seed}"] +
            ([f"--information_scale={self.args.information_scale:g}"]
             if self.args.information_scale != 1 else []))
        false = read_false_edges(out + ".false.txt")
        if len(false) != n:
            raise RuntimeError(f"{out}: {len(false)} false edges, asked {n}")
        return false

    # ---- one method on one graph --------------------------------------------
    def gnc_timeout(self, cb_seconds):
        """GNC's timeout in a case where robust CB-MCB took cb_seconds: at
        least --gnc_timeout, and far enough beyond GNC_FACTOR x cb_seconds
        (--gnc_timeout_factor) that a timeout settles the time point."""
        if cb_seconds is None:
            return self.args.gnc_timeout
        return max(self.args.gnc_timeout,
                   self.args.gnc_timeout_factor * cb_seconds)

    def solve(self, method, g2o, original, work, gnc_timeout=None):
        """Returns a row fragment: status, f on the original graph, rejected
        edges, wall times."""
        os.makedirs(work, exist_ok=True)
        summary = os.path.join(work, "summary.json")
        poses = os.path.join(work, "poses_optimized.txt")
        if method == "gnc":
            cmd = [self.args.gnc_python,
                   os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                "gtsam_gnc_peer.py"),
                   f"--input={g2o}", f"--poses={poses}", f"--json={summary}"]
            repetitions = 1
            timeout = (self.args.gnc_timeout if gnc_timeout is None
                       else gnc_timeout)
        elif method == "incremental":
            cmd = [self.tool("incremental", "cbpgo_incremental"),
                   f"--input={g2o}", "--robust", f"--output_dir={work}",
                   f"--summary_json={summary}", "--progress=false"]
            repetitions, timeout = self.args.repetitions, self.args.timeout
        else:
            cmd = [self.cli(g2o), f"--input={g2o}", *self.args.robust_flags,
                   f"--method={method}", f"--threads={self.args.threads}",
                   f"--output_dir={work}", f"--summary_json={summary}",
                   "--progress=false"]
            repetitions, timeout = self.args.repetitions, self.args.timeout
        walls = []
        for _ in range(repetitions):
            try:
                wall, _ = run(cmd, timeout=timeout, ok_codes=(0, 2))
            except subprocess.TimeoutExpired:
                return {"status": "timeout", "walls": [timeout]}
            except RuntimeError as e:
                log(f"    {method} FAILED: {str(e)[-300:]}")
                return {"status": "failed", "walls": walls}
            walls.append(wall)
        with open(summary) as f:
            s = json.load(f)
        seconds = s.get("seconds", {})
        return {"status": "ok", "walls": walls,
                "f": self.objective(original, poses),
                "rejected": sorted(s.get("rejected_edges",
                                         s.get("rejected_constraints", []))),
                "converged": s.get("converged", True),
                "gtsam_version": s.get("gtsam_version"),
                "solver_seconds": seconds.get("total",
                                              s.get("total_seconds"))}

    def methods(self):
        return [m for m in self.args.methods
                if m != "gnc" or self.args.gnc_python]

    def run_case(self, name, mode, n, group_size, seed):
        info = self.graphs[name]
        case = (f"{name}_{mode}" + (f"{n // group_size}x{group_size}"
                                   if mode == "group" else str(n)) +
                f"_s{seed}")
        work = os.path.join(self.work, "cases", case)
        os.makedirs(work, exist_ok=True)
        if mode == "clean" and self.args.information_scale == 1:
            g2o, false = info["path"], []
        else:
            g2o = os.path.join(work, "corrupted.g2o")
            try:
                # A clean case with --information_scale: no false edges.
                false = self.corrupt(info, "random" if mode == "clean" else
                                     mode, n, group_size, seed, g2o)
            except RuntimeError as e:
                log(f"  {case}: corruption FAILED: {str(e)[-300:]}")
                return
        cb_seconds = None  # robust CB-MCB's median wall in this case
        for method in self.methods():
            r = self.solve(method, g2o, info["path"],
                           os.path.join(work, method),
                           gnc_timeout=self.gnc_timeout(cb_seconds))
            if method == "cb-mcb" and r["status"] == "ok":
                cb_seconds = median(r["walls"])
            row = {"graph": name, "dimension": info["dimension"],
                   "mode": mode, "outliers": n, "group_size": group_size,
                   "seed": seed, "method": method, "status": r["status"],
                   "wall_seconds": median(r["walls"]) if r["walls"] else None,
                   "walls": r["walls"], "false_edges": len(false)}
            if r["status"] == "ok":
                p, rc = precision_recall(r["rejected"], false)
                ratio = r["f"] / info["f_star_clean"]
                row.update({
                    "f": r["f"], "ratio": ratio, "precision": p, "recall": rc,
                    "rejected": len(r["rejected"]),
                    "rejected_true": len(set(r["rejected"]) - set(false)),
                    "success": ratio <= SUCCESS_RATIO,
                    "converged": r["converged"],
                    "gtsam_version": r["gtsam_version"],
                    "solver_seconds": r["solver_seconds"]})
            else:
                row["success"] = False
            self.rows.append(row)
            log(f"  {case:28s} {method:7s} " + (
                f"ratio {row['ratio']:.5g} P {row['precision']:.3f} "
                f"R {row['recall']:.3f} rejected {row['rejected']} "
                f"{row['wall_seconds']:.2f} s" if r["status"] == "ok"
                else r["status"]))
        if not self.args.keep:
            shutil.rmtree(work, ignore_errors=True)

    # ---- outputs -----------------------------------------------------------
    def cell(self, row):
        if row is None:
            return "–"
        if row["status"] != "ok":
            return row["status"]
        mark = "" if row["success"] else " ✗"
        return (f"{ratio_text(row['ratio'])}{mark} / {row['precision']:.2f} / "
                f"{row['recall']:.2f} / {fmt(row['wall_seconds'], 3)} s")

    def success_table(self, rows, methods):
        """Success rates per outlier set (over graphs and seeds)."""
        sets = []
        for r in rows:
            key = (r["mode"], r["outliers"], r["group_size"])
            if key not in sets:
                sets.append(key)
        lines = []
        for key in sets + [None]:
            cells = []
            for m in methods:
                sel = [r for r in rows if r["method"] == m and
                       (key is None or (r["mode"], r["outliers"],
                                        r["group_size"]) == key)]
                ok = sum(r["success"] for r in sel)
                cells.append(f"{ok}/{len(sel)} ({100 * ok / len(sel):.0f}%)"
                             if sel else "–")
            lines.append([set_name(*key) if key else "**all**"] + cells)
        return table(["false loop closures"] + [LABELS[m] for m in methods],
                     lines)

    def time_bounds(self):
        """Issue #11's two time points over the robust CB-MCB cases."""
        cases, over, gnc, gnc_short, gnc_open = 0, [], 0, [], []
        case = ("graph", "mode", "outliers", "group_size", "seed")
        peers = {tuple(p[k] for k in case): p for p in self.rows
                 if p["method"] == "gnc"}
        for r in self.rows:
            if r["method"] != "cb-mcb" or r["status"] != "ok":
                continue
            g = self.graphs[r["graph"]]
            name = (f"{r['graph']} " +
                    ("clean" if r["mode"] == "clean" else
                     set_name(r["mode"], r["outliers"], r["group_size"])) +
                    (f" seed {r['seed']}" if len(self.args.seeds) > 1 else ""))
            cases += 1
            bound = TIME_FACTOR * g["f_star_seconds"] + TIME_SLACK
            if r["wall_seconds"] > bound:
                over.append(f"{name} ({fmt(r['wall_seconds'], 3)} s > "
                            f"{fmt(bound, 3)} s)")
            peer = peers.get(tuple(r[k] for k in case))
            if peer is None:
                continue
            gnc += 1
            ratio = peer["walls"][-1] / r["wall_seconds"] if peer["walls"] \
                else float("nan")
            if ratio >= GNC_FACTOR:  # a timeout's: a lower bound
                continue
            (gnc_open if peer["status"] == "timeout" else gnc_short).append(
                f"{name} ({ratio:.1f}×)")
        lines = ["## Time bounds (robust CB-MCB)\n",
                 f"≤ {TIME_FACTOR:g}× the plain solve of the clean graph + "
                 f"{TIME_SLACK:g} s (the plain solve: the median of its runs "
                 f"in the Graphs table): {cases - len(over)} of {cases} "
                 "cases." + (" Over: " + "; ".join(over) + "." if over
                             else "") + "\n"]
        if gnc:
            lines.append(
                f"≥ {GNC_FACTOR:g}× faster than GNC: "
                f"{gnc - len(gnc_short) - len(gnc_open)} of {gnc} cases (a "
                "GNC timeout counts where the timeout alone is that far "
                "beyond)." +
                (" Slower than that: " + "; ".join(gnc_short) + "."
                 if gnc_short else "") +
                (" Not settled, GNC timed out sooner: " +
                 "; ".join(gnc_open) + "." if gnc_open else "") + "\n")
        return "\n".join(lines)

    def write(self):
        a = self.args
        methods = self.methods()
        commit = a.commit
        minutes = (datetime.datetime.utcnow() - a.started).total_seconds() / 60
        robust = " ".join(a.robust_flags)
        text = [
            "# Robust benchmark (issue #11)\n",
            f"Run {a.started:%Y-%m-%d %H:%M} UTC at commit {commit}, "
            f"{minutes:.1f} min; command: `{a.command}`\n",
            self.header() + "\n",
            f"cbpgo robust flags: `{robust}`; cbpgo times: median of "
            f"{a.repetitions} run(s), GTSAM GNC one run (timeout "
            f"{a.gnc_timeout:g} s, or {a.gnc_timeout_factor:g}× the "
            "case's robust CB-MCB time where longer). Seeds: "
            f"{', '.join(map(str, a.seeds))}.\n",
            *([f"Every information matrix of every solved graph (the "
               f"clean ones too) times {a.information_scale:g} "
               "(`cbpgo_simulate --information_scale`): a front end that "
               "states its noise that many times too "
               f"{'small' if a.information_scale > 1 else 'large'}; f/f* "
               "is scale-free.\n"]
              if a.information_scale != 1 else []),
            "Protocol (Sünderhauf & Protzel): N false loop closures are "
            "added to the graph (`cbpgo_simulate --corrupt`; random: "
            "endpoints uniform; local: v2 within 20 of v1; group: G "
            "consecutive false edges sharing one measurement). Each result "
            "is scored on the ORIGINAL graph with `cbpgo_objective`: ratio = "
            "f / f*_clean, f*_clean = plain CB-MCB's optimum of the original "
            f"graph; success = ratio ≤ {SUCCESS_RATIO}. Precision = "
            "|rejected ∩ false| / |rejected| (1 when nothing is rejected), "
            "recall = |rejected ∩ false| / |false|. cbpgo's rejected edges "
            "are its summary's `rejected_edges`; GNC's are the factors with "
            "weight < 0.5 (TLS, odometry known inliers, odometry start).\n",
        ]
        if a.gnc_note:
            text.append(a.gnc_note + "\n")
        versions = sorted({r["gtsam_version"] for r in self.rows
                           if r.get("gtsam_version")})
        if versions:
            text.append(f"GTSAM (pip wheel): {', '.join(versions)}.\n")
        if os.path.exists(os.path.join(self.out, "robust_success.png")):
            text.append("![success rate](robust_success.png)\n")
        text.append("## Success rate\n\n" + self.success_table(
            [r for r in self.rows if r["mode"] != "clean"], methods))
        text.append("## Graphs\n\n" + table(
            ["graph", "dim", "vertices", "edges", "f*_clean (plain CB-MCB)",
             "f* (REFERENCE.md)", "plain solve [s]"],
            [[n, g["dimension"], g["vertices"], g["edges"],
              f"{g['f_star_clean']:.10g}",
              f"{g['f_star_reference']:.10g}" if g["f_star_reference"]
              else "–", fmt(g["f_star_seconds"], 3)]
             for n, g in self.graphs.items()]))
        text.append(self.time_bounds())
        clean = [r for r in self.rows if r["mode"] == "clean"]
        if clean:
            rows = []
            for name in self.graphs:
                cells = []
                for m in methods:
                    r = next((r for r in clean if r["graph"] == name and
                              r["method"] == m), None)
                    cells.append("–" if r is None else r["status"]
                                 if r["status"] != "ok" else
                                 f"{r['rejected']} / {ratio_text(r['ratio'])} / "
                                 f"{fmt(r['wall_seconds'], 3)} s")
                rows.append([name] + cells)
            text.append(
                "## Clean graphs, solved robustly\n\nCells: true edges "
                "rejected / f/f*_clean / time.\n\n" +
                table(["graph"] + [LABELS[m] for m in methods], rows))
        text.append("## Per case\n\nCells: ratio (✗ = above "
                    f"{SUCCESS_RATIO}) / precision / recall / time.\n")
        for name in self.graphs:
            rows = []
            keys = []
            for r in self.rows:
                if r["graph"] == name and r["mode"] != "clean":
                    key = (r["mode"], r["outliers"], r["group_size"],
                           r["seed"])
                    if key not in keys:
                        keys.append(key)
            for key in keys:
                cells = []
                for m in methods:
                    cells.append(self.cell(next(
                        (r for r in self.rows if r["graph"] == name and
                         r["method"] == m and (r["mode"], r["outliers"],
                                               r["group_size"],
                                               r["seed"]) == key), None)))
                rows.append([set_name(*key[:3]), key[3]] + cells)
            skipped = self.skipped.get(name)
            if rows or skipped:
                text.append(f"### {name}\n")
                if rows:
                    text.append(table(["false loop closures", "seed"] +
                                      [LABELS[m] for m in methods], rows))
                if skipped:
                    text.append("Skipped (too few vertices for the mode): " +
                                ", ".join(skipped) + "\n")
        write_atomically(os.path.join(self.out, "robust.md"), "\n".join(text))
        with open(os.path.join(self.out, "robust.json"), "w") as f:
            json.dump({"command": a.command, "commit": commit,
                       "machine": self.header(), "robust_flags": robust,
                       "information_scale": a.information_scale,
                       "graphs": self.graphs, "rows": self.rows}, f, indent=1)
        columns = ["graph", "dimension", "mode", "outliers", "group_size",
                   "seed", "method", "status", "ratio", "precision", "recall",
                   "rejected", "rejected_true", "false_edges", "success",
                   "wall_seconds", "solver_seconds", "converged", "f"]
        with open(os.path.join(self.out, "robust.csv"), "w",
                  newline="") as f:
            w = csv.DictWriter(f, columns, extrasaction="ignore")
            w.writeheader()
            w.writerows(self.rows)

    def figure(self, plt):
        rows = [r for r in self.rows if r["mode"] != "clean"]
        modes = [m for m in ("random", "local", "group")
                 if any(r["mode"] == m for r in rows)]
        if not modes:
            return
        fig, axes = plt.subplots(1, len(modes), figsize=(4.5 * len(modes), 3.6),
                                 squeeze=False)
        for ax, mode in zip(axes.flat, modes):
            for m in self.methods():
                sel = [r for r in rows if r["mode"] == mode and
                       r["method"] == m]
                ns = sorted({r["outliers"] for r in sel})
                rates = [sum(r["success"] for r in sel if r["outliers"] == n) /
                         sum(1 for r in sel if r["outliers"] == n) for n in ns]
                if ns:
                    marker, size = MARKERS[m]
                    ax.plot(ns, rates, marker=marker, markersize=size,
                            markerfacecolor="none" if m == "cb-mcb" else
                            COLORS[m], color=COLORS[m], label=LABELS[m])
            ax.set_xscale("log")
            ax.set_ylim(-0.05, 1.05)
            sizes = sorted({r["group_size"] for r in rows
                            if r["mode"] == mode})
            ax.set_xlabel("false loop closures N" + (
                f" (groups of {'/'.join(map(str, sizes))})"
                if mode == "group" else ""))
            ax.set_ylabel(f"success rate (f/f* ≤ {SUCCESS_RATIO})")
            ax.set_title(f"{mode} outliers")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.suptitle("Robust benchmark — " + self.header(), fontsize=8)
        fig.tight_layout()
        self.save(fig, plt, "robust_success.png", "success rate vs N")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    repo = os.path.dirname(os.path.dirname(here))
    p = parser(__doc__, repo)
    p.add_argument("--out", default=None, help="default: examples/benchmark/"
                   "results (--quick: results/robust_quick, gitignored)")
    p.add_argument("--work", default=None, help="corrupted graphs and solver "
                   "outputs; default BUILD/robust_work")
    p.add_argument("--quick", action="store_true", help="MIT, smallGrid3D, "
                   "a 200-pose simulated 2D graph; 4 outlier sets; 1 seed")
    p.add_argument("--full", action="store_true", help="more outlier sets: "
                   + ",".join(FULL_SETS))
    p.add_argument("--graphs", default=None, help="comma list: dataset "
                   "names (no .g2o) and " + ", ".join(SIMULATED))
    p.add_argument("--sets", default=None, help="outlier sets, e.g. "
                   "random:10,local:100,group:10x10 (10 groups of 10)")
    p.add_argument("--seeds", default=None, help="comma list (default 0,1,2;"
                   " --quick: 0)")
    p.add_argument("--methods", default=",".join(DEFAULT_METHODS))
    p.add_argument("--no_clean", action="store_true",
                   help="leave out the graphs without false edges")
    p.add_argument("--repetitions", type=int, default=None,
                   help="cbpgo runs per case (default 3; --quick 1)")
    p.add_argument("--robust_flags", default=" ".join(ROBUST_FLAGS),
                   help="what makes a cbpgo solve robust")
    p.add_argument("--corrupt_cmd", default=os.environ.get(
        "CBPGO_CORRUPT_CMD", ""), help="instead of BUILD's cbpgo_simulate "
        "(same --corrupt flags); default $CBPGO_CORRUPT_CMD")
    p.add_argument("--information_scale", type=float, default=1.0,
                   help="every information matrix of every solved graph, "
                   "clean ones too, times this (cbpgo_simulate "
                   "--information_scale): an over-confident (> 1) or "
                   "cautious (< 1) front end; f* stays the original's")
    p.add_argument("--gnc_python", default=sys.executable,
                   help="Python with gtsam for the GNC peer")
    p.add_argument("--timeout", type=float, default=600,
                   help="seconds per cbpgo run")
    p.add_argument("--gnc_timeout", type=float, default=600,
                   help="seconds per GNC run, at least")
    p.add_argument("--gnc_timeout_factor", type=float,
                   default=1.05 * GNC_FACTOR,
                   help="GNC's timeout in a case is at least this times the "
                   "case's robust CB-MCB time, so that a GNC timeout "
                   "settles the >= 10x point (0: --gnc_timeout only)")
    p.add_argument("--threads", type=int, default=0, help="0 = all cores")
    p.add_argument("--keep", action="store_true",
                   help="keep corrupted graphs and outputs in --work")
    a = p.parse_args()
    a.command = " ".join([os.path.basename(sys.argv[0])] + sys.argv[1:])
    a.started = datetime.datetime.utcnow()
    a.commit = source_commit()  # at the start: the code that ran
    a.out = a.out or (os.path.join(repo, "results", "robust_quick") if a.quick
                      else os.path.join(here, "results"))
    a.work = a.work or os.path.join(a.build, "robust_work")
    if a.graphs is None:
        a.graphs = ("MIT,smallGrid3D,sim2d_small" if a.quick else
                    ",".join(DEFAULT_GRAPHS))
    a.graphs = [g for g in a.graphs.split(",") if g]
    if a.sets is None:
        a.sets = QUICK_SETS if a.quick else FULL_SETS if a.full else \
            DEFAULT_SETS
    else:
        a.sets = [s for s in a.sets.split(",") if s]
    a.sets = [parse_set(s) for s in a.sets]
    a.seeds = [int(s) for s in (a.seeds or ("0" if a.quick else "0,1,2"))
               .split(",") if s]
    a.repetitions = a.repetitions or (1 if a.quick else 3)
    a.robust_flags = shlex.split(a.robust_flags)
    a.methods = [m for m in a.methods.split(",") if m]
    for m in a.methods:
        if m not in METHODS:
            sys.exit(f"ERROR: unknown method {m}; known: {', '.join(METHODS)}")
    # CB-MCB first: its time sets GNC's timeout in the case.
    a.methods.sort(key=METHODS.index)
    for g in a.graphs:
        if g not in SIMULATED and not os.path.exists(
                os.path.join(a.data, g + ".g2o")):
            sys.exit(f"ERROR: {g}: neither a simulated graph "
                     f"({', '.join(SIMULATED)}) nor {a.data}/{g}.g2o")
    a.gnc_note = ""
    if "gnc" in a.methods and not gtsam_available(a.gnc_python):
        a.gnc_note = (f"NOTE: GTSAM GNC skipped: `import gtsam` fails for "
                      f"{a.gnc_python} (run_robust_benchmark.sh installs it "
                      "into BUILD/robust_venv).")
        log(a.gnc_note)
        a.gnc_python = None

    plt = None
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # noqa: F811
    except ImportError:
        log("matplotlib missing: tables only, no robust_success.png")

    bench = RobustBench(a)
    stale = os.path.join(a.out, "robust_success.png")
    if os.path.exists(stale):
        os.remove(stale)
    bench.skipped = {}
    log(bench.header())
    log(f"robust flags: {' '.join(a.robust_flags)}; graphs: "
        f"{', '.join(a.graphs)}; sets: "
        f"{', '.join(set_name(*s) for s in a.sets)}; seeds {a.seeds}")
    for name in a.graphs:
        try:
            info = bench.prepare_graph(name)
        except (RuntimeError, subprocess.TimeoutExpired) as e:
            log(f"{name}: plain CB-MCB FAILED, graph left out: {e}")
            continue
        if not a.no_clean:
            bench.run_case(name, "clean", 0, 1, 0)
        for mode, n, group_size in a.sets:
            if not feasible(mode, n, group_size, info["vertices"]):
                bench.skipped.setdefault(name, []).append(
                    set_name(mode, n, group_size))
                continue
            for seed in a.seeds:
                bench.run_case(name, mode, n, group_size, seed)
        if name in SIMULATED and not a.keep:
            os.remove(info["path"])
        if plt is not None:
            bench.figure(plt)
        bench.write()  # after every graph: a stopped run keeps its results
    log(f"wrote {os.path.join(a.out, 'robust.md')}")


if __name__ == "__main__":
    main()
