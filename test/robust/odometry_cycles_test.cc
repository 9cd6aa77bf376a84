#include "cbpgo/robust/odometry_cycles.h"

#include <numeric>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/robust/innovation.h"
#include "cbpgo/simulation.h"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/robust/robust_test_graphs.h"

namespace cbpgo {
namespace {

// A spanning tree with branches (1 -> 4 and 3 -> 7 join the odometry
// pieces) and loop closures across them, one reversed, one self-loop.
const std::vector<std::pair<int, int>> kEdges = {
    {0, 1}, {1, 2}, {2, 3}, {4, 5}, {5, 6}, {1, 4}, {3, 7},
    {6, 7}, {2, 5}, {6, 0}, {7, 4}, {3, 3}};

// The chi-square of every non-tree edge by brute force: numeric Jacobians
// of e = Log(Z_c^-1 T_a^-1 T_b), T composed along the tree, with respect to
// every measurement's right perturbation.
template <typename Traits>
std::vector<double> BruteForce(const typename Traits::Constraints& graph,
                               const SpanningTree& tree) {
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;
  using Tangent = typename Traits::Tangent;
  const int num_edges = static_cast<int>(graph.size());
  std::vector<char> in_tree(num_edges, 0);
  for (const auto& e : tree.edges) in_tree[e.constraint] = 1;
  std::vector<double> chi2(num_edges, 0.0);
  for (int c = 0; c < num_edges; ++c) {
    if (in_tree[c]) continue;
    auto error = [&](int perturbed, const Tangent& delta) {
      std::vector<Group> z;
      for (const auto& constraint : graph) {
        z.push_back(Traits::Measurement(constraint));
      }
      if (perturbed >= 0) z[perturbed] = z[perturbed] * Group::Exp(delta);
      typename Traits::Poses poses;
      ComposeAlongTree(tree, [&] {
        std::vector<typename Traits::Pose> p;
        for (const Group& g : z) p.push_back(Traits::ToPose(g));
        return p;
      }(), typename Traits::Pose(), &poses);
      const Group prediction =
          Traits::ToGroup(poses.at(graph[c].id_begin)).Inverse() *
          Traits::ToGroup(poses.at(graph[c].id_end));
      return Tangent((z[c].Inverse() * prediction).Log());
    };
    const Tangent e0 = error(-1, Tangent::Zero());
    const Matrix covariance = testing::NumericCovariance<Traits>(
        graph, [&](int k) { return in_tree[k] || k == c; }, error);
    chi2[c] = e0.dot(covariance.inverse() * e0);
  }
  return chi2;
}

template <typename Traits>
void ExpectBruteForce(unsigned seed) {
  const auto graph =
      testing::RandomGraph<typename Traits::Constraints>(kEdges, seed);
  const SpanningTree tree = BuildSpanningTree(graph);
  ASSERT_EQ(tree.edges.size(), 7u);
  std::vector<double> chi2;
  std::string error;
  ASSERT_TRUE(OdometryCycleChiSquares(graph, tree, &chi2, &error)) << error;
  const std::vector<double> expected = BruteForce<Traits>(graph, tree);
  for (size_t k = 0; k < graph.size(); ++k) {
    EXPECT_NEAR(chi2[k], expected[k], 1e-5 * (1.0 + expected[k]))
        << "edge " << k << " seed " << seed;
  }
  // The prediction covariances behind those chi-squares (zero on the tree).
  std::vector<double> again, spreads;
  std::vector<typename Traits::Jacobian,
              Eigen::aligned_allocator<typename Traits::Jacobian>>
      predictions;
  ASSERT_TRUE(OdometryCycleChiSquares(graph, tree, &again, &error, &spreads,
                                      &predictions));
  ASSERT_EQ(predictions.size(), graph.size());
  typename Traits::Poses poses;
  ComposeAlongTree(tree, Measurements(graph), typename Traits::Pose(), &poses);
  std::vector<char> in_tree(graph.size(), 0);
  for (const auto& e : tree.edges) in_tree[e.constraint] = 1;
  for (size_t k = 0; k < graph.size(); ++k) {
    EXPECT_EQ(again[k], chi2[k]);
    if (in_tree[k]) {
      EXPECT_TRUE(predictions[k].isZero()) << "edge " << k;
      continue;
    }
    const auto& c = graph[k];
    const double from_prediction = InnovationChiSquare(
        Traits::Measurement(c),
        typename Traits::Jacobian(c.information.inverse()),
        Traits::ToGroup(poses.at(c.id_begin)).Inverse() *
            Traits::ToGroup(poses.at(c.id_end)),
        predictions[k]);
    EXPECT_NEAR(from_prediction, chi2[k], 1e-9 * (1.0 + chi2[k]))
        << "edge " << k << " seed " << seed;
  }
}

TEST(OdometryCycles, EqualsBruteForcePropagation2d) {
  for (unsigned seed = 1; seed <= 5; ++seed) ExpectBruteForce<CycleTraits2d>(seed);
}

TEST(OdometryCycles, EqualsBruteForcePropagation3d) {
  for (unsigned seed = 1; seed <= 5; ++seed) ExpectBruteForce<CycleTraits3d>(seed);
}

// On a simulated graph whose information is its true noise, the loop
// closures' chi-squares follow chi2(d): mean d.
template <typename Simulated>
void ExpectChiSquareMean(int dimension) {
  SimulationOptions simulation;
  simulation.dimension = dimension;
  simulation.num_poses = 2000;
  simulation.cycle_ratio = 0.1;
  simulation.translation_noise = 0.05;
  simulation.rotation_noise = 0.01;
  simulation.seed = 3;
  Simulated graph;
  std::string error;
  ASSERT_TRUE(Simulate(simulation, &graph, &error)) << error;
  const SpanningTree tree = BuildSpanningTree(graph.constraints);
  std::vector<double> chi2;
  ASSERT_TRUE(OdometryCycleChiSquares(graph.constraints, tree, &chi2, &error));
  std::vector<char> in_tree(chi2.size(), 0);
  for (const auto& e : tree.edges) in_tree[e.constraint] = 1;
  double sum = 0.0;
  int count = 0;
  for (size_t k = 0; k < chi2.size(); ++k) {
    if (in_tree[k]) continue;
    sum += chi2[k];
    ++count;
  }
  ASSERT_GT(count, 150);
  const int dof = dimension == 2 ? 3 : 6;
  EXPECT_NEAR(sum / count, dof, 0.25 * dof);
}

TEST(OdometryCycles, ConsistentLoopClosuresFollowChiSquare) {
  ExpectChiSquareMean<SimulatedGraph2d>(2);
  ExpectChiSquareMean<SimulatedGraph3d>(3);
}

TEST(OdometryCycles, RejectsNonPositiveDefiniteInformation) {
  auto graph = testing::RandomGraph<VectorOfConstraints2d>(kEdges, 1);
  graph[8].information(2, 2) = -1.0;
  std::vector<double> chi2;
  std::string error;
  EXPECT_FALSE(OdometryCycleChiSquares(graph, BuildSpanningTree(graph), &chi2,
                                       &error));
  EXPECT_NE(error.find("constraint 8"), std::string::npos) << error;
}

}  // namespace
}  // namespace cbpgo
