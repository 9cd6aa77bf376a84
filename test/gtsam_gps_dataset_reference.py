"""Peer value for SolverPriorsTest.IntelWithGpsPriors* (not run by ctest).

GTSAM's optimum of intel with the test's GPS priors (GpsPriors: every 25th
pose, sigma 1 m, seed 14), written as g2o by cbpgo (WriteG2o with priors, e.g.
a 10-line program over ReadPoseGraph2d + GpsPriors + WriteG2o), solved with
BetweenFactorPose2 + PriorFactorPose2 and Levenberg-Marquardt from the file's
VERTEX poses; the poses go out in Ceres' format for cbpgo_objective, whose f
(edges and priors) is the value stored in the test.

  python3 test/gtsam_gps_dataset_reference.py intel_gps.g2o poses_gtsam.txt
  cbpgo_objective --input=intel_gps.g2o --poses=poses_gtsam.txt
"""
import sys

import gtsam
import numpy as np


def information(values):
    i = np.zeros((3, 3))
    i[np.triu_indices(3)] = values
    return i + np.triu(i, 1).T


graph = gtsam.NonlinearFactorGraph()
initial = gtsam.Values()
for line in open(sys.argv[1]):
    f = line.split()
    if not f:
        continue
    if f[0] == "VERTEX_SE2":
        initial.insert(int(f[1]), gtsam.Pose2(*map(float, f[2:5])))
    elif f[0] == "EDGE_SE2":
        noise = gtsam.noiseModel.Gaussian.Information(
            information(list(map(float, f[6:12]))))
        graph.add(gtsam.BetweenFactorPose2(int(f[1]), int(f[2]),
                                           gtsam.Pose2(*map(float, f[3:6])),
                                           noise))
    elif f[0] == "EDGE_SE2_PRIOR":
        noise = gtsam.noiseModel.Gaussian.Information(
            information(list(map(float, f[5:11]))))
        graph.add(gtsam.PriorFactorPose2(int(f[1]),
                                         gtsam.Pose2(*map(float, f[2:5])),
                                         noise))
params = gtsam.LevenbergMarquardtParams()
params.setRelativeErrorTol(1e-15)
params.setAbsoluteErrorTol(1e-16)
params.setMaxIterations(1000)
result = gtsam.LevenbergMarquardtOptimizer(graph, initial, params).optimize()
print("GTSAM error (f / 2):", graph.error(result))
with open(sys.argv[2], "w") as out:
    for key in sorted(result.keys()):
        p = result.atPose2(key)
        out.write("%d %.17g %.17g %.17g\n" % (key, p.x(), p.y(), p.theta()))
