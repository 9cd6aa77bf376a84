#include "cbpgo/robust/pairwise_consistency.h"

#include <limits>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/robust/odometry_cycles.h"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/robust/robust_test_graphs.h"

namespace cbpgo {
namespace {

// A spanning tree with branches (1 -> 4 and 3 -> 7 join the odometry
// pieces), loop closures across them (one reversed) and a self-loop.
const std::vector<std::pair<int, int>> kEdges = {
    {0, 1}, {1, 2}, {2, 3}, {4, 5}, {5, 6}, {1, 4}, {3, 7},
    {6, 7}, {2, 5}, {6, 0}, {7, 4}, {3, 3}};

// The pair's chi-square by brute force: numeric Jacobians of
// c = Log(Z_i^-1 T_ai^-1 T_aj Z_j T_bj^-1 T_bi), T composed along the tree,
// with respect to every measurement's right perturbation.
// The constraints not in `tree`.
std::vector<int> LoopClosures(size_t num_edges, const SpanningTree& tree) {
  std::vector<char> in_tree(num_edges, 0);
  for (const auto& e : tree.edges) in_tree[e.constraint] = 1;
  std::vector<int> loops;
  for (size_t k = 0; k < num_edges; ++k) {
    if (!in_tree[k]) loops.push_back(static_cast<int>(k));
  }
  return loops;
}

template <typename Traits>
double BruteForce(const typename Traits::Constraints& graph,
                  const SpanningTree& tree, int i, int j) {
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;
  using Tangent = typename Traits::Tangent;
  std::vector<char> in_tree(graph.size(), 0);
  for (const auto& e : tree.edges) in_tree[e.constraint] = 1;
  auto cycle = [&](int perturbed, const Tangent& delta) {
    std::vector<Group> z;
    for (const auto& constraint : graph) {
      z.push_back(Traits::Measurement(constraint));
    }
    if (perturbed >= 0) z[perturbed] = z[perturbed] * Group::Exp(delta);
    std::vector<typename Traits::Pose> measurements;
    for (const Group& g : z) measurements.push_back(Traits::ToPose(g));
    typename Traits::Poses poses;
    ComposeAlongTree(tree, measurements, typename Traits::Pose(), &poses);
    auto pose = [&](int id) { return Traits::ToGroup(poses.at(id)); };
    return Tangent((z[i].Inverse() * pose(graph[i].id_begin).Inverse() *
                    pose(graph[j].id_begin) * z[j] *
                    pose(graph[j].id_end).Inverse() * pose(graph[i].id_end))
                       .Log());
  };
  const Tangent c0 = cycle(-1, Tangent::Zero());
  const Matrix covariance = testing::NumericCovariance<Traits>(
      graph, [&](int k) { return in_tree[k] || k == i || k == j; }, cycle);
  return c0.dot(covariance.inverse() * c0);
}

template <typename Traits>
void ExpectBruteForce(unsigned seed) {
  const auto graph =
      testing::RandomGraph<typename Traits::Constraints>(kEdges, seed);
  const SpanningTree tree = BuildSpanningTree(graph);
  ASSERT_EQ(tree.edges.size(), 7u);
  PairwiseConsistency<Traits> pairwise;
  std::string error;
  ASSERT_TRUE(pairwise.Build(graph, tree, &error)) << error;
  const std::vector<int> loops = LoopClosures(graph.size(), tree);
  ASSERT_EQ(loops.size(), 5u);
  for (const int i : loops) {
    for (const int j : loops) {
      if (i == j) continue;
      const double expected = BruteForce<Traits>(graph, tree, i, j);
      EXPECT_NEAR(pairwise.Test(i, j).chi_square, expected,
                  1e-5 * (1.0 + expected))
          << "pair " << i << ", " << j << " seed " << seed;
    }
  }
}

TEST(PairwiseConsistency, EqualsBruteForcePropagation2d) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    ExpectBruteForce<CycleTraits2d>(seed);
  }
}

TEST(PairwiseConsistency, EqualsBruteForcePropagation3d) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    ExpectBruteForce<CycleTraits3d>(seed);
  }
}

// Paired with a self-loop that measures the identity (stiffly), a loop
// closure's cycle is its own odometry cycle.
TEST(PairwiseConsistency, WithAnIdentitySelfLoopIsTheOdometryCycle) {
  auto graph = testing::RandomGraph<VectorOfConstraints2d>(kEdges, 2);
  Constraint2d identity;
  identity.id_begin = identity.id_end = 5;
  identity.information = 1e12 * Eigen::Matrix3d::Identity();
  graph.push_back(identity);
  const SpanningTree tree = BuildSpanningTree(graph);
  std::vector<double> chi2;
  std::string error;
  ASSERT_TRUE(OdometryCycleChiSquares(graph, tree, &chi2, &error)) << error;
  PairwiseConsistency<CycleTraits2d> pairwise;
  ASSERT_TRUE(pairwise.Build(graph, tree, &error)) << error;
  const int self_loop = static_cast<int>(graph.size()) - 1;
  for (const int i : LoopClosures(graph.size(), tree)) {
    if (i == self_loop) continue;
    EXPECT_NEAR(pairwise.Test(i, self_loop).chi_square, chi2[i],
                1e-6 * (1.0 + chi2[i]))
        << "edge " << i;
  }
}

// Two loop closures between the same places measure the same thing: the
// pair predicts either more sharply than its odometry cycle does.
TEST(PairwiseConsistency, NeighborsPredictMoreSharplyThanTheOdometry) {
  auto graph = testing::RandomGraph<VectorOfConstraints2d>(kEdges, 3);
  graph.push_back(graph[9]);  // 6 -> 0 twice
  const SpanningTree tree = BuildSpanningTree(graph);
  std::vector<double> chi2, spread;
  std::string error;
  ASSERT_TRUE(OdometryCycleChiSquares(graph, tree, &chi2, &error, &spread));
  PairwiseConsistency<CycleTraits2d> pairwise;
  ASSERT_TRUE(pairwise.Build(graph, tree, &error)) << error;
  const auto pair = pairwise.Test(9, static_cast<int>(graph.size()) - 1);
  EXPECT_NEAR(pair.chi_square, 0.0, 1e-12);
  EXPECT_LT(pair.spread, spread[9]);
}

// body(pairwise, i, j, Test(i, j)) for every two distinct loop closures of
// a random graph whose pair cycle has a positive chi2; how many.
template <typename Traits, typename Body>
int ForEachTestedPair(unsigned seed, Body body) {
  const auto graph =
      testing::RandomGraph<typename Traits::Constraints>(kEdges, seed);
  const SpanningTree tree = BuildSpanningTree(graph);
  PairwiseConsistency<Traits> pairwise;
  std::string error;
  EXPECT_TRUE(pairwise.Build(graph, tree, &error)) << error;
  int checked = 0;
  const std::vector<int> loops = LoopClosures(graph.size(), tree);
  for (const int i : loops) {
    for (const int j : loops) {
      const auto pair = pairwise.Test(i, j);
      EXPECT_TRUE(std::isfinite(pair.chi_square));
      if (i == j || !(pair.chi_square > 0.0)) continue;
      EXPECT_TRUE(std::isfinite(pair.spread));
      body(pairwise, i, j, pair);
      ++checked;
    }
  }
  return checked;
}

// With a bound on chi2 the spread is computed only for a pair within it;
// chi2 is the same either way.
TEST(PairwiseConsistency, SpreadOnlyWithinTheChiSquareBound) {
  const int checked = ForEachTestedPair<CycleTraits2d>(
      5, [](const auto& pairwise, int i, int j, const auto& full) {
        const auto within = pairwise.Test(i, j, full.chi_square);
        EXPECT_EQ(within.chi_square, full.chi_square);
        EXPECT_EQ(within.spread, full.spread);
        const auto beyond = pairwise.Test(i, j, 0.5 * full.chi_square);
        EXPECT_EQ(beyond.chi_square, full.chi_square);
        EXPECT_TRUE(std::isinf(beyond.spread));
      });
  EXPECT_GT(checked, 0);
}

// Corroborates() is Test()'s two comparisons, the spread's by a Cholesky
// factorization: the same answer on either side of each pair's own chi2
// and spread.
template <typename Traits>
void ExpectCorroboratesAsTested() {
  const int checked = ForEachTestedPair<Traits>(
      7, [](const auto& pairwise, int i, int j, const auto& pair) {
        for (const double chi : {0.99, 1.01}) {
          for (const double spread : {0.99, 1.01}) {
            EXPECT_EQ(pairwise.Corroborates(i, j, chi * pair.chi_square,
                                            spread * pair.spread),
                      chi > 1.0 && spread > 1.0)
                << i << ", " << j << ": x" << chi << " chi2, x" << spread
                << " spread";
          }
        }
        EXPECT_TRUE(pairwise.Corroborates(
            i, j, 1.01 * pair.chi_square,
            std::numeric_limits<double>::infinity()));
      });
  EXPECT_GT(checked, 0);
}

TEST(PairwiseConsistency, CorroboratesAsTested2d) {
  ExpectCorroboratesAsTested<CycleTraits2d>();
}

TEST(PairwiseConsistency, CorroboratesAsTested3d) {
  ExpectCorroboratesAsTested<CycleTraits3d>();
}

}  // namespace
}  // namespace cbpgo
