#include "cbpgo/ceres_adapter/marginal_covariance.h"

#include <cmath>
#include <string>
#include <type_traits>
#include <vector>

#include "Eigen/Dense"
#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

// The small graphs of examples/benchmark/gtsam_covariance_peer.py (same text):
// ids not starting at 0, a reversed edge, a parallel pair of paths, a dangling
// vertex, correlated information, rotations near pi.
const char kSmall2d[] =
    "EDGE_SE2 3 4 1.02 0.01 1.5808 100 5 0 100 0 1000\n"
    "EDGE_SE2 4 5 0.98 -0.02 1.5508 100 0 0 80 -3 900\n"
    "EDGE_SE2 6 5 -1.0 0.03 -1.5608 120 0 0 100 0 1000\n"
    "EDGE_SE2 6 3 1.01 0.0 1.5708 100 0 0 100 0 1000\n"
    "EDGE_SE2 3 5 1.0 1.02 3.1316 50 0 2 50 0 500\n"
    "EDGE_SE2 5 7 1.0 0.0 0.1 100 0 0 100 0 1000\n";
const char kSmall3d[] =
    "EDGE_SE3:QUAT 0 1 1.0 0.02 -0.01 0.01 0.0 0.7 0.714 100 0 0 0 0 0 100 0 "
    "0 0 0 100 0 0 0 400 0 0 400 0 400\n"
    "EDGE_SE3:QUAT 1 2 1.0 -0.03 0.02 0.0 0.02 0.7 0.714 100 2 0 0 0 0 100 0 "
    "0 0 0 100 0 0 0 400 0 0 400 0 400\n"
    "EDGE_SE3:QUAT 2 3 0.98 0.01 0.0 0.0 0.0 0.71 0.704 100 0 0 0 0 0 100 0 0 "
    "0 0 100 0 0 0 400 10 0 400 0 400\n"
    "EDGE_SE3:QUAT 3 0 1.01 0.0 0.03 0.01 0.01 0.7 0.714 100 0 0 0 0 0 100 0 "
    "0 0 0 100 0 0 0 400 0 0 400 0 400\n"
    "EDGE_SE3:QUAT 0 2 1.0 1.0 0.0 0.0 0.0 1.0 0.01 50 0 0 0 0 0 50 0 0 0 0 "
    "50 0 0 0 200 0 0 200 0 200\n"
    "EDGE_SE3:QUAT 3 4 0.5 0.0 0.5 0.1 0.0 0.0 0.995 100 0 0 0 0 0 100 0 0 0 "
    "0 100 0 0 0 400 0 0 400 0 400\n";

template <int kDim>
struct Reference {
  int id;
  double values[kDim * kDim];  // row-major, cbpgo's tangent order
};

// GTSAM 4.3 Marginals (examples/benchmark/gtsam_covariance_peer.py, run once
// with /work/main/build/robust_venv/bin/python; Pose3 blocks permuted back to
// translation first): BetweenFactors with the g2o information, a prior of
// sigma 1e-9 on the anchor, at GTSAM's Levenberg-Marquardt optimum (f equal
// to cbpgo's to 1e-10: 63.71697385, 0.5956330024, intel 45.00423309,
// sphere2500 1351.401926).
const std::vector<Reference<3>> kGtsamSmall2d = {
    {4, {6.933941555461e-03, -2.265689327708e-04, -2.079873737834e-06, -2.265689327708e-04, 6.718991135625e-03, -1.750547457881e-04, -2.079873737834e-06, -1.750547457881e-04, 6.611303905587e-04}},
    {5, {6.866287266043e-03, 2.054711241006e-05, 3.219173539204e-04, 2.054711241006e-05, 6.935798506186e-03, -9.162269187309e-07, 3.219173539204e-04, -9.162269187309e-07, 6.706098922421e-04}},
    {6, {6.737186187908e-03, -1.935313294617e-05, -6.551186583418e-07, -1.935313294617e-05, 6.586697253507e-03, -2.245018076756e-04, -6.551186583418e-07, -2.245018076756e-04, 6.352624452032e-04}},
    {7, {1.694168276234e-02, 4.089756363990e-04, 3.871669147421e-04, 4.089756363990e-04, 1.752918044829e-02, 6.342098771373e-04, 3.871669147421e-04, 6.342098771373e-04, 1.670609892242e-03}},
};
const std::vector<Reference<6>> kGtsamSmall3d = {
    {1, {6.708780990248e-03, 5.857619756403e-06, -2.918480600017e-06, 1.129801209617e-07, -1.154203406126e-05, 1.114570029878e-04, 5.857619756403e-06, 6.842204981994e-03, -5.780903685131e-07, 1.196550129471e-05, 1.523753445666e-07, -4.594528930476e-04, -2.918480600017e-06, -5.780903685131e-07, 6.879014127947e-03, -1.040533764606e-04, 4.593365969545e-04, -2.078259004423e-07, 1.129801209617e-07, 1.196550129471e-05, -1.040533764606e-04, 1.646541107116e-03, 7.384989652546e-06, 1.411693558582e-07, -1.154203406126e-05, 1.523753445666e-07, 4.593365969545e-04, 7.384989652546e-06, 1.596567588559e-03, -1.583010951527e-07, 1.114570029878e-04, -4.594528930476e-04, -2.078259004423e-07, 1.411693558582e-07, -1.583010951527e-07, 1.576503487113e-03}},
    {2, {7.112935368416e-03, -1.909472880667e-04, 6.546121252711e-07, 1.592248148903e-07, 2.602132662995e-06, 5.190765935840e-04, -1.909472880667e-04, 6.833433636012e-03, 3.339657442647e-06, -2.974279785915e-06, 7.176212981868e-07, -5.093018509511e-04, 6.546121252711e-07, 3.339657442647e-06, 7.278693944047e-03, -5.356837568443e-04, 5.005821084313e-04, -8.520118494904e-07, 1.592248148903e-07, -2.974279785915e-06, -5.356837568443e-04, 1.644533976373e-03, 2.881056628862e-05, 2.120917785733e-07, 2.602132662995e-06, 7.176212981868e-07, 5.005821084313e-04, 2.881056628862e-05, 1.585083067394e-03, -2.644931470815e-07, 5.190765935840e-04, -5.093018509511e-04, -8.520118494904e-07, 2.120917785733e-07, -2.644931470815e-07, 1.560842252214e-03}},
    {3, {6.834489396448e-03, -2.030373217826e-04, -2.084090848975e-05, 8.869688222146e-07, -2.962012467664e-05, 2.462190209205e-04, -2.030373217826e-04, 7.517566923055e-03, -6.352452675564e-06, 3.002785165483e-05, -6.489565090287e-07, -1.128397583597e-03, -2.084090848975e-05, -6.352452675564e-06, 7.729364000062e-03, -2.832677489612e-04, 1.169294072426e-03, -2.016988950818e-07, 8.869688222146e-07, 3.002785165483e-05, -2.832677489612e-04, 1.645741919331e-03, -4.410978341192e-05, 5.195853333316e-07, -2.962012467664e-05, -6.489565090287e-07, 1.169294072426e-03, -4.410978341192e-05, 1.596951479838e-03, -3.312855763335e-07, 2.462190209205e-04, -1.128397583597e-03, -2.016988950818e-07, 5.195853333316e-07, -3.312855763335e-07, 1.573028476549e-03}},
    {4, {1.720410714173e-02, -3.266076809769e-05, 1.896709751399e-04, -2.116792288375e-05, 8.024422855192e-04, 8.813399112112e-05, -3.266076809769e-05, 1.720406789987e-02, 7.486040793745e-05, -8.287121044113e-04, 2.598986934332e-05, -3.474278594653e-04, 1.896709751399e-04, 7.486040793745e-05, 1.691881419184e-02, -9.826859396325e-05, 3.655336110309e-04, -4.785633041476e-06, -2.116792288375e-05, -8.287121044113e-04, -9.826859396325e-05, 4.145741919331e-03, -4.312421490156e-05, 9.286821344737e-06, 8.024422855192e-04, 2.598986934332e-05, 3.655336110309e-04, -4.312421490156e-05, 4.095874940890e-03, -4.970398255982e-06, 8.813399112112e-05, -3.474278594653e-04, -4.785633041476e-06, 9.286821344737e-06, -4.970398255982e-06, 4.074105015497e-03}},
};
const std::vector<Reference<3>> kGtsamIntel = {
    {1, {8.704699296717e-03, 1.798868463010e-04, 1.261217753276e-04, 1.798868463010e-04, 5.146341623889e-03, -4.241244546694e-03, 1.261217753276e-04, -4.241244546694e-03, 7.956025670288e-03}},
    {500, {3.235742533451e-01, -2.965139364766e-01, 6.151469639346e-02, -2.965139364766e-01, 3.977333934811e+00, -7.769552893535e-01, 6.151469639346e-02, -7.769552893535e-01, 1.785941928301e-01}},
    {1727, {3.557261587415e+00, -1.058737415654e+00, -5.087985638887e-01, -1.058737415654e+00, 3.362829963905e+00, -2.815009905307e-01, -5.087985638887e-01, -2.815009905307e-01, 3.910484959860e-01}},
};
const std::vector<Reference<6>> kGtsamSphere2500 = {
    {1, {7.437202622817e-02, -9.533158188812e-04, -7.434760602805e-06, 2.209829829642e-05, 1.687232636363e-04, -4.793337120884e-03, -9.533158188812e-04, 6.971743114746e-02, -1.411549044412e-04, -1.243815354482e-04, -7.461195682466e-06, 1.022806002089e-03, -7.434760602805e-06, -1.411549044412e-04, 7.101067918525e-02, 1.435266805239e-03, -2.849325165353e-04, -1.140956862316e-05, 2.209829829642e-05, -1.243815354482e-04, 1.435266805239e-03, 1.627929535858e-03, 1.324600354369e-05, -2.138844947811e-05, 1.687232636363e-04, -7.461195682466e-06, -2.849325165353e-04, 1.324600354369e-05, 1.717503714216e-03, -3.553053138581e-05, -4.793337120884e-03, 1.022806002089e-03, -1.140956862316e-05, -2.138844947811e-05, -3.553053138581e-05, 5.687412725772e-03}},
    {1250, {2.606085769658e+01, -3.878980428002e-02, 2.448447417810e-01, -2.155704548389e-03, 3.848527625259e-01, 1.691446478577e-01, -3.878980428002e-02, 5.885781759997e+00, 6.203175216674e+00, -1.272614930049e-01, -3.906290022264e-04, -3.581952102005e-03, 2.448447417810e-01, 6.203175216674e+00, 7.335019296532e+00, -1.424625641135e-01, 5.345429515173e-03, 1.979849098755e-03, -2.155704548389e-03, -1.272614930049e-01, -1.424625641135e-01, 4.108328563767e-03, -4.482697497360e-07, -1.050141739350e-04, 3.848527625259e-01, -3.906290022264e-04, 5.345429515173e-03, -4.482697497360e-07, 9.013699421455e-03, 3.817523413625e-04, 1.691446478577e-01, -3.581952102005e-03, 1.979849098755e-03, -1.050141739350e-04, 3.817523413625e-04, 4.999487834955e-03}},
    {2499, {3.150577317262e+01, 4.591191052746e-02, 5.759158153134e-01, -6.598486229415e-04, 3.136664424226e-01, 1.576138755131e-02, 4.591191052746e-02, 2.898766794638e+01, 2.618730490849e+00, -2.895984288747e-01, 1.450804424210e-03, -5.386169862000e-03, 5.759158153134e-01, 2.618730490849e+00, 9.486441264089e-01, -3.726025433771e-02, 5.327836831113e-03, -1.560964130492e-03, -6.598486229415e-04, -2.895984288747e-01, -3.726025433771e-02, 6.082842229008e-03, -7.110035631967e-06, -5.209273031469e-05, 3.136664424226e-01, 1.450804424210e-03, 5.327836831113e-03, -7.110035631967e-06, 6.356853371696e-03, -3.104665109129e-04, 1.576138755131e-02, -5.386169862000e-03, -1.560964130492e-03, -5.209273031469e-05, -3.104665109129e-04, 1.806048191259e-02}},
};

// The dense numeric reference: H = sum_k J_k^T Omega_k J_k with J_k the
// central-difference Jacobian of r_k = Log(Z_k^-1 T_i^-1 T_j) in the right
// perturbations T * Exp(dx) of every non-anchor pose, then H^-1.
template <typename Traits>
Eigen::MatrixXd NumericCovariance(const typename Traits::Constraints& edges,
                                  const typename Traits::Poses& poses,
                                  int anchor, std::vector<int>* order) {
  constexpr int kDim = Traits::kTangentSize;
  using Group = typename Traits::Group;
  using Tangent = Eigen::Matrix<double, kDim, 1>;
  order->clear();
  for (const auto& [id, pose] : poses) {
    if (id != anchor) order->push_back(id);
  }
  const int n = static_cast<int>(order->size());
  auto index = [&](int id) {
    for (int i = 0; i < n; ++i) {
      if ((*order)[i] == id) return i;
    }
    return -1;
  };
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(kDim * n, kDim * n);
  const double step = 1e-6;
  for (const auto& c : edges) {
    const Group z = Traits::Measurement(c);
    const Group ti = Traits::ToGroup(poses.at(c.id_begin));
    const Group tj = Traits::ToGroup(poses.at(c.id_end));
    Eigen::Matrix<double, kDim, Eigen::Dynamic> j =
        Eigen::Matrix<double, kDim, Eigen::Dynamic>::Zero(kDim, kDim * n);
    for (const int side : {0, 1}) {
      const int v = index(side == 0 ? c.id_begin : c.id_end);
      if (v < 0) continue;
      for (int d = 0; d < kDim; ++d) {
        Tangent delta = Tangent::Zero();
        delta(d) = step;
        auto residual = [&](double sign) {
          const Group e = Group::Exp(sign * delta);
          const Group a = side == 0 ? ti * e : ti;
          const Group b = side == 1 ? tj * e : tj;
          return Tangent((z.Inverse() * a.Inverse() * b).Log());
        };
        j.col(kDim * v + d) += (residual(1) - residual(-1)) / (2 * step);
      }
    }
    h += j.transpose() * c.information * j;
  }
  return h.inverse();
}

template <typename Graph>
Graph ReadGraph(const std::string& text, int dimension) {
  PoseGraphFile file;
  std::string error;
  EXPECT_TRUE(ReadPoseGraphFromString(text, "graph", &file, &error)) << error;
  EXPECT_EQ(file.dimension, dimension);
  if constexpr (std::is_same_v<Graph, PoseGraph2d>) {
    return file.graph2d;
  } else {
    return file.graph3d;
  }
}

template <typename Poses, typename Constraints>
Poses SolveGraph(const Constraints& constraints, Method method) {
  SolverOptions options;
  options.method = method;
  options.step_tolerance = 1e-9;
  options.constraint_tolerance = 1e-9;
  options.max_num_iterations = 100;
  Poses poses;
  SolverSummary summary;
  EXPECT_TRUE(Solve(options, constraints, &poses, &summary)) << summary.message;
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.message;
  return poses;
}

// Relative agreement of two covariance blocks: |A - B| <= tol |B| (max norm).
template <typename Matrix>
void ExpectClose(const Matrix& actual, const Matrix& expected, double tolerance,
                 const std::string& what) {
  const double scale = expected.cwiseAbs().maxCoeff();
  EXPECT_LE((actual - expected).cwiseAbs().maxCoeff(), tolerance * scale)
      << what << "\nactual\n"
      << actual << "\nexpected\n"
      << expected;
}

template <typename Traits, typename Graph, typename Covariances, int kDim>
void CheckAgainstReferences(const Graph& graph,
                            const std::vector<Reference<kDim>>& gtsam,
                            bool numeric, double gtsam_tolerance,
                            const std::vector<Method>& methods = {
                                Method::kVertexBased,
                                Method::kCycleBasedMinimumBasis,
                                Method::kCycleBasedFundamentalBasis}) {
  using Poses = typename Traits::Poses;
  using Matrix = Eigen::Matrix<double, kDim, kDim>;
  for (const Method method : methods) {
    SCOPED_TRACE(MethodToString(method));
    const Poses poses = SolveGraph<Poses>(graph.constraints, method);
    std::vector<int> ids;
    for (const auto& reference : gtsam) ids.push_back(reference.id);
    Covariances covariances;
    CovarianceSummary summary;
    ASSERT_TRUE(ComputeCovariances(CovarianceOptions(), graph.constraints,
                                   poses, numeric ? std::vector<int>() : ids,
                                   &covariances, &summary))
        << summary.message;
    EXPECT_TRUE(summary.success);
    for (const auto& reference : gtsam) {
      const Matrix expected = Eigen::Map<
          const Eigen::Matrix<double, kDim, kDim, Eigen::RowMajor>>(
          reference.values);
      ExpectClose<Matrix>(covariances.at(reference.id), expected,
                          gtsam_tolerance,
                          "GTSAM, vertex " + std::to_string(reference.id));
    }
    if (!numeric) continue;
    EXPECT_EQ(covariances.size(), poses.size());
    const int anchor = poses.begin()->first;
    EXPECT_EQ(summary.anchor_id, anchor);
    EXPECT_EQ(covariances.at(anchor), Matrix::Zero());
    std::vector<int> order;
    const Eigen::MatrixXd dense =
        NumericCovariance<Traits>(graph.constraints, poses, anchor, &order);
    for (size_t v = 0; v < order.size(); ++v) {
      const Matrix expected = dense.block<kDim, kDim>(kDim * v, kDim * v);
      const Matrix& actual = covariances.at(order[v]);
      ExpectClose<Matrix>(actual, expected, 1e-6,
                          "numeric, vertex " + std::to_string(order[v]));
      EXPECT_EQ(actual, actual.transpose());
    }
  }
}

TEST(MarginalCovariance, Small2dMatchesNumericAndGtsam) {
  CheckAgainstReferences<CycleTraits2d, PoseGraph2d, MapOfCovariances2d>(
      ReadGraph<PoseGraph2d>(kSmall2d, 2), kGtsamSmall2d, true, 1e-7);
}

TEST(MarginalCovariance, Small3dMatchesNumericAndGtsam) {
  CheckAgainstReferences<CycleTraits3d, PoseGraph3d, MapOfCovariances>(
      ReadGraph<PoseGraph3d>(kSmall3d, 3), kGtsamSmall3d, true, 1e-7);
}

// Random graphs with noise (15 poses, 6 loop closures, correlated
// information): Ceres' sparse QR against the dense numeric inverse.
TEST(MarginalCovariance, RandomGraphsMatchTheDenseNumericInverse) {
  testing::RandomGraphOptions options;
  options.translation_noise = 0.05;
  options.rotation_noise = 0.02;
  options.num_poses = 15;
  options.num_loop_closures = 6;
  PoseGraph2d graph2d;
  MapOfPoses2d truth2d;
  testing::RandomPoseGraph(options, &truth2d, &graph2d.constraints);
  CheckAgainstReferences<CycleTraits2d, PoseGraph2d, MapOfCovariances2d, 3>(
      graph2d, {}, true, 0.0);
  PoseGraph3d graph3d;
  MapOfPoses truth3d;
  testing::RandomPoseGraph(options, &truth3d, &graph3d.constraints);
  CheckAgainstReferences<CycleTraits3d, PoseGraph3d, MapOfCovariances, 6>(
      graph3d, {}, true, 0.0);
}

// A dataset at the optimum of VB and of CB-MCB against GTSAM's marginals
// (CB-FCB reaches the same optimum, more slowly: its cycles are long).
template <typename Traits, typename Graph, typename Covariances, int kDim>
void CheckDataset(const std::string& name,
                  const std::vector<Reference<kDim>>& gtsam) {
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(ReadPoseGraphFile(testing::DatasetPath(name), &file, &error))
      << error;
  Graph graph;
  if constexpr (kDim == 3) {
    graph = file.graph2d;
  } else {
    graph = file.graph3d;
  }
  CheckAgainstReferences<Traits, Graph, Covariances>(
      graph, gtsam, false, 1e-5,
      {Method::kVertexBased, Method::kCycleBasedMinimumBasis});
}

TEST(MarginalCovariance, IntelMatchesGtsam) {
  CBPGO_REQUIRE_DATASET("intel.g2o");
  CheckDataset<CycleTraits2d, PoseGraph2d, MapOfCovariances2d>("intel.g2o",
                                                           kGtsamIntel);
}

TEST(MarginalCovariance, Sphere2500MatchesGtsam) {
  CBPGO_REQUIRE_DATASET("sphere2500.g2o");
  CheckDataset<CycleTraits3d, PoseGraph3d, MapOfCovariances>("sphere2500.g2o",
                                                         kGtsamSphere2500);
}

TEST(MarginalCovariance, ErrorsNameTheProblem) {
  const PoseGraph2d graph = ReadGraph<PoseGraph2d>(kSmall2d, 2);
  const MapOfPoses2d poses =
      SolveGraph<MapOfPoses2d>(graph.constraints, Method::kVertexBased);
  MapOfCovariances2d covariances;
  CovarianceSummary summary;
  EXPECT_FALSE(ComputeCovariances(CovarianceOptions(), graph.constraints,
                                  poses, {4, 42}, &covariances, &summary));
  EXPECT_NE(summary.message.find("vertex 42 is not in the graph"),
            std::string::npos)
      << summary.message;
  EXPECT_TRUE(covariances.empty());

  MapOfPoses2d missing = poses;
  missing.erase(6);
  EXPECT_FALSE(ComputeCovariances(CovarianceOptions(), graph.constraints,
                                  missing, {}, &covariances, &summary));
  EXPECT_NE(summary.message.find("vertex 6 has no pose"), std::string::npos)
      << summary.message;

  VectorOfConstraints2d disconnected = graph.constraints;
  disconnected.back().id_begin = 8;
  disconnected.back().id_end = 9;
  MapOfPoses2d more = poses;
  more[8] = more[9] = Pose2d();
  EXPECT_FALSE(ComputeCovariances(CovarianceOptions(), disconnected, more, {},
                                  &covariances, &summary));
  EXPECT_NE(summary.message.find("disconnected"), std::string::npos)
      << summary.message;

  // Vertex 7 hangs on one edge of negligible information: J^T J is
  // numerically singular and the covariance of 7 unbounded.
  VectorOfConstraints2d weak = graph.constraints;
  weak.back().information *= 1e-300;
  EXPECT_FALSE(ComputeCovariances(CovarianceOptions(), weak, poses, {4},
                                  &covariances, &summary));
  EXPECT_NE(summary.message.find("rank deficient"), std::string::npos)
      << summary.message;

  CovarianceOptions options;
  options.num_threads = -1;
  EXPECT_FALSE(ComputeCovariances(options, graph.constraints, poses, {},
                                  &covariances, &summary));
  EXPECT_NE(summary.message.find("num_threads"), std::string::npos);
}

// Only the anchor requested: its covariance is zero, nothing is computed.
TEST(MarginalCovariance, AnchorAloneIsZero) {
  const PoseGraph3d graph = ReadGraph<PoseGraph3d>(kSmall3d, 3);
  const MapOfPoses poses =
      SolveGraph<MapOfPoses>(graph.constraints, Method::kVertexBased);
  MapOfCovariances covariances;
  CovarianceSummary summary;
  ASSERT_TRUE(ComputeCovariances(CovarianceOptions(), graph.constraints, poses,
                                 {0}, &covariances, &summary))
      << summary.message;
  ASSERT_EQ(covariances.size(), 1u);
  EXPECT_EQ(covariances.at(0), (Eigen::Matrix<double, 6, 6>::Zero()));
}

void SetPrior(const SE2<double>& z, PosePrior2d* prior) {
  const Pose2d pose = ToPose2d(z);
  prior->x = pose.x;
  prior->y = pose.y;
  prior->yaw_radians = pose.yaw_radians;
}
void SetPrior(const SE3<double>& z, PosePrior3d* prior) {
  prior->t_w = ToPose3d(z);
}

// Priors and fixed vertices give the gauge, as in Solve. A prior on pose i is
// an edge from a world vertex held at the identity, so the numeric reference
// is that graph's with the world vertex as its anchor.
template <typename Traits, typename Graph, typename Priors,
          typename Covariances>
void CheckPriorsAndFix(const Graph& graph) {
  using Poses = typename Traits::Poses;
  constexpr int kWorld = -1000;
  SolverOptions options;
  options.step_tolerance = options.constraint_tolerance = 1e-9;
  options.max_num_iterations = 100;
  Poses poses;
  SolverSummary summary;
  ASSERT_TRUE(Solve(options, graph.constraints, &poses, &summary));
  // Two priors at the solution, perturbed so that they pull.
  std::vector<int> ids;
  for (const auto& [id, pose] : poses) ids.push_back(id);
  Priors priors(2);
  typename Traits::Constraints with_world = graph.constraints;
  int slot = 0;
  for (const int id : {ids[1], ids[3]}) {
    auto& prior = priors[slot++];
    prior.id = id;
    const auto z = Traits::ToGroup(poses.at(id)) *
                   Traits::Group::Exp(Eigen::Matrix<double, Traits::kTangentSize,
                                                    1>::Constant(0.01));
    typename Traits::Constraint edge;
    edge.id_begin = kWorld;
    edge.id_end = id;
    Traits::SetMeasurement(z, &edge);
    prior.information = edge.information =
        2.0 * decltype(prior.information)::Identity();
    SetPrior(z, &prior);
    with_world.push_back(edge);
  }
  ASSERT_TRUE(Solve(options, graph.constraints, priors, &poses, &summary))
      << summary.message;
  Covariances covariances;
  CovarianceSummary covariance_summary;
  ASSERT_TRUE(ComputeCovariances(CovarianceOptions(), graph.constraints,
                                 priors, {}, poses, {}, &covariances,
                                 &covariance_summary))
      << covariance_summary.message;
  EXPECT_EQ(covariance_summary.anchor_id, -1);
  Poses world_poses = poses;
  world_poses[kWorld] = typename Traits::Pose();
  std::vector<int> order;
  const Eigen::MatrixXd dense =
      NumericCovariance<Traits>(with_world, world_poses, kWorld, &order);
  constexpr int kDim = Traits::kTangentSize;
  ASSERT_EQ(covariances.size(), order.size());
  for (size_t i = 0; i < order.size(); ++i) {
    const typename Covariances::mapped_type expected =
        dense.block<kDim, kDim>(kDim * i, kDim * i);
    ExpectClose(covariances.at(order[i]), expected, 1e-5,
                "vertex " + std::to_string(order[i]));
  }
  // FIX of the smallest id alone is the default gauge, bit for bit; fixed
  // vertices have zero covariance.
  Covariances anchored, fixed;
  ASSERT_TRUE(ComputeCovariances(CovarianceOptions(), graph.constraints,
                                 poses, {}, &anchored, &covariance_summary));
  ASSERT_TRUE(ComputeCovariances(CovarianceOptions(), graph.constraints,
                                 Priors(), {poses.begin()->first}, poses, {},
                                 &fixed, &covariance_summary));
  for (const auto& [id, matrix] : anchored) EXPECT_EQ(fixed.at(id), matrix);
  ASSERT_TRUE(ComputeCovariances(CovarianceOptions(), graph.constraints,
                                 priors, {ids[2], ids[3]}, poses, {}, &fixed,
                                 &covariance_summary));
  EXPECT_TRUE(fixed.at(ids[2]).isZero() && fixed.at(ids[3]).isZero());
  EXPECT_GT(fixed.at(ids[1]).trace(), 0.0);
}

TEST(MarginalCovariance, PriorsAndFixGiveTheGauge2d) {
  CheckPriorsAndFix<CycleTraits2d, PoseGraph2d, VectorOfPosePriors2d,
                    MapOfCovariances2d>(ReadGraph<PoseGraph2d>(kSmall2d, 2));
}

TEST(MarginalCovariance, PriorsAndFixGiveTheGauge3d) {
  CheckPriorsAndFix<CycleTraits3d, PoseGraph3d, VectorOfPosePriors,
                    MapOfCovariances>(ReadGraph<PoseGraph3d>(kSmall3d, 3));
}

}  // namespace
}  // namespace cbpgo
