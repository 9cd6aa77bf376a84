#include "cbpgo/mcb/fundamental_cycle_basis.h"

#include <random>
#include <vector>

#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"

namespace cbpgo {
namespace mcb {
namespace {

TEST(FundamentalCycleBasis, SquareWithDiagonal) {
  Graph graph(4);
  graph.AddEdge(0, 1);
  graph.AddEdge(1, 2);
  graph.AddEdge(2, 3);
  graph.AddEdge(3, 0);
  graph.AddEdge(0, 2);
  const BreadthFirstForest forest = BuildBreadthFirstForest(graph);
  EXPECT_EQ(forest.parent_edge, (std::vector<int>{-1, 0, 4, 3}));
  EXPECT_EQ(forest.off_tree_edges, (std::vector<int>{1, 2}));
  const std::vector<Cycle> cycles = FundamentalCycles(graph, forest);
  EXPECT_EQ(testing::ExpectCycleBasis(graph, cycles), 6);
}

// Heavy edges (weight > 1) enter the tree only where the unit edges reach no
// further: the heavy 0-1 is off the tree (one cycle), the heavy bridge 3-4 is
// in it.
TEST(FundamentalCycleBasis, HeavyEdgesStayOffTheTreeWhenTheyCan) {
  Graph graph(5);
  graph.AddEdge(0, 1, 100);
  graph.AddEdge(0, 2);
  graph.AddEdge(2, 3);
  graph.AddEdge(3, 1);
  graph.AddEdge(3, 4, 100);
  const BreadthFirstForest forest = BuildBreadthFirstForest(graph);
  EXPECT_EQ(forest.parent_edge, (std::vector<int>{-1, 3, 1, 2, 4}));
  EXPECT_EQ(forest.depth, (std::vector<int>{0, 3, 1, 2, 3}));
  EXPECT_EQ(forest.off_tree_edges, (std::vector<int>{0}));
  const std::vector<Cycle> cycles = FundamentalCycles(graph, forest);
  EXPECT_EQ(testing::ExpectCycleBasis(graph, cycles), 103);
}

TEST(FundamentalCycleBasis, SelfLoopsParallelEdgesAndComponents) {
  Graph graph(5);
  graph.AddEdge(0, 0);
  graph.AddEdge(1, 2);
  graph.AddEdge(2, 1);
  graph.AddEdge(3, 4);
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> cycles =
      FundamentalCycleBasis(graph, MinimumCycleBasisOptions(), &summary);
  EXPECT_TRUE(summary.success);
  EXPECT_EQ(summary.nu, 2);
  EXPECT_EQ(summary.num_components, 3);
  EXPECT_EQ(testing::ExpectCycleBasis(graph, cycles), 3);
  EXPECT_EQ(summary.total_weight, 3);
}

TEST(FundamentalCycleBasis, RandomMultigraphsGiveBasesNoLighterThanMcb) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 500; ++trial) {
    testing::RandomGraphOptions options;
    options.max_weight = trial % 2 ? 5 : 1;
    const Graph graph = testing::RandomGraph(options, &rng);
    MinimumCycleBasisSummary summary;
    const std::vector<Cycle> cycles =
        FundamentalCycleBasis(graph, MinimumCycleBasisOptions(), &summary);
    const int64_t weight = testing::ExpectCycleBasis(graph, cycles);
    EXPECT_EQ(weight, summary.total_weight);
    EXPECT_GE(weight, testing::BruteForceMinimumCycleBasisWeight(graph));
  }
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
