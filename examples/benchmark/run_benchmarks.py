#!/usr/bin/python3
"""Side-by-side benchmarks of cbpgo against the stock Ceres pose-graph examples.

Produces, into --out (markdown tables in results.md, PNG figures, raw JSON):
  Table II   MCB stage times per dataset (cbpgo_mcb --json), with plain
             Dijkstra APSP beside LexDijkstra (mcb_benchmark).
  Table III  graph sizes, chordal-init time, MCB time, factorization time per
             iteration of CB-MCB, CB-FCB and VB.
  End to end per dataset and method: wall time (median of --repetitions),
             iterations, final objective f, ratios to the stock Ceres example.
  Fig. 5     Monte Carlo success rate vs rotation noise (cbpgo_monte_carlo).
  Fig. 6     objective vs time per dataset, all methods.
  Fig. 7     time vs number of poses and cycle ratio on cbpgo_simulate graphs.
  Scaling    MCB time vs threads (1, 2).

Every objective is cbpgo's f (objective.h), also for the stock example's
output (scored by cbpgo_objective). Only the Python standard library is needed
for the tables; the figures need matplotlib (Debian: python3-matplotlib) and
are skipped with a note when it is missing. Run through run_benchmarks.sh.
"""

import argparse
import datetime
import json
import os
import platform
import re
import shutil
import statistics
import subprocess
import sys
import time

ALL_DATASETS = ["tinyGrid3D", "smallGrid3D", "MIT", "intel", "kitti_00",
                "manhattan", "sphere2500", "torus3D", "city10000"]
# Method name -> (cbpgo CLI --method, --init); "ceres" is the stock example.
METHODS = {
    "ceres": None,
    "vb": ("vb", "odometry"),
    "vb-chord": ("vb", "chordal"),
    "cb-mcb": ("cb-mcb", "measurements"),
    "cb-mcb-chord": ("cb-mcb", "chordal"),
    "cb-fcb": ("cb-fcb", "measurements"),
    "auto": ("auto", None),  # Method::kAuto picks the initialization too
}
LABELS = {
    "ceres": "VB (stock Ceres example)",
    "vb": "VB (cbpgo)",
    "vb-chord": "VB-Chord",
    "cb-mcb": "CB-MCB",
    "cb-mcb-chord": "CB-MCB-Chord",
    "cb-fcb": "CB-FCB",
    "auto": "auto",
}
SECTION_ORDER = ["end_to_end", "table2", "table3", "fig5", "fig7", "scaling"]
COLORS = {"ceres": "black", "vb": "tab:blue", "vb-chord": "tab:cyan",
          "cb-mcb": "tab:red", "cb-mcb-chord": "tab:orange",
          "cb-fcb": "tab:green", "auto": "tab:purple"}


def log(message):
    print(f"[{time.strftime('%H:%M:%S')}] {message}", flush=True)


def run(cmd, cwd=None, timeout=None, ok_codes=(0,)):
    """Runs cmd; returns (wall seconds, stdout). Raises with stderr when the
    exit status is not in ok_codes."""
    start = time.monotonic()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)
    seconds = time.monotonic() - start
    if proc.returncode not in ok_codes:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}:\n"
                           f"{proc.stderr[-2000:]}")
    return seconds, proc.stdout


def dimension(g2o):
    """2 or 3, from the first g2o or TORO line that tells."""
    with open(g2o) as f:
        for line in f:
            if line.startswith(("EDGE_SE3", "VERTEX_SE3", "EDGE3")):
                return 3
            if line.startswith(("EDGE_SE2", "VERTEX_SE2", "EDGE2")):
                return 2
    return 2


def median(values):
    return statistics.median(values) if values else float("nan")


def fmt(value, digits=4):
    if value is None or (isinstance(value, float) and value != value):
        return "–"
    if isinstance(value, int):
        return str(value)
    if value != 0 and (abs(value) >= 1e5 or abs(value) < 1e-3):
        return f"{value:.{digits - 1}e}"
    return f"{value:.{digits}g}"


def source_commit():
    """git describe of the checkout the scripts run from ("unknown" outside
    git)."""
    here = os.path.dirname(os.path.abspath(__file__))
    return subprocess.run(["git", "-C", here, "describe", "--always",
                           "--dirty"], capture_output=True,
                          text=True).stdout.strip() or "unknown"


def machine_header(threads):
    cpu = "unknown"
    with open("/proc/cpuinfo") as f:
        for line in f:
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    return (f"Machine: {cpu}, {os.cpu_count()} cores, threads: "
            f"{threads}; {platform.system()} {platform.release()}")


def write_atomically(path, text):
    with open(path + ".tmp", "w") as f:
        f.write(text)
    os.replace(path + ".tmp", path)


def parser(description, repo):
    """argparse with the flags every harness shares: --build, --data."""
    p = argparse.ArgumentParser(description=description,
                                formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--build", default=os.path.join(repo, "build"))
    p.add_argument("--data", default=os.environ.get(
        "CBPGO_DATA_DIR", os.path.join(repo, "..", "shared", "datasets")))
    return p


def table(header, rows):
    def cells(row):
        return "| " + " | ".join(str(c).replace("|", "\\|") for c in row) + " |"
    lines = [cells(header), "|" + "---|" * len(header)]
    lines += [cells(row) for row in rows]
    return "\n".join(lines) + "\n"


class Bench:
    def __init__(self, args, raw=None):
        """raw: where working files go (default OUT/raw)."""
        self.args = args
        self.bin = os.path.join(args.build, "examples")
        self.out = args.out
        self.raw = raw or os.path.join(args.out, "raw")
        os.makedirs(self.raw, exist_ok=True)
        os.makedirs(self.out, exist_ok=True)
        self.md = {}  # section title -> markdown; written in SECTION_ORDER
        self.figures = []
        self.threads = args.threads if args.threads > 0 else os.cpu_count()
        self.reference = {}
        ref = os.path.join(args.data, "reference.json")
        if os.path.exists(ref):
            with open(ref) as f:
                self.reference = json.load(f).get("datasets", {})
        self.stock_bin = None
        self.sim_files = {}  # simulated end-to-end graph -> its file
        self.e2e = {}  # dataset -> method -> list of run dicts

    # ---- helpers -----------------------------------------------------------
    def tool(self, *parts):
        path = os.path.join(self.bin, *parts)
        if not os.path.exists(path):
            sys.exit(f"ERROR: {path} not built (cmake --build {self.args.build}"
                     f" --target {parts[-1]}; cbpgo_mcb: cbpgo_mcb_tool)")
        return path

    def dataset(self, name):
        if name in self.sim_files:
            return self.sim_files[name]
        return os.path.join(self.args.data, name + ".g2o")

    def simulate_e2e(self):
        """The simulated graphs of the end-to-end table (--e2e_sims,
        DIMd:POSES:RATIO): cbpgo_simulate, seed 1, VERTEX lines composed
        from the noisy odometry (the stock examples' start)."""
        for spec in self.args.e2e_sims:
            dim, poses, ratio = spec.split(":")
            name = (f"sim{dim}_{int(poses) // 1000}k_"
                    f"{round(100 * float(ratio))}")
            path = os.path.join(self.raw, name + ".g2o")
            if not os.path.exists(path):
                run([self.tool("simulate", "cbpgo_simulate"),
                     f"--dimension={dim[0]}", f"--poses={poses}",
                     f"--cycle_ratio={ratio}", "--seed=1",
                     f"--output={path}"])
            self.sim_files[name] = path

    def header(self):
        return machine_header(self.threads)

    def objective(self, g2o, poses):
        _, out = run([self.tool("objective", "cbpgo_objective"),
                      f"--input={g2o}", f"--poses={poses}"])
        return float(out.split()[-1])

    def has_vertices(self, g2o):
        with open(g2o) as f:
            for line in f:
                if line.startswith("VERTEX"):
                    return True
        return False

    def with_vertices(self, name):
        """A copy of the dataset with VERTEX lines at cbpgo's odometry poses
        (poses_original.txt of VB from odometry), for the stock examples."""
        g2o = self.dataset(name)
        if self.has_vertices(g2o):
            return g2o, "file VERTEX lines"
        path = os.path.join(self.raw, name + "_with_vertices.g2o")
        if not os.path.exists(path):
            tmp = os.path.join(self.raw, "tmp_" + name)
            os.makedirs(tmp, exist_ok=True)
            run([self.cli(g2o), f"--input={g2o}", "--method=vb",
                 "--init=odometry", "--max_num_iterations=1",
                 f"--output_dir={tmp}", "--progress=false"], ok_codes=(0, 2))
            vertex_lines = []
            with open(os.path.join(tmp, "poses_original.txt")) as f:
                for line in f:
                    v = line.split()
                    if not v:
                        continue
                    tag = "VERTEX_SE2" if len(v) == 4 else "VERTEX_SE3:QUAT"
                    vertex_lines.append(tag + " " + " ".join(v) + "\n")
            with open(g2o) as f:
                edges = [line for line in f if not line.startswith("VERTEX")]
            with open(path + ".tmp", "w") as f:
                f.writelines(vertex_lines + edges)
            os.replace(path + ".tmp", path)
            shutil.rmtree(tmp)
        return path, "VERTEX lines added: cbpgo's odometry poses"

    def dimension(self, g2o):
        return dimension(g2o)

    def cli(self, g2o):
        d = self.dimension(g2o)
        return self.tool("pose_graph", f"cbpgo_pose_graph_{d}d")

    # ---- end to end --------------------------------------------------------
    def run_cbpgo(self, name, method, rep, g2o=None, extra=()):
        g2o = g2o or self.dataset(name)
        cli_method, init = METHODS[method]
        work = os.path.join(self.raw, "runs", f"{name}_{method}_{rep}")
        os.makedirs(work, exist_ok=True)
        summary = os.path.join(work, "summary.json")
        wall, _ = run([self.cli(g2o), f"--input={g2o}",
                       f"--method={cli_method}",
                       *([f"--init={init}"] if init else []),
                       f"--threads={self.args.threads}", f"--output_dir={work}",
                       f"--summary_json={summary}", "--progress=false",
                       *extra], ok_codes=(0, 2))  # 2: not converged
        with open(summary) as f:
            s = json.load(f)
        return {"wall": wall, "solver_seconds": s["seconds"]["total"],
                "iterations": s["iterations"], "f": s["final_cost"],
                "f0": s["initial_cost"], "converged": s["converged"],
                "summary": s}

    def run_stock(self, name, rep, timeout=None):
        g2o, init_note = self.with_vertices(name)
        d = self.dimension(g2o)
        work = os.path.join(self.raw, "runs", f"{name}_ceres_{rep}")
        os.makedirs(work, exist_ok=True)
        # The stock examples write poses_*.txt into the working directory.
        wall, out = run([os.path.join(self.stock_bin, f"pose_graph_{d}d"),
                         f"--input={os.path.abspath(g2o)}"], cwd=work,
                        timeout=timeout)
        with open(os.path.join(work, "stdout.txt"), "w") as f:
            f.write(out)
        iters = re.search(r"Minimizer iterations\s+(\d+)", out)
        total = re.search(r"^Total\s+([0-9.eE+-]+)", out, re.M)
        term = re.search(r"Termination:\s+(\w+)", out)
        # Ceres' cost is 1/2 sum |r|^2 of the example's own residuals.
        final = re.search(r"^Final\s+([0-9.eE+-]+)", out, re.M)
        original = self.dataset(name)
        f = self.objective(original, os.path.join(work, "poses_optimized.txt"))
        f0 = self.objective(original, os.path.join(work, "poses_original.txt"))
        return {"wall": wall,
                "solver_seconds": float(total.group(1)) if total else None,
                "iterations": int(iters.group(1)) if iters else None,
                "f": f, "f0": f0,
                "converged": bool(term and term.group(1) == "CONVERGENCE"),
                "own_f": 2.0 * float(final.group(1)) if final else None,
                "init_note": init_note}

    def default_method(self):
        """The CLIs' --method default, as their --helpshort prints it."""
        _, out = run([self.tool("pose_graph", "cbpgo_pose_graph_2d"),
                      "--helpshort"], ok_codes=(0, 1))
        m = re.search(r'-method \(.*?default: "([^"]+)"\)', out, re.S)
        return m.group(1) if m else None

    def end_to_end(self):
        methods = [m for m in self.args.methods if m != "ceres" or
                   self.stock_bin]
        self.simulate_e2e()
        sim_methods = [m for m in self.args.e2e_sim_methods
                       if m != "ceres" or self.stock_bin]
        names = list(self.args.datasets) + list(self.sim_files)
        stock_timeout = {}  # graph -> seconds the stock example ran
        for name in names:
            self.e2e[name] = {}
            sim = name in self.sim_files
            graph_methods = sim_methods if sim else methods
            runs_of = {method: [] for method in graph_methods}
            stopped = set()  # timed out or failed: no more runs
            # The methods take turns within each repetition, so that the
            # machine's drift hits every method alike; a graph whose runs
            # all take under 0.1 s gets --e2e_small_repetitions of them
            # (the process of a 9-pose solve is ~8 ms, and its 3-run
            # medians swing by +-15% on these machines).
            reps = self.args.e2e_sim_repetitions if sim \
                else self.args.repetitions
            rep = 0
            while rep < reps:
                for method in graph_methods:
                    if method in stopped:
                        continue
                    try:
                        if method == "ceres":
                            runs_of[method].append(self.run_stock(
                                name, rep, self.args.e2e_sim_timeout
                                if sim else None))
                        else:
                            runs_of[method].append(
                                self.run_cbpgo(name, method, rep))
                    except subprocess.TimeoutExpired:
                        # The stock example on a big simulated graph: its
                        # time is only bounded below.
                        log(f"  {name} {method} timed out")
                        stock_timeout[name] = self.args.e2e_sim_timeout
                        stopped.add(method)
                    except RuntimeError as e:
                        log(f"  {name} {method} FAILED: {e}")
                        stopped.add(method)
                walls = [r["wall"] for runs in runs_of.values() for r in runs]
                if rep == 0 and not sim and walls and max(walls) < 0.1:
                    reps = max(reps, self.args.e2e_small_repetitions)
                rep += 1
            for method in graph_methods:
                runs = runs_of[method]
                self.e2e[name][method] = runs
                if runs:
                    log(f"  {name:12s} {method:13s} wall "
                        f"{median([r['wall'] for r in runs]):8.3f}s "
                        f"f={runs[0]['f']:.10g} it={runs[0]['iterations']}")
        with open(os.path.join(self.raw, "end_to_end.json"), "w") as f:
            json.dump(self.e2e, f, indent=1)

        default = self.default_method()
        rows, verdict = [], []
        for name in names:
            res = self.e2e[name]
            ref = res.get("ceres")
            ref_t = median([r["wall"] for r in ref]) if ref else None
            ref_st = median([r["solver_seconds"] for r in ref
                             if r["solver_seconds"] is not None]) if ref \
                else None
            ref_f = ref[0]["f"] if ref else None
            # "<": the stock example timed out, the ratios are upper bounds.
            bound = ""
            if not ref and name in stock_timeout:
                ref_t = ref_st = stock_timeout[name]
                bound = "< "
                rows.append([name, LABELS["ceres"],
                             f"> {ref_t:g} (timed out)"] + [""] * 9)
            # Simulated graphs have no REFERENCE.md value: f* is the lowest
            # f of the run.
            f_star = self.reference.get(name + ".g2o", {}).get("f_star") or (
                min(r[0]["f"] for r in res.values() if r)
                if name in self.sim_files and any(res.values()) else None)
            for method in res:
                runs = res.get(method)
                if not runs and method == "ceres" and bound:
                    continue  # its "timed out" row is above
                if not runs:
                    rows.append([name, LABELS[method], "FAILED"] + [""] * 9)
                    continue
                t = median([r["wall"] for r in runs])
                st = median([r["solver_seconds"] for r in runs
                             if r["solver_seconds"] is not None])
                f = runs[0]["f"]
                note = runs[0].get("init_note", "")
                chose = runs[0].get("summary", {}).get("method", "")
                rows.append([
                    name, LABELS[method] + (f" → {chose}" if
                                            method == "auto" and chose
                                            else ""),
                    fmt(t), fmt(st),
                    runs[0]["iterations"], f"{f:.10g}",
                    fmt(f / f_star - 1.0, 3) if f_star else "–",
                    "yes" if runs[0]["converged"] else "no",
                    bound + fmt(t / ref_t, 3) if ref_t else "–",
                    bound + fmt(st / ref_st, 3) if ref_st else "–",
                    fmt(f / ref_f, 4) if ref_f else "–",
                    f"{runs[0]['own_f']:.10g}" if runs[0].get("own_f")
                    else "–"])
                if note:
                    rows[-1][1] += f" ({note})"
                if method == default and ref_t and ref_st:
                    base = res.get("cb-mcb") or runs
                    nu_ratio = base[0]["summary"]["nu"] / max(
                        1, base[0]["summary"]["edges"])
                    verdict.append((name, st / ref_st, t / ref_t, nu_ratio,
                                    f / f_star - 1.0 if f_star else None))
        summary = ""
        if verdict:
            worst_lib = max(verdict, key=lambda v: v[1])
            worst_proc = max(verdict, key=lambda v: v[2])
            sparse = [v for v in verdict if v[3] < 0.15]
            worst_sparse = max(sparse, key=lambda v: v[1]) if sparse else None
            summary = (
                f"\nDefault method (`--method={default}`) against the stock "
                f"example, issue #12's bounds: library ratio ≤ 1.0 "
                f"everywhere — max {worst_lib[1]:.3g} ({worst_lib[0]}); "
                f"≤ 0.25 where ν/|E| < 15% — " +
                (f"max {worst_sparse[1]:.3g} ({worst_sparse[0]})"
                 if worst_sparse else "no such graph") +
                f"; process ratio ≤ 1.0 — max {worst_proc[2]:.3g} "
                f"({worst_proc[0]}); datasets above a bound: " +
                (", ".join(f"{v[0]} ({v[1]:.3g} / {v[2]:.3g})"
                           for v in verdict
                           if v[1] > 1.0 or v[2] > 1.0 or
                           (v[3] < 0.15 and v[1] > 0.25)) or "none") + ".\n")
        self.md["end_to_end"] = ("## End to end\n\n" + self.header() +
                       f"; wall time = median of {self.args.repetitions} "
                       "runs of the whole process (read, solve, write; the "
                       "methods take turns in each repetition; "
                       f"{self.args.e2e_small_repetitions} runs where every "
                       "run took under 0.1 s; "
                       f"{self.args.e2e_sim_repetitions} on the simulated "
                       "graphs); "
                       "solver = what the solver itself reports (Ceres' "
                       "`Total`, cbpgo's `seconds.total`), median of the "
                       "same runs.\n\n"
                       "f is cbpgo's objective of each method's output poses "
                       "(for the stock example scored by cbpgo_objective; it "
                       "minimizes its own residual, with L instead of Lᵀ for "
                       "Ω = LLᵀ and a quaternion error in 3D). f* from "
                       "REFERENCE.md; on the simulated graphs (cbpgo_simulate "
                       "--seed=1, VERTEX lines composed from the noisy "
                       "odometry) the lowest f of the run. Ratios are to the "
                       "stock Ceres example: process = wall / its wall, "
                       "library = solver / its solver. The last column is the "
                       "function the stock "
                       "example itself minimized (2× its Ceres final cost): "
                       "where it differs from its f, the stock example "
                       "optimized another objective.\n\n" +
                       table(["dataset", "method", "wall [s]", "solver [s]",
                              "iterations", "final f", "f/f*−1",
                              "converged", "process / stock",
                              "library / stock", "f / stock",
                              "stock's own cost (2× Ceres final)"], rows) +
                       summary)

    # ---- Table III and Fig. 6 (from the end-to-end runs) -------------------
    def table3(self):
        rows = []
        for name in self.args.datasets:
            res = self.e2e.get(name, {})

            def stage(method, key):
                runs = res.get(method)
                if not runs:
                    return None
                return median([r["summary"]["seconds"].get(key, float("nan"))
                               for r in runs])

            def per_iteration(method):
                runs = res.get(method)
                if not runs:
                    return None
                return median([r["summary"]["seconds"].get(
                    "factorization", float("nan")) /
                    max(1, r["summary"]["iterations"]) for r in runs])

            base = None
            for m in ("cb-mcb", "cb-mcb-chord", "cb-fcb", "vb", "vb-chord"):
                if res.get(m):
                    base = res[m][0]["summary"]
                    break
            if base is None:
                continue
            mcb = res.get("cb-mcb") or res.get("cb-mcb-chord")
            red = mcb[0]["summary"] if mcb else {}
            chord = stage("cb-mcb-chord", "initialization")
            if chord is None:
                chord = stage("vb-chord", "initialization")
            rows.append([
                name, base["edges"], base["vertices"], base["nu"],
                f"{100.0 * base['nu'] / base['edges']:.1f}%",
                red.get("reduced_edges", "–"), red.get("reduced_vertices", "–"),
                fmt(chord), fmt(stage("cb-mcb", "mcb")),
                fmt(per_iteration("cb-mcb")), fmt(per_iteration("cb-fcb")),
                fmt(per_iteration("vb"))])
        self.md["table3"] = (
            "## Table III\n\n" + self.header() +
            f"; medians of {self.args.repetitions} runs, seconds. Chordal: "
            "the initialization stage of CB-MCB-Chord. Factorization per "
            "iteration: the solver's factorization stage divided by its "
            "iterations.\n\n" +
            table(["dataset", "|E|", "|V|", "ν", "ν/|E|", "|Ē|", "|V̄|",
                   "chordal init", "MCB", "fact./it CB-MCB", "fact./it CB-FCB",
                   "fact./it VB"], rows))

    def fig6(self, plt):
        names = [n for n in self.args.datasets if self.e2e.get(n)]
        if not names:
            return
        cols = min(3, len(names))
        rows = (len(names) + cols - 1) // cols
        fig, axes = plt.subplots(rows, cols, figsize=(5 * cols, 3.8 * rows),
                                 squeeze=False)
        for ax, name in zip(axes.flat, names):
            for method, runs in self.e2e[name].items():
                if not runs:
                    continue
                r = runs[0]
                if method == "ceres":
                    t = [0.0, r["solver_seconds"] or r["wall"]]
                    ax.plot(t, [r["f0"], r["f"]], "--", marker="s",
                            color=COLORS[method], label=LABELS[method] +
                            " (start, end)")
                    continue
                log_ = r["summary"].get("iterations_log", [])
                ax.plot([p["seconds"] for p in log_],
                        [max(p["cost"], 1e-12) for p in log_], marker=".",
                        color=COLORS[method], label=LABELS[method])
                secs = r["summary"]["seconds"]
                if method == "cb-mcb" and "mcb" in secs:
                    ax.axvline(secs.get("initialization", 0.0) + secs["mcb"],
                               color=COLORS[method], ls=":", lw=1)
                if method.endswith("chord") and "initialization" in secs:
                    ax.axvline(secs["initialization"], color=COLORS[method],
                               ls=":", lw=1)
            f_star = self.reference.get(name + ".g2o", {}).get("f_star")
            if f_star:
                ax.axhline(f_star, color="gray", lw=0.8, label="f*")
            ax.set_yscale("log")
            ax.set_title(name)
            ax.set_xlabel("time [s] (dotted: MCB / chordal init done)")
            ax.set_ylabel("objective f")
        for ax in list(axes.flat)[len(names):]:
            ax.axis("off")
        axes.flat[0].legend(fontsize=7)
        fig.suptitle("Fig. 6 — " + self.header(), fontsize=9)
        fig.tight_layout()
        self.save(fig, plt, "fig6_convergence.png", "Fig. 6: objective vs time")

    def save(self, fig, plt, filename, title):
        fig.savefig(os.path.join(self.out, filename), dpi=90)
        plt.close(fig)
        if (title, filename) not in self.figures:
            self.figures.append((title, filename))

    # ---- Table II and scaling ----------------------------------------------
    def mcb_json(self, g2o, threads):
        path = os.path.join(self.raw, "mcb.json")
        run([self.tool("mcb", "cbpgo_mcb"), f"--input={g2o}",
             f"--json={path}", f"--threads={threads}"])
        with open(path) as f:
            return json.load(f)

    def table2(self):
        rows = []
        stages = ["simplify", "apsp", "isometric", "independence",
                  "reconstruct", "total"]
        files = [self.dataset(n) for n in self.args.datasets]
        lex = {}
        try:
            _, out = run([self.tool("benchmark", "mcb_benchmark"),
                          f"--repetitions={self.args.repetitions}",
                          f"--threads={self.args.threads}", *files])
            with open(os.path.join(self.raw, "mcb_benchmark.txt"), "w") as f:
                f.write(out)
            lex = self.parse_mcb_benchmark(out)
        except RuntimeError as e:
            log(f"  mcb_benchmark failed: {e}")
        for name in self.args.datasets:
            runs = [self.mcb_json(self.dataset(name), self.args.threads)
                    for _ in range(self.args.repetitions)]
            j = runs[0]
            med = {s: median([r["seconds"].get(s, float("nan")) for r in runs])
                   for s in stages}
            b = lex.get(name + ".g2o", {})
            rows.append([name, j["vertices"], j["edges"], j["nu"],
                         j["reduced_vertices"], j["reduced_edges"],
                         j.get("candidates", "–")] +
                        [fmt(med[s]) for s in stages] +
                        [fmt(b.get("Dijkstra")), fmt(b.get("LexDijk")),
                         fmt(b.get("ratio"), 3), j.get("total_weight", "–"),
                         fmt(j.get("peak_rss_mb"))])
        self.md["table2"] = (
            "## Table II — minimum cycle basis\n\n" + self.header() +
            f"; medians of {self.args.repetitions} runs of `cbpgo_mcb --json`"
            " (stage seconds); APSP on the reduced graph with plain Dijkstra "
            "and with LexDijkstra (consistent shortest paths) from "
            "`mcb_benchmark`.\n\n" +
            table(["dataset", "|V|", "|E|", "ν", "|V̄|", "|Ē|", "candidates",
                   "simplify", "APSP", "isometric", "independence",
                   "reconstruct", "MCB total", "APSP Dijkstra",
                   "APSP LexDijkstra", "Lex/Dijkstra", "MCB weight",
                   "peak RSS [MB]"], rows))

    @staticmethod
    def parse_mcb_benchmark(out):
        """Header-driven parse of mcb_benchmark's table (graph name first)."""
        result, header = {}, None
        for line in out.splitlines():
            cells = [c for c in line.replace("|", " ").split()]
            if not cells or line.startswith("#"):
                continue
            if cells[0] == "graph":
                header = [c for c in line.replace("|", " ").replace(
                    "MCB total", "MCB_total").split()]
                continue
            if header and len(cells) == len(header):
                row = {}
                for key, value in zip(header[1:], cells[1:]):
                    try:
                        row[key] = float(value)
                    except ValueError:
                        pass
                result[cells[0]] = row
        return result

    def scaling(self):
        names = [n for n in self.args.scaling_datasets
                 if n in self.args.datasets or self.args.quick]
        rows = []
        for name in names:
            times = {}
            for threads in (1, 2):
                runs = [self.mcb_json(self.dataset(name), threads)
                        for _ in range(self.args.repetitions)]
                times[threads] = {
                    k: median([r["seconds"][k] for r in runs])
                    for k in ("apsp", "isometric", "independence", "total")}
            rows.append([name] + [fmt(times[1][k]) for k in
                                  ("apsp", "independence", "total")] +
                        [fmt(times[2][k]) for k in
                         ("apsp", "independence", "total")] +
                        [fmt(times[1]["total"] / times[2]["total"], 3)])
        self.md["scaling"] = (
            "## Scaling — MCB time vs threads\n\n" + self.header().split(
                ", threads")[0] + f"; medians of {self.args.repetitions} runs "
            "of `cbpgo_mcb --json --threads=T`, seconds.\n\n" +
            table(["dataset", "APSP T=1", "independence T=1", "total T=1",
                   "APSP T=2", "independence T=2", "total T=2", "speedup"],
                  rows))

    # ---- Fig. 5 ------------------------------------------------------------
    def fig5(self, plt):
        """The datasets run at once, one single-threaded process each (two
        for --mc_sharded ones): the success rates do not depend on timing,
        and every core is used."""
        results, procs = {}, []
        a = self.args
        for name in a.mc_datasets:
            methods = [m for m in a.mc_methods
                       if not (m == "cb-fcb" and name in a.mc_no_fcb)]
            shards = a.mc_shards if name in a.mc_sharded else 1
            paths = [self.mc_path(name, k) for k in range(shards)]
            if a.reuse and os.path.exists(paths[0]):
                old = self.merge_monte_carlo(name)
                # A stopped run leaves fewer graphs; the table says how many.
                if old and old["methods"] == methods:
                    log(f"  Monte Carlo {name}: reusing {old['graphs']} "
                        "graphs per level")
                    results[name] = old
                    continue
            log(f"  Monte Carlo {name}: {a.monte_carlo} graphs/level in "
                f"{shards} process(es), {','.join(methods)}")
            for k in range(len(paths), 64):  # stale shards of another run
                if os.path.exists(self.mc_path(name, k)):
                    os.remove(self.mc_path(name, k))
            for k, path in enumerate(paths):
                # Shard k draws its own graphs (seeds 1 + 100000 k + ...).
                cmd = [self.tool("benchmark", "cbpgo_monte_carlo"),
                       f"--input={self.dataset(name)}",
                       f"--graphs={-(-a.monte_carlo // shards)}",
                       f"--seed={1 + 100000 * k}", "--threads=1",
                       f"--methods={','.join(methods)}",
                       f"--max_seconds={60 * a.mc_max_minutes}",
                       f"--json={path}"]
                procs.append((name, subprocess.Popen(
                    cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                    text=True)))
        for name, proc in procs:
            _, err = proc.communicate()
            if proc.returncode != 0:
                log(f"  Monte Carlo {name} FAILED: {err[-1500:]}")
        for name in a.mc_datasets:
            if name not in results:
                merged = self.merge_monte_carlo(name)
                if merged:
                    results[name] = merged
        methods = [m for m in a.mc_methods
                   if any(m in r["methods"] for r in results.values())]
        rows = []
        for name, r in results.items():
            for level in r["levels"]:
                row = [name, level["rotation_noise"]]
                for m in methods:
                    if m not in r["methods"]:
                        row.append("not run")
                        continue
                    k = r["methods"].index(m)
                    t = statistics.mean(run_["results"][k]["seconds"]
                                        for run_ in level["runs"])
                    row.append(f"{level['success_rate'][k]:.2f} "
                               f"({fmt(t, 3)} s)")
                rows.append(row)
        no_fcb = [n for n in a.mc_no_fcb if n in results]
        self.md["fig5"] = (
            "## Fig. 5 — Monte Carlo success rate\n\n" + self.header() +
            f" (Monte Carlo: 1 thread per dataset, datasets in parallel); "
            "graphs per level: " + ", ".join(
                f"{n} {r['graphs']}" for n, r in results.items()) +
            "; translation noise 0.1 m; "
            "ground truth = the dataset's CB-MCB optimum; success = "
            "|f/f*−1| < 0.01 with f* the lower of VB from the truth and the "
            "best method. Cells: success rate (mean solve time, 1 thread)." +
            (f" CB-FCB not run on {', '.join(no_fcb)} (--mc_no_fcb: one "
             "CB-FCB solve there costs ~10x CB-MCB)." if no_fcb else "") +
            "\n\n" +
            table(["dataset", "rotation noise [rad]"] +
                  [LABELS[m] for m in methods], rows))
        if plt is None or not results:
            return
        fig, axes = plt.subplots(1, len(results), figsize=(5 * len(results),
                                                          3.8), squeeze=False)
        for ax, (name, r) in zip(axes.flat, results.items()):
            x = [lv["rotation_noise"] for lv in r["levels"]]
            for k, m in enumerate(r["methods"]):
                ax.plot(x, [lv["success_rate"][k] for lv in r["levels"]],
                        marker="o", color=COLORS.get(m), label=LABELS.get(m, m))
            ax.set_title(f"{name} ({r['graphs']} graphs/level)")
            ax.set_xlabel("rotation noise [rad]")
            ax.set_ylabel("success rate")
            ax.set_ylim(-0.05, 1.05)
            ax.legend(fontsize=7)
        fig.suptitle("Fig. 5 — " + self.header(), fontsize=9)
        fig.tight_layout()
        self.save(fig, plt, "fig5_monte_carlo.png", "Fig. 5: success rate")

    def mc_path(self, name, shard):
        suffix = f".shard{shard}" if shard else ""
        return os.path.join(self.raw, f"monte_carlo_{name}{suffix}.json")

    def merge_monte_carlo(self, name):
        """The graphs of every shard's --json, success rates recomputed."""
        merged = None
        for k in range(64):
            path = self.mc_path(name, k)
            if not os.path.exists(path):
                break
            with open(path) as f:
                r = json.load(f)
            if merged is None:
                merged = r
            elif r["methods"] == merged["methods"]:
                for lm, lr in zip(merged["levels"], r["levels"]):
                    lm["runs"] += lr["runs"]
        if merged is None:
            return None
        for level in merged["levels"]:
            runs = level["runs"]
            level["success_rate"] = [
                sum(run_["results"][k]["success"] for run_ in runs) /
                max(1, len(runs)) for k in range(len(merged["methods"]))]
        merged["graphs"] = min(len(lv["runs"]) for lv in merged["levels"])
        return merged

    # ---- Fig. 7 ------------------------------------------------------------
    def fig7(self, plt):
        a = self.args
        if a.sim == "full":  # every combination, one panel per pose count
            panels = [(f"{n} poses", [(n, c) for c in a.sim_ratios],
                       "cycle ratio") for n in a.sim_poses]
        else:  # two slices through the grid
            panels = [(f"cycle ratio {100 * a.sim_ratio:g}%",
                       [(n, a.sim_ratio) for n in a.sim_poses], "poses"),
                      (f"{a.sim_ratio_poses} poses",
                       [(a.sim_ratio_poses, c) for c in a.sim_ratios],
                       "cycle ratio")]
        cases = []
        for _, keys, _ in panels:
            cases += [k for k in keys if k not in cases]
        methods = [m for m in a.sim_methods]
        stats = {}
        sim_dir = os.path.join(self.raw, "sim")
        os.makedirs(sim_dir, exist_ok=True)
        for poses, ratio in cases:
            for seed in range(a.sim_repetitions):
                g2o = os.path.join(sim_dir, f"sim_{poses}_{ratio}_{seed}.g2o")
                run([self.tool("simulate", "cbpgo_simulate"), "--dimension=3",
                     f"--poses={poses}", f"--cycle_ratio={ratio}",
                     f"--seed={seed}", f"--output={g2o}"])
                for m in methods:
                    try:
                        r = self.run_cbpgo(f"sim_{poses}_{ratio}", m, seed,
                                           g2o=g2o)
                    except RuntimeError as e:
                        log(f"  sim {poses} {ratio} {m} FAILED: {e}")
                        continue
                    stats.setdefault((poses, ratio, m), []).append(r)
                os.remove(g2o)
            log(f"  simulated {poses} poses, cycle ratio {ratio}")
        rows = []
        for (poses, ratio, m), runs in stats.items():
            t = [r["solver_seconds"] for r in runs]
            rows.append([poses, f"{100 * ratio:g}%", LABELS[m],
                         fmt(statistics.mean(t)),
                         fmt(statistics.pstdev(t)),
                         fmt(statistics.mean(r["iterations"] for r in runs), 3),
                         f"{sum(r['converged'] for r in runs)}/{len(runs)}"])
        self.md["fig7"] = (
            "## Fig. 7 — simulated 3D graphs\n\n" + self.header() +
            f"; {a.sim_repetitions} graphs per case (cbpgo_simulate "
            "--dimension=3, noise 0.1 m / 0.01 rad); solver seconds.\n\n" +
            table(["poses", "cycle ratio", "method", "mean [s]", "std [s]",
                   "iterations", "converged"], rows))
        with open(os.path.join(self.raw, "fig7.json"), "w") as f:
            json.dump({f"{k[0]}_{k[1]}_{k[2]}": [
                {x: r[x] for x in ("wall", "solver_seconds", "iterations")}
                for r in v] for k, v in stats.items()}, f, indent=1)
        if plt is None:
            return
        fig, axes = plt.subplots(1, len(panels), squeeze=False,
                                 figsize=(6 * len(panels), 4))
        axes = list(axes.flat)
        width = 0.8 / len(methods)
        for ax, (title, keys, xlabel) in zip(axes, panels):
            for k, m in enumerate(methods):
                xs, means, stds, its = [], [], [], []
                for i, key in enumerate(keys):
                    runs = stats.get(key + (m,))
                    if not runs:
                        continue
                    t = [r["solver_seconds"] for r in runs]
                    xs.append(i + (k - (len(methods) - 1) / 2) * width)
                    means.append(statistics.mean(t))
                    stds.append(statistics.pstdev(t))
                    its.append(statistics.mean(r["iterations"] for r in runs))
                ax.bar(xs, means, width, yerr=stds, color=COLORS[m],
                       label=LABELS[m], capsize=2)
                for x, y, sd, it in zip(xs, means, stds, its):
                    ax.text(x, y + sd, f"{it:.0f}", ha="center", va="bottom",
                            fontsize=6)
            ax.set_xticks(range(len(keys)))
            ax.set_xticklabels([str(k[0]) if xlabel == "poses" else
                                f"{100 * k[1]:g}%" for k in keys])
            ax.set_xlabel(xlabel)
            ax.set_ylabel("solver time [s] (mean ± std; iterations on top)")
            ax.set_title(title)
        axes[0].legend(fontsize=7)
        fig.suptitle("Fig. 7 — " + self.header(), fontsize=9)
        fig.tight_layout()
        self.save(fig, plt, "fig7_simulated.png", "Fig. 7: time vs poses and "
                  "cycle ratio")

    # ---- driver ------------------------------------------------------------
    def write(self):
        started = self.args.started
        commit = source_commit()
        text = ["# cbpgo benchmarks\n",
                f"Run {started:%Y-%m-%d %H:%M} UTC at commit {commit}, "
                f"{(datetime.datetime.utcnow() - started).total_seconds() / 60:.1f}"
                f" min; command: `{self.args.command}`\n",
                self.header() + "\n"]
        for title, filename in sorted(self.figures, key=lambda f: f[1]):
            text.append(f"\n### {title}\n\n![{title}]({filename})\n")
        text += ["\n" + self.md[k] for k in SECTION_ORDER if k in self.md]
        path = os.path.join(self.out, "results.md")
        write_atomically(path, "\n".join(text))
        log(f"wrote {path}")


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    repo = os.path.dirname(os.path.dirname(here))
    p = parser(__doc__, repo)
    p.add_argument("--out", default=os.path.join(repo, "results"))
    p.add_argument("--quick", action="store_true",
                   help="smoke subset: tinyGrid3D + MIT, 1 repetition, Monte "
                   "Carlo 2 on tinyGrid3D, one small simulated case, no "
                   "stock Ceres build")
    p.add_argument("--datasets", default=",".join(ALL_DATASETS))
    p.add_argument("--methods", default=",".join(METHODS))
    p.add_argument("--e2e_sims", default="2d:100000:0.10,3d:50000:0.20",
                   help="simulated graphs of the end-to-end table, "
                   "DIMd:POSES:CYCLE_RATIO, comma-separated; none = no such "
                   "graph")
    p.add_argument("--e2e_sim_methods", default="ceres,vb-chord,cb-mcb,auto",
                   help="the methods run on them (each solve of the 50k 3D "
                   "graph takes 0.5-3 min, the stock example's longer)")
    p.add_argument("--e2e_sim_timeout", type=float, default=1200,
                   help="seconds before the stock example is stopped on a "
                   "simulated graph (its ratios are then bounds)")
    p.add_argument("--e2e_sim_repetitions", type=int, default=1,
                   help="runs per method on them (the datasets: "
                   "--repetitions)")
    p.add_argument("--repetitions", type=int, default=3)
    p.add_argument("--e2e_small_repetitions", type=int, default=21,
                   help="end-to-end runs per method on a graph whose first "
                   "runs all took under 0.1 s (default 21)")
    p.add_argument("--monte_carlo", type=int, default=20,
                   help="graphs per noise level (the paper: 100)")
    p.add_argument("--mc_datasets", default="manhattan,sphere2500")
    p.add_argument("--mc_methods", default="vb,vb-chord,cb-mcb,cb-mcb-chord,"
                   "cb-fcb,auto")
    p.add_argument("--mc_max_minutes", type=float, default=15,
                   help="stop each Monte Carlo after this (it then has fewer "
                   "graphs, the same at every level; the table says how many)"
                   "; 0 = no limit")
    p.add_argument("--mc_sharded", default="sphere2500",
                   help="datasets whose Monte Carlo runs in --mc_shards "
                   "processes (independent graphs, merged)")
    p.add_argument("--mc_shards", type=int, default=2)
    p.add_argument("--mc_no_fcb", default="sphere2500",
                   help="datasets whose Monte Carlo leaves CB-FCB out")
    p.add_argument("--reuse", action="store_true",
                   help="reuse Monte Carlo results in OUT/raw of the same size")
    p.add_argument("--sim", choices=["default", "full", "none"],
                   default="default", help="Fig. 7 grid; default = two "
                   "slices: 1k/4k/10k/30k poses at 10%% and 1..25%% at 4k; "
                   "full = every combination, 5 graphs per case: hours on 2 "
                   "cores (at 30k poses and 25%% the MCB alone takes ~2 min "
                   "per CB solve)")
    p.add_argument("--sim_repetitions", type=int, default=0,
                   help="graphs per Fig. 7 case (0: 2 for default, 5 for "
                   "full)")
    p.add_argument("--scaling_datasets", default="city10000,torus3D,"
                   "sphere2500,manhattan")
    p.add_argument("--no_stock_ceres", action="store_true")
    p.add_argument("--stock_dir", default=None,
                   help="where build_stock_ceres.sh works (BUILD/stock_ceres)")
    p.add_argument("--threads", type=int, default=0, help="0 = all cores")
    p.add_argument("--skip", default="", help="comma list of sections to "
                   "skip: table2,end_to_end,fig5,fig7,scaling")
    args = p.parse_args()
    args.command = " ".join([os.path.basename(sys.argv[0])] + sys.argv[1:])
    args.started = datetime.datetime.utcnow()
    if args.quick:
        args.datasets = "tinyGrid3D,MIT"
        args.repetitions = args.e2e_small_repetitions = 1
        args.monte_carlo = 2
        args.mc_datasets = "tinyGrid3D"
        args.no_stock_ceres = True
        args.scaling_datasets = "MIT"
        args.e2e_sims = "none"
    args.datasets = [d for d in args.datasets.split(",") if d]
    args.methods = [m for m in args.methods.split(",") if m]
    args.e2e_sims = [x for x in args.e2e_sims.split(",")
                     if x and x != "none"]
    args.e2e_sim_methods = [m for m in args.e2e_sim_methods.split(",") if m]
    args.mc_datasets = [d for d in args.mc_datasets.split(",") if d]
    args.mc_methods = [m for m in args.mc_methods.split(",") if m]
    args.mc_no_fcb = [d for d in args.mc_no_fcb.split(",") if d]
    args.mc_sharded = [d for d in args.mc_sharded.split(",") if d]
    args.scaling_datasets = [d for d in args.scaling_datasets.split(",") if d]
    for m in args.methods + args.e2e_sim_methods:
        if m not in METHODS:
            sys.exit(f"ERROR: unknown method {m}; known: {', '.join(METHODS)}")
    mc_known = [m for m in METHODS if m != "ceres"]
    for m in args.mc_methods:
        if m not in mc_known:
            sys.exit(f"ERROR: unknown Monte Carlo method {m}; known: "
                     f"{', '.join(mc_known)}")
    for d in set(args.datasets + args.mc_datasets + args.scaling_datasets):
        if not os.path.exists(os.path.join(args.data, d + ".g2o")):
            sys.exit(f"ERROR: dataset {d}.g2o not found in {args.data}")
    args.sim_methods = ["vb", "vb-chord", "cb-mcb", "cb-mcb-chord"]
    args.sim_ratio, args.sim_ratio_poses = 0.10, 4000
    if args.quick:
        args.sim_poses, args.sim_ratios, args.sim_repetitions = [300], [0.1], 1
        args.sim_ratio_poses = 300
    elif args.sim == "full":  # the paper's grid (it has 100 graphs per case)
        args.sim_poses = [1000, 4000, 10000, 30000]
        args.sim_ratios = [0.01, 0.05, 0.10, 0.15, 0.20, 0.25]
        args.sim_repetitions = args.sim_repetitions or 5
    else:
        args.sim_poses = [1000, 4000, 10000, 30000]
        args.sim_ratios = [0.01, 0.05, 0.10, 0.15, 0.20, 0.25]
        args.sim_repetitions = args.sim_repetitions or 2
    skip = set(args.skip.split(","))

    plt = None
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt  # noqa: F811
    except ImportError:
        log("matplotlib missing (apt-get install python3-matplotlib): "
            "tables only, no figures")

    bench = Bench(args)
    log(bench.header())
    if "ceres" in args.methods and not args.no_stock_ceres:
        stock_dir = args.stock_dir or os.path.join(args.build, "stock_ceres")
        log("building the stock Ceres examples (build_stock_ceres.sh)")
        proc = subprocess.run([os.path.join(here, "build_stock_ceres.sh"),
                               stock_dir], capture_output=True, text=True)
        if proc.returncode == 0:
            bench.stock_bin = proc.stdout.strip().splitlines()[-1]
        else:
            log("stock Ceres build failed; continuing without it:\n" +
                proc.stderr[-1500:])
    # Cheapest and most important first; results.md is rewritten after each.
    if "fig5" not in skip:
        log("Fig. 5")
        bench.fig5(plt)
        bench.write()
    if "end_to_end" not in skip:
        log("end to end")
        bench.end_to_end()
        bench.table3()
        if plt is not None:
            bench.fig6(plt)
        bench.write()
    if "table2" not in skip:
        log("Table II")
        bench.table2()
        bench.write()
    if "fig7" not in skip and args.sim != "none":
        log("Fig. 7")
        bench.fig7(plt)
        bench.write()
    if "scaling" not in skip:
        log("scaling")
        bench.scaling()
        bench.write()
    shutil.rmtree(os.path.join(bench.raw, "runs"), ignore_errors=True)


if __name__ == "__main__":
    main()
