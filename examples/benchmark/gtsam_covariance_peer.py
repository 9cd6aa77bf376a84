#!/usr/bin/env python3
"""Peer reference for cbpgo's marginal covariances: GTSAM 4.3's Marginals.

Not run by ctest; its printout was pasted once into
test/ceres_adapter/marginal_covariance_test.cc (kGtsam* constants). GTSAM is a
peer for comparison only, never a dependency of cbpgo.

    /work/main/build/robust_venv/bin/python \
        examples/benchmark/gtsam_covariance_peer.py [DATA_DIR]

For each graph: BetweenFactor per edge with the g2o information (Pose3:
permuted to GTSAM's rotation-first tangent), a prior of sigma 1e-9 on the
anchor (the smallest id, which cbpgo holds fixed), Levenberg-Marquardt from
the odometry to its optimum, then Marginals. GTSAM's BetweenFactor error is
Local(Z, T_i^-1 T_j) = Log(Z^-1 T_i^-1 T_j) and its Pose2/Pose3 charts are
right perturbations T * Exp(xi) to first order, so the marginal covariance is
cbpgo's after permuting the Pose3 blocks back to translation first.
"""
import math
import sys

import gtsam
import numpy as np

# The small graphs, also in the test (same text).
SMALL_2D = """\
EDGE_SE2 3 4 1.02 0.01 1.5808 100 5 0 100 0 1000
EDGE_SE2 4 5 0.98 -0.02 1.5508 100 0 0 80 -3 900
EDGE_SE2 6 5 -1.0 0.03 -1.5608 120 0 0 100 0 1000
EDGE_SE2 6 3 1.01 0.0 1.5708 100 0 0 100 0 1000
EDGE_SE2 3 5 1.0 1.02 3.1316 50 0 2 50 0 500
EDGE_SE2 5 7 1.0 0.0 0.1 100 0 0 100 0 1000
"""

SMALL_3D = """\
EDGE_SE3:QUAT 0 1 1.0 0.02 -0.01 0.01 0.0 0.7 0.714 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 400 0 0 400 0 400
EDGE_SE3:QUAT 1 2 1.0 -0.03 0.02 0.0 0.02 0.7 0.714 100 2 0 0 0 0 100 0 0 0 0 100 0 0 0 400 0 0 400 0 400
EDGE_SE3:QUAT 2 3 0.98 0.01 0.0 0.0 0.0 0.71 0.704 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 400 10 0 400 0 400
EDGE_SE3:QUAT 3 0 1.01 0.0 0.03 0.01 0.01 0.7 0.714 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 400 0 0 400 0 400
EDGE_SE3:QUAT 0 2 1.0 1.0 0.0 0.0 0.0 1.0 0.01 50 0 0 0 0 0 50 0 0 0 0 50 0 0 0 200 0 0 200 0 200
EDGE_SE3:QUAT 3 4 0.5 0.0 0.5 0.1 0.0 0.0 0.995 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 400 0 0 400 0 400
"""


def upper_to_matrix(values, n):
    m = np.zeros((n, n))
    k = 0
    for r in range(n):
        for c in range(r, n):
            m[r, c] = m[c, r] = values[k]
            k += 1
    return m


def parse(text):
    """(dimension, [(i, j, measurement, information in cbpgo order)])."""
    edges = []
    dimension = 0
    for line in text.splitlines():
        f = line.split()
        if not f:
            continue
        if f[0] == "EDGE_SE2":
            dimension = 2
            i, j = int(f[1]), int(f[2])
            x, y, th = map(float, f[3:6])
            edges.append((i, j, gtsam.Pose2(x, y, th),
                          upper_to_matrix(list(map(float, f[6:12])), 3)))
        elif f[0] == "EDGE_SE3:QUAT":
            dimension = 3
            i, j = int(f[1]), int(f[2])
            x, y, z, qx, qy, qz, qw = map(float, f[3:10])
            norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
            rotation = gtsam.Rot3.Quaternion(qw / norm, qx / norm, qy / norm,
                                             qz / norm)
            edges.append((i, j, gtsam.Pose3(rotation, gtsam.Point3(x, y, z)),
                          upper_to_matrix(list(map(float, f[10:31])), 6)))
    return dimension, edges


# cbpgo (translation, rotation) -> GTSAM Pose3 (rotation, translation).
PERMUTATION = np.array([3, 4, 5, 0, 1, 2])


def marginals(text, ids):
    dimension, edges = parse(text)
    graph = gtsam.NonlinearFactorGraph()
    for i, j, z, information in edges:
        if dimension == 3:
            information = information[np.ix_(PERMUTATION, PERMUTATION)]
            factor = gtsam.BetweenFactorPose3
        else:
            factor = gtsam.BetweenFactorPose2
        graph.add(factor(i, j, z, gtsam.noiseModel.Gaussian.Information(
            information)))
    anchor = min(min(i, j) for i, j, _, _ in edges)
    size = 6 if dimension == 3 else 3
    identity = gtsam.Pose3() if dimension == 3 else gtsam.Pose2()
    prior = gtsam.PriorFactorPose3 if dimension == 3 else gtsam.PriorFactorPose2
    graph.add(prior(anchor, identity,
                    gtsam.noiseModel.Isotropic.Sigma(size, 1e-9)))
    # Initial values: compose the edges breadth-first from the anchor.
    initial = gtsam.Values()
    poses = {anchor: identity}
    changed = True
    while changed:
        changed = False
        for i, j, z, _ in edges:
            if i in poses and j not in poses:
                poses[j] = poses[i].compose(z)
                changed = True
            elif j in poses and i not in poses:
                poses[i] = poses[j].compose(z.inverse())
                changed = True
    for key, pose in poses.items():
        initial.insert(key, pose)
    params = gtsam.LevenbergMarquardtParams()
    params.setRelativeErrorTol(1e-14)
    params.setAbsoluteErrorTol(1e-14)
    params.setMaxIterations(200)
    result = gtsam.LevenbergMarquardtOptimizer(graph, initial,
                                               params).optimize()
    # Without the prior: 2 x GTSAM's error is cbpgo's f.
    f = 2 * (graph.error(result) - graph.at(graph.size() - 1).error(result))
    m = gtsam.Marginals(graph, result)
    out = {}
    for key in ids:
        c = m.marginalCovariance(key)
        if dimension == 3:
            inverse = np.argsort(PERMUTATION)
            c = c[np.ix_(inverse, inverse)]
        out[key] = c
    return f, out


def show(name, text, ids):
    f, covariances = marginals(text, ids)
    print("// %s: f = %.10g" % (name, f))
    for key, c in covariances.items():
        values = ", ".join("%.12e" % v for v in c.flatten())
        print("{%d, {%s}}," % (key, values))


def main():
    data = sys.argv[1] if len(sys.argv) > 1 else "../shared/datasets"
    show("small 2D", SMALL_2D, [4, 5, 6, 7])
    show("small 3D", SMALL_3D, [1, 2, 3, 4])
    with open(data + "/intel.g2o") as f:
        show("intel", f.read(), [1, 500, 1727])
    with open(data + "/sphere2500.g2o") as f:
        show("sphere2500", f.read(), [1, 1250, 2499])


if __name__ == "__main__":
    main()
