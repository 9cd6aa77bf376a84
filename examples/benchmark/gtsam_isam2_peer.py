#!/usr/bin/env python3
"""Peer for cbpgo_incremental: GTSAM 4.3's iSAM2 on the same replay.

GTSAM is a peer for comparison only, never a dependency of cbpgo. Run it
with a Python that has gtsam (e.g. a benchmark venv):

    PYTHON examples/benchmark/gtsam_isam2_peer.py --input=FILE.g2o [--json=OUT]

The replay is cbpgo_incremental's (cbpgo/incremental/arrival_order.h):
vertices in increasing id, each edge with the later of its two vertices (file
order among those), one iSAM2 update per arrival, then only the newest pose
is read (calculateEstimate(key)). The new pose's initial value is the
current estimate of its other endpoint composed with the measurement; the
first vertex gets a prior of sigma 1e-3 (cbpgo holds it fixed; 1e-6 made
iSAM2 report an indeterminate system on MIT). Default
ISAM2Params (Gauss-Newton, relinearize threshold 0.1, every 10 updates).
Timed: the updates and the newest-pose reads. Final f = 2 x GTSAM's error
of the final full estimate without the prior (REFERENCE.md: f equals twice
GTSAM's error for BetweenFactor graphs).
"""
import argparse
import json
import math
import os
import sys
import time

import gtsam
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from gtsam_covariance_peer import upper_to_matrix  # noqa: E402


def read_g2o(path):
    """(dimension, poses {id: value}, edges [(i, j, measurement, info)])."""
    poses, edges, dimension = {}, [], 0
    for line in open(path):
        f = line.split()
        if not f or f[0].startswith('#'):
            continue
        if f[0] == 'VERTEX_SE2':
            dimension = 2
            poses[int(f[1])] = gtsam.Pose2(*map(float, f[2:5]))
        elif f[0] == 'VERTEX_SE3:QUAT':
            dimension = 3
            x, y, z, qx, qy, qz, qw = map(float, f[2:9])
            poses[int(f[1])] = gtsam.Pose3(gtsam.Rot3.Quaternion(qw, qx, qy, qz),
                                           gtsam.Point3(x, y, z))
        elif f[0] == 'EDGE_SE2':
            dimension = 2
            i, j = int(f[1]), int(f[2])
            z = gtsam.Pose2(*map(float, f[3:6]))
            edges.append((i, j, z, upper_to_matrix(list(map(float, f[6:12])), 3)))
        elif f[0] == 'EDGE_SE3:QUAT':
            dimension = 3
            i, j = int(f[1]), int(f[2])
            x, y, z, qx, qy, qz, qw = map(float, f[3:10])
            t = gtsam.Pose3(gtsam.Rot3.Quaternion(qw, qx, qy, qz),
                            gtsam.Point3(x, y, z))
            info = upper_to_matrix(list(map(float, f[10:31])), 6)
            # g2o orders the tangent (translation, rotation); Pose3's is
            # (rotation, translation).
            p = [3, 4, 5, 0, 1, 2]
            edges.append((i, j, t, info[np.ix_(p, p)]))
    return dimension, poses, edges


def quantile(values, q):
    if not values:
        return 0.0
    s = sorted(values)
    rank = max(1, math.ceil(q * len(s)))
    return s[min(len(s), rank) - 1]


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument('--input', required=True)
    parser.add_argument('--json', default='')
    args = parser.parse_args()
    dimension, file_poses, edges = read_g2o(args.input)
    Pose = gtsam.Pose2 if dimension == 2 else gtsam.Pose3
    Between = (gtsam.BetweenFactorPose2 if dimension == 2
               else gtsam.BetweenFactorPose3)
    Prior = gtsam.PriorFactorPose2 if dimension == 2 else gtsam.PriorFactorPose3
    size = 3 if dimension == 2 else 6

    ids = sorted({i for e in edges for i in e[:2]})
    arriving = {i: [] for i in ids}
    for k, (i, j, _, _) in enumerate(edges):
        arriving[max(i, j)].append(k)
    factors = [Between(i, j, z, gtsam.noiseModel.Gaussian.Information(info))
               for (i, j, z, info) in edges]

    isam = gtsam.ISAM2(gtsam.ISAM2Params())
    estimate_of = (isam.calculateEstimatePose2 if dimension == 2
                   else isam.calculateEstimatePose3)
    anchor = ids[0]
    anchor_pose = file_poses.get(anchor, Pose())
    known = {anchor: anchor_pose}  # initial guesses of the vertices added
    latencies = []
    start = time.perf_counter()
    for step, vertex in enumerate(ids):
        t0 = time.perf_counter()
        graph = gtsam.NonlinearFactorGraph()
        values = gtsam.Values()
        if step == 0:
            graph.add(Prior(anchor, anchor_pose,
                            gtsam.noiseModel.Isotropic.Sigma(size, 1e-3)))
            values.insert(anchor, anchor_pose)
        for k in arriving[vertex]:
            i, j, z, _ = edges[k]
            graph.add(factors[k])
            for new, old, forward in ((j, i, True), (i, j, False)):
                if new not in known and old in known:
                    base = (estimate_of(old) if isam.valueExists(old)
                            else known[old])
                    guess = base.compose(z if forward else z.inverse())
                    known[new] = guess
                    values.insert(new, guess)
        try:
            isam.update(graph, values)
        except RuntimeError as error:
            # MIT: "Indeterminate linear system detected while working near
            # variable 165" at its first loop closure (224 -> 165), with the
            # default parameters and with Dogleg alike.
            message = str(error).strip().splitlines()
            result = {'input': args.input, 'mode': 'gtsam_isam2',
                      'failed_at_step': step + 1,
                      'error': ' '.join(message[:2])}
            print('%s: iSAM2 failed at update %d: %s' % (
                args.input, step + 1, result['error']))
            if args.json:
                with open(args.json, 'w') as out:
                    json.dump(result, out)
            return
        if isam.valueExists(vertex):
            estimate_of(vertex)  # the newest pose, what a robot reads
        latencies.append(time.perf_counter() - t0)
    total = time.perf_counter() - start

    estimate = isam.calculateEstimate()
    full = gtsam.NonlinearFactorGraph()
    for factor in factors:
        full.add(factor)
    f = 2.0 * full.error(estimate)
    result = {
        'input': args.input, 'mode': 'gtsam_isam2', 'steps': len(ids),
        'total_seconds': total,
        'latency_seconds': {'median': quantile(latencies, 0.5),
                            'p99': quantile(latencies, 0.99),
                            'max': quantile(latencies, 1.0)},
        'final_cost': f, 'step_latencies': latencies,
    }
    print('%s: iSAM2 %d updates, total %.4f s, median %.3e s, p99 %.3e s, '
          'max %.3e s, final f %.10e' % (
              args.input, len(ids), total, result['latency_seconds']['median'],
              result['latency_seconds']['p99'],
              result['latency_seconds']['max'], f))
    if args.json:
        with open(args.json, 'w') as out:
            json.dump(result, out)


if __name__ == '__main__':
    main()
