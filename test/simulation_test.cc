#include "cbpgo/simulation.h"

#include <cmath>
#include <set>
#include <string>
#include <utility>

#include "cbpgo/objective.h"
#include "cbpgo/spanning_tree.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;

SimulationOptions Options(int dimension, int num_poses, double cycle_ratio,
                          uint64_t seed = 1) {
  SimulationOptions options;
  options.dimension = dimension;
  options.num_poses = num_poses;
  options.cycle_ratio = cycle_ratio;
  options.seed = seed;
  return options;
}

// nu / |E| of a connected graph: (|E| - |V| + 1) / |E|.
template <typename Graph>
double CycleRatio(const Graph& graph) {
  const double e = graph.constraints.size();
  return (e - graph.ground_truth.size() + 1) / e;
}

// Topology invariants shared by 2D and 3D: ids 0..n-1, odometry i -> i+1 for
// every i, loop closures between poses >= 2 apart at grid distance <= 1, no
// pair twice, connected.
template <typename Graph, typename PositionOf>
void ExpectTopology(const Graph& graph, int n, PositionOf position) {
  ASSERT_EQ(static_cast<int>(graph.ground_truth.size()), n);
  EXPECT_EQ(graph.ground_truth.begin()->first, 0);
  EXPECT_EQ(graph.ground_truth.rbegin()->first, n - 1);
  std::set<std::pair<int, int>> pairs;
  int num_odometry = 0, num_reversed = 0;
  for (const auto& c : graph.constraints) {
    const int a = std::min(c.id_begin, c.id_end);
    const int b = std::max(c.id_begin, c.id_end);
    ASSERT_NE(a, b);
    EXPECT_TRUE(pairs.insert({a, b}).second) << "pair twice " << a << " " << b;
    const double distance = (position(b) - position(a)).norm();
    if (b == a + 1) {
      ++num_odometry;
      EXPECT_LT(c.id_begin, c.id_end) << "odometry runs forward";
      EXPECT_NEAR(distance, 1.0, 1e-12);
    } else {
      num_reversed += c.id_begin > c.id_end;
      EXPECT_LE(distance, 1.0 + 1e-12) << a << " " << b;
    }
  }
  EXPECT_EQ(num_odometry, n - 1);
  const int num_loops = static_cast<int>(graph.constraints.size()) - (n - 1);
  if (num_loops > 20) {
    EXPECT_GT(num_reversed, 0);
    EXPECT_LT(num_reversed, num_loops);
  }
  EXPECT_TRUE(BuildSpanningTree(graph.constraints).IsConnected());
}

TEST(Simulation, ReachesTheCycleRatio2d) {
  for (const int n : {50, 300, 2000}) {
    for (const double ratio : {0.0, 0.01, 0.05, 0.1, 0.25, 0.5, 0.8}) {
      if (n == 50 && ratio == 0.01) continue;  // 0.49 loops: unreachable
      SCOPED_TRACE(std::to_string(n) + " poses, ratio " +
                   std::to_string(ratio));
      SimulatedGraph2d graph;
      std::string error;
      ASSERT_TRUE(Simulate(Options(2, n, ratio), &graph, &error)) << error;
      EXPECT_NEAR(CycleRatio(graph), ratio, 0.01);
      ExpectTopology(graph, n, [&](int id) {
        const Pose2d& p = graph.ground_truth.at(id);
        return Eigen::Vector2d(p.x, p.y);
      });
    }
  }
}

TEST(Simulation, ReachesTheCycleRatio3d) {
  for (const int n : {64, 1000}) {
    for (const double ratio : {0.02, 0.15, 0.3, 0.6}) {
      SCOPED_TRACE(std::to_string(n) + " poses, ratio " +
                   std::to_string(ratio));
      SimulatedGraph3d graph;
      std::string error;
      ASSERT_TRUE(Simulate(Options(3, n, ratio), &graph, &error)) << error;
      EXPECT_NEAR(CycleRatio(graph), ratio, 0.01);
      ExpectTopology(graph, n,
                     [&](int id) { return graph.ground_truth.at(id).p; });
    }
  }
}

TEST(Simulation, GroundTruthIsOnTheGridWithCubeHeadings) {
  SimulatedGraph3d graph;
  std::string error;
  ASSERT_TRUE(Simulate(Options(3, 500, 0.2), &graph, &error)) << error;
  EXPECT_EQ(graph.ground_truth.at(0).p, Eigen::Vector3d::Zero());
  EXPECT_NEAR(graph.ground_truth.at(0).q.w(), 1.0, 0.0);
  std::set<std::vector<int>> headings;
  for (const auto& [id, pose] : graph.ground_truth) {
    const Eigen::Matrix3d r = pose.q.toRotationMatrix();
    EXPECT_LT((r - r.array().round().matrix()).norm(), 1e-12) << id;
    EXPECT_EQ(pose.p, pose.p.array().round().matrix());
    std::vector<int> key(9);
    for (int k = 0; k < 9; ++k) key[k] = static_cast<int>(std::round(r(k)));
    headings.insert(key);
  }
  // The walk really turns in 3D (more than the 4 planar headings).
  EXPECT_GT(headings.size(), 4u);
}

TEST(Simulation, ZeroNoiseMeasurementsAreExact3d) {
  SimulationOptions options = Options(3, 400, 0.3);
  options.translation_noise = 0.0;
  options.rotation_noise = 0.0;
  SimulatedGraph3d graph;
  std::string error;
  ASSERT_TRUE(Simulate(options, &graph, &error)) << error;
  // The objective (Eq. 2) vanishes at the ground truth.
  EXPECT_LT(Objective(graph.ground_truth, graph.constraints), 1e-12);
  for (const Constraint3d& c : graph.constraints) {
    // Information of the default sigma, positive definite.
    EXPECT_EQ(c.information, (Eigen::Matrix<double, 6, 6>::Identity() * 1e6));
  }
  // Composing the measurements along a spanning tree reproduces the truth.
  const SpanningTree tree = BuildSpanningTree(graph.constraints);
  MapOfPoses poses;
  ComposeAlongTree(tree, Measurements(graph.constraints), Pose3d(), &poses);
  for (const auto& [id, truth] : graph.ground_truth) {
    EXPECT_LT((poses.at(id).p - truth.p).norm(), 1e-9) << id;
    EXPECT_NEAR(std::abs(poses.at(id).q.dot(truth.q)), 1.0, 1e-12) << id;
  }
}

TEST(Simulation, ZeroNoiseMeasurementsAreExact2d) {
  SimulationOptions options = Options(2, 400, 0.3);
  options.translation_noise = 0.0;
  options.rotation_noise = 0.0;
  SimulatedGraph2d graph;
  std::string error;
  ASSERT_TRUE(Simulate(options, &graph, &error)) << error;
  EXPECT_LT(Objective(graph.ground_truth, graph.constraints), 1e-12);
  const SpanningTree tree = BuildSpanningTree(graph.constraints);
  MapOfPoses2d poses;
  ComposeAlongTree(tree, Measurements(graph.constraints), Pose2d(), &poses);
  for (const auto& [id, truth] : graph.ground_truth) {
    EXPECT_NEAR(poses.at(id).x, truth.x, 1e-9);
    EXPECT_NEAR(poses.at(id).y, truth.y, 1e-9);
    EXPECT_NEAR(
        std::remainder(poses.at(id).yaw_radians - truth.yaw_radians, 2 * M_PI),
        0.0, 1e-12);
  }
}

// The noise is N(0, diag(sigma^2)) in the tangent order [rho; phi]: the
// sample standard deviation of each residual component matches its sigma.
TEST(Simulation, NoiseHasTheRequestedStandardDeviationPerComponent) {
  SimulationOptions options = Options(3, 3000, 0.5);
  options.translation_noise = 0.2;
  options.rotation_noise = 0.01;
  SimulatedGraph3d graph;
  std::string error;
  ASSERT_TRUE(Simulate(options, &graph, &error)) << error;
  Eigen::Matrix<double, 6, 1> sum = Eigen::Matrix<double, 6, 1>::Zero();
  Eigen::Matrix<double, 6, 1> sum_sq = sum;
  for (const Constraint3d& c : graph.constraints) {
    // Z = T_i^-1 T_j Exp(n)  =>  the residual Log(Z^-1 T_i^-1 T_j) is -n.
    const Vector6<double> n = -EdgeResidual(graph.ground_truth.at(c.id_begin),
                                            graph.ground_truth.at(c.id_end), c);
    sum += n;
    sum_sq += n.cwiseProduct(n);
    EXPECT_NEAR(c.information(0, 0), 25.0, 1e-9);
    EXPECT_NEAR(c.information(5, 5), 1e4, 1e-6);
  }
  const double m = graph.constraints.size();  // ~6000
  for (int a = 0; a < 6; ++a) {
    const double sigma = a < 3 ? 0.2 : 0.01;
    const double mean = sum[a] / m;
    const double std_dev = std::sqrt(sum_sq[a] / m - mean * mean);
    EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(m)) << a;
    EXPECT_NEAR(std_dev, sigma, 0.05 * sigma) << a;
  }
}

TEST(Simulation, NoiseHasTheRequestedStandardDeviation2d) {
  SimulationOptions options = Options(2, 3000, 0.5);
  options.translation_noise = 0.05;
  options.rotation_noise = 0.1;
  SimulatedGraph2d graph;
  std::string error;
  ASSERT_TRUE(Simulate(options, &graph, &error)) << error;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum_sq = sum;
  for (const Constraint2d& c : graph.constraints) {
    const Eigen::Vector3d n = -EdgeResidual(graph.ground_truth.at(c.id_begin),
                                            graph.ground_truth.at(c.id_end), c);
    sum += n;
    sum_sq += n.cwiseProduct(n);
  }
  const double m = graph.constraints.size();
  for (int a = 0; a < 3; ++a) {
    const double sigma = a < 2 ? 0.05 : 0.1;
    const double mean = sum[a] / m;
    EXPECT_NEAR(mean, 0.0, 5 * sigma / std::sqrt(m)) << a;
    EXPECT_NEAR(std::sqrt(sum_sq[a] / m - mean * mean), sigma, 0.05 * sigma)
        << a;
  }
}

// With information = diag(1 / sigma^2), the objective at the ground truth is
// a sum of d |E| squared standard normals: chi-square, mean d |E|, standard
// deviation sqrt(2 d |E|).
TEST(Simulation, ObjectiveAtTheTruthIsChiSquare) {
  for (const uint64_t seed : {1, 2, 3}) {
    SimulationOptions options = Options(2, 2000, 0.2, seed);
    options.translation_noise = 0.3;
    options.rotation_noise = 0.02;
    SimulatedGraph2d graph2d;
    std::string error;
    ASSERT_TRUE(Simulate(options, &graph2d, &error)) << error;
    const double dof2 = 3.0 * graph2d.constraints.size();
    EXPECT_NEAR(Objective(graph2d.ground_truth, graph2d.constraints), dof2,
                5 * std::sqrt(2 * dof2));

    options.dimension = 3;
    SimulatedGraph3d graph3d;
    ASSERT_TRUE(Simulate(options, &graph3d, &error)) << error;
    const double dof3 = 6.0 * graph3d.constraints.size();
    EXPECT_NEAR(Objective(graph3d.ground_truth, graph3d.constraints), dof3,
                5 * std::sqrt(2 * dof3));
  }
}

TEST(Simulation, DeterministicForASeed) {
  SimulatedGraph2d a, b, c;
  std::string error;
  ASSERT_TRUE(Simulate(Options(2, 500, 0.2, 42), &a, &error));
  ASSERT_TRUE(Simulate(Options(2, 500, 0.2, 42), &b, &error));
  ASSERT_TRUE(Simulate(Options(2, 500, 0.2, 43), &c, &error));
  ASSERT_EQ(a.constraints.size(), b.constraints.size());
  bool differs = a.constraints.size() != c.constraints.size();
  for (size_t k = 0; k < a.constraints.size(); ++k) {
    EXPECT_EQ(a.constraints[k].id_begin, b.constraints[k].id_begin);
    EXPECT_EQ(a.constraints[k].id_end, b.constraints[k].id_end);
    EXPECT_EQ(a.constraints[k].x, b.constraints[k].x);
    EXPECT_EQ(a.constraints[k].yaw_radians, b.constraints[k].yaw_radians);
    if (k < c.constraints.size()) {
      differs |= a.constraints[k].id_end != c.constraints[k].id_end ||
                 a.constraints[k].x != c.constraints[k].x;
    }
  }
  EXPECT_TRUE(differs);

  SimulatedGraph3d d, e;
  ASSERT_TRUE(Simulate(Options(3, 300, 0.2, 7), &d, &error));
  ASSERT_TRUE(Simulate(Options(3, 300, 0.2, 7), &e, &error));
  ASSERT_EQ(d.constraints.size(), e.constraints.size());
  for (size_t k = 0; k < d.constraints.size(); ++k) {
    EXPECT_EQ(d.constraints[k].t_be.p, e.constraints[k].t_be.p);
    EXPECT_EQ(d.constraints[k].t_be.q.coeffs(),
              e.constraints[k].t_be.q.coeffs());
  }
}

TEST(Simulation, RenoiseKeepsTopologyAndIsDeterministic) {
  SimulatedGraph2d graph;
  std::string error;
  ASSERT_TRUE(Simulate(Options(2, 200, 0.2), &graph, &error));
  SimulationOptions noise;
  noise.translation_noise = 0.1;
  noise.rotation_noise = 0.05;
  noise.seed = 5;
  VectorOfConstraints2d first = graph.constraints, second = graph.constraints;
  Renoise(graph.ground_truth, noise, &first);
  Renoise(graph.ground_truth, noise, &second);
  noise.seed = 6;
  VectorOfConstraints2d third = graph.constraints;
  Renoise(graph.ground_truth, noise, &third);
  ASSERT_EQ(first.size(), graph.constraints.size());
  int differ = 0;
  for (size_t k = 0; k < first.size(); ++k) {
    EXPECT_EQ(first[k].id_begin, graph.constraints[k].id_begin);
    EXPECT_EQ(first[k].id_end, graph.constraints[k].id_end);
    EXPECT_EQ(first[k].x, second[k].x);
    EXPECT_EQ(first[k].y, second[k].y);
    differ += first[k].x != third[k].x;
    EXPECT_NEAR(first[k].information(2, 2), 400.0, 1e-9);
  }
  EXPECT_EQ(differ, static_cast<int>(first.size()));
}

TEST(Simulation, RejectsImpossibleRequests) {
  SimulatedGraph2d graph;
  SimulatedGraph3d graph3d;
  std::string error;
  EXPECT_FALSE(Simulate(Options(2, 100, 1.0), &graph, &error));
  EXPECT_THAT(error, HasSubstr("cycle_ratio must be in [0, 1)"));
  EXPECT_FALSE(Simulate(Options(2, 100, -0.1), &graph, &error));
  EXPECT_FALSE(Simulate(Options(2, 100, std::nan("")), &graph, &error));
  EXPECT_FALSE(Simulate(Options(2, 1, 0.0), &graph, &error));
  EXPECT_THAT(error, HasSubstr("num_poses"));
  EXPECT_FALSE(Simulate(Options(4, 100, 0.1), &graph, &error));
  EXPECT_THAT(error, HasSubstr("dimension"));
  EXPECT_FALSE(Simulate(Options(3, 100, 0.1), &graph, &error));
  EXPECT_FALSE(Simulate(Options(2, 100, 0.1), &graph3d, &error));
  // 5 poses: 0 loop closures give 0%, 1 gives 20%.
  EXPECT_FALSE(Simulate(Options(2, 5, 0.1), &graph, &error));
  EXPECT_THAT(error, HasSubstr("cannot be reached"));
  // 6 poses have at most 10 non-consecutive pairs; 0.9 needs 45.
  EXPECT_FALSE(Simulate(Options(2, 6, 0.9), &graph, &error));
  EXPECT_THAT(error, HasSubstr("pairs of near poses"));
  // 0.999 with 100,000 poses needs ~1e8 loop closures: refused, not tried.
  EXPECT_FALSE(Simulate(Options(2, 100000, 0.999), &graph, &error));
  EXPECT_THAT(error, HasSubstr("too many"));
  SimulationOptions negative = Options(2, 100, 0.1);
  negative.rotation_noise = -1.0;
  EXPECT_FALSE(Simulate(negative, &graph, &error));
  EXPECT_TRUE(graph.constraints.empty());
}

TEST(Simulation, DenseRequestsWalkInASmallerBox) {
  // 0.9 needs 9 (n - 1) loop closures: far more near pairs than a sparse walk
  // has.
  SimulatedGraph2d graph;
  std::string error;
  ASSERT_TRUE(Simulate(Options(2, 400, 0.9), &graph, &error)) << error;
  EXPECT_NEAR(CycleRatio(graph), 0.9, 0.01);
}

TEST(Simulation, LargeGraph) {
  // 30,000 poses (the largest of Fig. 7).
  SimulatedGraph3d graph;
  std::string error;
  ASSERT_TRUE(Simulate(Options(3, 30000, 0.25), &graph, &error)) << error;
  EXPECT_NEAR(CycleRatio(graph), 0.25, 0.01);
}

// GPS priors: every K-th pose, the true rotation, the position within the
// noise, deterministic for a seed; the objective at the truth is chi-square
// with 2 (3) degrees of freedom per prior, as the information says.
TEST(Simulation, GpsPriorsOnEveryKthPose) {
  SimulationOptions options;
  options.dimension = 3;
  options.num_poses = 2000;
  SimulatedGraph3d graph;
  std::string error;
  ASSERT_TRUE(Simulate(options, &graph, &error)) << error;
  GpsPriorOptions gps;
  gps.every = 4;
  gps.sigma = 0.7;
  gps.seed = 9;
  const VectorOfPosePriors priors = GpsPriors(graph.ground_truth, gps);
  ASSERT_EQ(priors.size(), 500u);
  for (size_t p = 0; p < priors.size(); ++p) {
    EXPECT_EQ(priors[p].id, static_cast<int>(4 * p));
    EXPECT_EQ(priors[p].t_w.q.coeffs(),
              graph.ground_truth.at(priors[p].id).q.coeffs());
  }
  const double f = Objective(graph.ground_truth, {}, priors);
  EXPECT_NEAR(f / (3.0 * priors.size()), 1.0, 0.1);
  const VectorOfPosePriors again = GpsPriors(graph.ground_truth, gps);
  EXPECT_EQ(again[7].t_w.p, priors[7].t_w.p);

  SimulationOptions options2;
  options2.num_poses = 1000;
  SimulatedGraph2d graph2;
  ASSERT_TRUE(Simulate(options2, &graph2, &error)) << error;
  const VectorOfPosePriors2d priors2 = GpsPriors(graph2.ground_truth, gps);
  ASSERT_EQ(priors2.size(), 250u);
  const double f2 = Objective(graph2.ground_truth, {}, priors2);
  EXPECT_NEAR(f2 / (2.0 * priors2.size()), 1.0, 0.15);

  gps.every = 0;
  EXPECT_TRUE(GpsPriors(graph2.ground_truth, gps).empty());
  gps.every = -1;
  EXPECT_FALSE(gps.IsValid(&error));
  gps.every = 3;
  gps.sigma = 0.0;
  EXPECT_FALSE(gps.IsValid(&error));
}

}  // namespace
}  // namespace cbpgo
