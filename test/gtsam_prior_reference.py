"""Peer reference values for test/solver_priors_test.cc (not run by ctest).

Builds the small 2D and 3D graphs with priors of that test, solves them with
GTSAM (BetweenFactor + PriorFactor, Levenberg-Marquardt to convergence) and
prints the graphs and GTSAM's optimum as C++ initializers, with cbpgo's
objective f = sum r^T Omega r evaluated on GTSAM's poses. GTSAM's charts on
Pose2 / Pose3 are the exact Log (checked below), so its minimizer is that of
cbpgo's f; its Pose3 tangent is (rotation, translation), so the information
matrices are permuted into that order.

  /work/main/build/robust_venv/bin/python test/gtsam_prior_reference.py
"""
import gtsam
import numpy as np

rng = np.random.default_rng(14)


def spd(n, scale):
    a = rng.normal(size=(n, n))
    return scale * (a @ a.T / n + 0.5 * np.eye(n))


def fmt(values):
    return ", ".join("%.17g" % v for v in values)


def upper(m):
    n = m.shape[0]
    return [m[r, c] for r in range(n) for c in range(r, n)]


# --- 2D ---------------------------------------------------------------------
truth2 = [gtsam.Pose2(0, 0, 0)]
for step in [(1, 0, 0.4), (1, 0.1, 0.5), (0.9, -0.1, 0.6), (1.1, 0, 0.5),
             (1, 0.2, 0.4)]:
    truth2.append(truth2[-1].compose(gtsam.Pose2(*step)))
edges2 = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (2, 0), (1, 4), (5, 3)]
priors2 = [0, 3, 5]


def noisy2(z, sigma):
    return z.compose(gtsam.Pose2.Expmap(rng.normal(size=3) * sigma))


e2 = []
for i, j in edges2:
    z = noisy2(truth2[i].between(truth2[j]), np.array([0.05, 0.05, 0.03]))
    e2.append((i, j, z, spd(3, 50.0)))
p2 = []
for k, i in enumerate(priors2):
    z = noisy2(truth2[i], np.array([0.3, 0.3, 0.1]))
    info = spd(3, 5.0)
    if k == 2:  # GPS-like: almost no rotation information
        info = np.diag([4.0, 4.0, 1e-6])
    p2.append((i, z, info))

# --- 3D ---------------------------------------------------------------------
truth3 = [gtsam.Pose3()]
for _ in range(5):
    step = gtsam.Pose3.Expmap(np.concatenate([rng.normal(size=3) * 0.4,
                                              [1.0, 0.2, 0.1]]))
    truth3.append(truth3[-1].compose(step))
edges3 = [(0, 1), (1, 2), (2, 3), (3, 4), (4, 5), (3, 0), (1, 5), (4, 2)]
priors3 = [0, 2, 5]
perm = [3, 4, 5, 0, 1, 2]  # cbpgo (t, r) index of GTSAM's (r, t) index


def noisy3(z, sigma_t, sigma_r):
    xi = np.concatenate([rng.normal(size=3) * sigma_r,
                         rng.normal(size=3) * sigma_t])  # GTSAM order
    return z.compose(gtsam.Pose3.Expmap(xi))


def to_gtsam(info):  # cbpgo (t, r) information -> GTSAM (r, t)
    return info[np.ix_(perm, perm)]


e3 = []
for i, j in edges3:
    z = noisy3(truth3[i].between(truth3[j]), 0.05, 0.02)
    e3.append((i, j, z, spd(6, 40.0)))
p3 = []
for k, i in enumerate(priors3):
    z = noisy3(truth3[i], 0.3, 0.1)
    info = spd(6, 5.0)
    if k == 2:
        info = np.diag([4.0, 4.0, 4.0, 1e-6, 1e-6, 1e-6])
    p3.append((i, z, info))


def solve(poses, edges, priors, dim):
    graph = gtsam.NonlinearFactorGraph()
    for i, j, z, info in edges:
        model = gtsam.noiseModel.Gaussian.Information(
            info if dim == 2 else to_gtsam(info))
        factor = (gtsam.BetweenFactorPose2 if dim == 2 else
                  gtsam.BetweenFactorPose3)
        graph.add(factor(i, j, z, model))
    for i, z, info in priors:
        model = gtsam.noiseModel.Gaussian.Information(
            info if dim == 2 else to_gtsam(info))
        factor = gtsam.PriorFactorPose2 if dim == 2 else gtsam.PriorFactorPose3
        graph.add(factor(i, z, model))
    initial = gtsam.Values()
    for i, pose in enumerate(poses):
        initial.insert(i, pose)
    params = gtsam.LevenbergMarquardtParams()
    params.setRelativeErrorTol(1e-15)
    params.setAbsoluteErrorTol(1e-16)
    params.setMaxIterations(1000)
    result = gtsam.LevenbergMarquardtOptimizer(graph, initial, params).optimize()
    return graph, result


def cbpgo_f(result, edges, priors, dim, cls):
    f = 0.0
    for i, j, z, info in edges:
        r = cls.Logmap(z.between(result.atPose2(i).between(result.atPose2(j))
                                 if dim == 2 else
                                 result.atPose3(i).between(result.atPose3(j))))
        if dim == 3:
            r = np.concatenate([r[3:], r[:3]])
        f += r @ info @ r
    for i, z, info in priors:
        x = result.atPose2(i) if dim == 2 else result.atPose3(i)
        r = cls.Logmap(z.between(x))
        if dim == 3:
            r = np.concatenate([r[3:], r[:3]])
        f += r @ info @ r
    return f


# The charts are the exact Log.
a, b = gtsam.Pose2(0.3, -0.2, 0.7), gtsam.Pose2(1.5, 0.4, 2.5)
assert np.allclose(a.localCoordinates(b), gtsam.Pose2.Logmap(a.between(b)))
a3, b3 = truth3[1], truth3[4]
assert np.allclose(a3.localCoordinates(b3), gtsam.Pose3.Logmap(a3.between(b3)))

# Start: odometry composed from the first prior's measurement.
init2 = [p2[0][1]]
for i, j, z, _ in e2[:5]:
    init2.append(init2[-1].compose(z))
init3 = [p3[0][1]]
for i, j, z, _ in e3[:5]:
    init3.append(init3[-1].compose(z))

for dim, edges, priors, init, cls in [(2, e2, p2, init2, gtsam.Pose2),
                                      (3, e3, p3, init3, gtsam.Pose3)]:
    graph, result = solve(init, edges, priors, dim)
    f = cbpgo_f(result, edges, priors, dim, cls)
    print("// %dD: GTSAM error %.17g (x 2 = %.17g), cbpgo f on GTSAM's poses "
          "%.17g" % (dim, graph.error(result), 2 * graph.error(result), f))
    for i, j, z, info in edges:
        if dim == 2:
            print("  {%d, %d, {%s}, {%s}}," % (i, j, fmt([z.x(), z.y(), z.theta()]),
                                              fmt(upper(info))))
        else:
            q = z.rotation().toQuaternion()
            print("  {%d, %d, {%s}, {%s}}," % (
                i, j, fmt(list(z.translation()) + [q.x(), q.y(), q.z(), q.w()]),
                fmt(upper(info))))
    print("  // priors")
    for i, z, info in priors:
        if dim == 2:
            print("  {%d, {%s}, {%s}}," % (i, fmt([z.x(), z.y(), z.theta()]),
                                          fmt(upper(info))))
        else:
            q = z.rotation().toQuaternion()
            print("  {%d, {%s}, {%s}}," % (
                i, fmt(list(z.translation()) + [q.x(), q.y(), q.z(), q.w()]),
                fmt(upper(info))))
    print("  // GTSAM optimum")
    for i in range(len(init)):
        if dim == 2:
            x = result.atPose2(i)
            print("  {%d, {%s}}," % (i, fmt([x.x(), x.y(), x.theta()])))
        else:
            x = result.atPose3(i)
            q = x.rotation().toQuaternion()
            print("  {%d, {%s}}," % (i, fmt(list(x.translation()) +
                                            [q.x(), q.y(), q.z(), q.w()])))
