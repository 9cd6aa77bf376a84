#!/usr/bin/env python3
"""GTSAM's graduated non-convexity (GNC) as a peer for the robust benchmark
(run_robust_benchmark.py). Comparison only: GTSAM is never a dependency of the
cbpgo library or its tests.

  gtsam_gnc_peer.py --input=G.g2o --poses=OUT.txt --json=OUT.json [--loss=TLS]

Reads the g2o file with gtsam.readG2o (which converts g2o's information
ordering to GTSAM's tangent ordering), adds a prior on the first pose, and
runs GncLMOptimizer (Levenberg-Marquardt inside, TLS loss by default, inlier
threshold at chi-square probability 0.99) from the odometry initialization:
poses composed along the edges i -> i+1 (reversed edges inverted), whatever
VERTEX lines the file has. The odometry edges (|i - j| == 1) and the prior are
known inliers, as in the protocol of Suenderhauf & Protzel (false loop closures
only). Writes the poses in Ceres' format ("id x y yaw" / "id x y z qx qy qz
qw") for cbpgo_objective, and a JSON with the edges GNC rejected (weight <
0.5; 0-based edge indices in the file's edge-line order) and its times."""

import argparse
import collections
import json
import sys
import time


def gtsam_version():
    try:
        from importlib import metadata
        return metadata.version("gtsam")
    except Exception:  # not installed as a distribution (e.g. a source build)
        return "unknown"


def edge_lines(path):
    """(id_begin, id_end) of every EDGE line, in file order, and whether the
    file is 3D."""
    edges, is3d = [], False
    with open(path) as f:
        for line in f:
            t = line.split()
            if t and t[0].startswith("EDGE"):
                edges.append((int(t[1]), int(t[2])))
                is3d = is3d or "SE3" in t[0] or t[0].startswith("EDGE3")
    return edges, is3d


def odometry_initialization(gtsam, graph, edges, is3d):
    """Poses composed from the first vertex along odometry edges (|i-j| == 1)
    first; a vertex the odometry chain does not reach is reached through any
    other edge (breadth first), so the start is defined for every graph."""
    pose_type = gtsam.Pose3 if is3d else gtsam.Pose2
    adjacency = {}  # id -> list of (neighbour, measurement from id to it)
    for k, (i, j) in enumerate(edges):
        z = graph.at(k).measured()
        adjacency.setdefault(i, []).append((j, z, abs(i - j) == 1))
        adjacency.setdefault(j, []).append((i, z.inverse(), abs(i - j) == 1))
    ids = sorted(adjacency)
    poses = {ids[0]: pose_type()}

    def grow(odometry_only):
        queue = collections.deque(poses)
        while queue:
            v = queue.popleft()
            for w, z, is_odometry in adjacency[v]:
                if w not in poses and (is_odometry or not odometry_only):
                    poses[w] = poses[v].compose(z)
                    queue.append(w)

    grow(odometry_only=True)
    grow(odometry_only=False)
    for v in ids:  # a disconnected component starts at the identity
        if v not in poses:
            poses[v] = pose_type()
            grow(odometry_only=False)
    values = gtsam.Values()
    for v in ids:
        values.insert(v, poses[v])
    return values, ids


def write_poses(path, values, ids, is3d):
    with open(path, "w") as f:
        for v in ids:
            if is3d:
                p = values.atPose3(v)
                t, q = p.translation(), p.rotation().toQuaternion()
                f.write(f"{v} {t[0]:.17g} {t[1]:.17g} {t[2]:.17g} {q.x():.17g}"
                        f" {q.y():.17g} {q.z():.17g} {q.w():.17g}\n")
            else:
                p = values.atPose2(v)
                f.write(f"{v} {p.x():.17g} {p.y():.17g} {p.theta():.17g}\n")


def main():
    p = argparse.ArgumentParser(description=__doc__,
                                formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--input", required=True)
    p.add_argument("--poses", required=True, help="output poses (Ceres format)")
    p.add_argument("--json", required=True, help="output summary")
    p.add_argument("--loss", choices=["TLS", "GM"], default="TLS")
    p.add_argument("--inlier_probability", type=float, default=0.99)
    a = p.parse_args()
    start = time.monotonic()
    import gtsam

    edges, is3d = edge_lines(a.input)
    graph, _ = gtsam.readG2o(a.input, is3d)
    if graph.size() != len(edges):
        sys.exit(f"ERROR: readG2o read {graph.size()} factors, the file has "
                 f"{len(edges)} edge lines")
    for k, (i, j) in enumerate(edges):
        if list(graph.at(k).keys()) != [i, j]:
            sys.exit(f"ERROR: factor {k} joins {list(graph.at(k).keys())}, "
                     f"edge line {k} joins {[i, j]}")
    initial, ids = odometry_initialization(gtsam, graph, edges, is3d)
    dim = 6 if is3d else 3
    prior = (gtsam.PriorFactorPose3 if is3d else gtsam.PriorFactorPose2)(
        ids[0], initial.atPose3(ids[0]) if is3d else initial.atPose2(ids[0]),
        gtsam.noiseModel.Isotropic.Sigma(dim, 1e-4))
    graph.add(prior)
    known_inliers = [k for k, (i, j) in enumerate(edges) if abs(i - j) == 1]
    known_inliers.append(len(edges))  # the prior

    params = gtsam.GncLMParams(gtsam.LevenbergMarquardtParams())
    params.setLossType(getattr(gtsam.GncLossType, a.loss))
    params.setKnownInliers(known_inliers)
    optimizer = gtsam.GncLMOptimizer(graph, initial, params)
    optimizer.setInlierCostThresholdsAtProbability(a.inlier_probability)
    solve_start = time.monotonic()
    result = optimizer.optimize()
    solve_seconds = time.monotonic() - solve_start
    weights = [float(w) for w in optimizer.getWeights()]
    write_poses(a.poses, result, ids, is3d)
    rejected = [k for k in range(len(edges)) if weights[k] < 0.5]
    # GTSAM's error is 1/2 sum r^T Omega r; cbpgo's f has no 1/2.
    graph_without_prior = gtsam.NonlinearFactorGraph()
    for k in range(len(edges)):
        graph_without_prior.add(graph.at(k))
    summary = {
        "method": f"gtsam-gnc-{a.loss.lower()}",
        "dimension": 3 if is3d else 2,
        "vertices": len(ids), "edges": len(edges),
        "known_inliers": len(known_inliers) - 1,
        "rejected_edges": rejected,
        "initial_cost": 2.0 * graph_without_prior.error(initial),
        "final_cost": 2.0 * graph_without_prior.error(result),
        "seconds": {"total": time.monotonic() - start,
                    "optimize": solve_seconds},
        "gtsam_version": gtsam_version(),
    }
    with open(a.json, "w") as f:
        json.dump(summary, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
