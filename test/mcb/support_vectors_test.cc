#include "cbpgo/mcb/support_vectors.h"

#include <algorithm>
#include <random>
#include <vector>

#include "cbpgo/mcb/fundamental_cycle_basis.h"
#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"

namespace cbpgo {
namespace mcb {
namespace {

std::vector<int> Sorted(const Cycle& cycle) {
  std::vector<int> edges = testing::EdgeSet(cycle);
  std::sort(edges.begin(), edges.end());
  return edges;
}

TEST(SupportVectorIndependenceTest, RejectsTheSumOfTwoAcceptedCycles) {
  // Two triangles sharing edge 0-2: their sum, the square, is dependent.
  Graph graph(4);
  graph.AddEdge(0, 1);  // 0
  graph.AddEdge(1, 2);  // 1
  graph.AddEdge(0, 2);  // 2
  graph.AddEdge(2, 3);  // 3
  graph.AddEdge(3, 0);  // 4
  SupportVectorIndependenceTest test(graph);
  EXPECT_TRUE(test.TestAndAdd({0, 1, 2}));
  EXPECT_TRUE(test.TestAndAdd({2, 3, 4}));
  EXPECT_FALSE(test.TestAndAdd({0, 1, 3, 4}));
  EXPECT_EQ(test.num_accepted(), 2);
}

// Random elements of the cycle space (sums of fundamental cycles: even
// subgraphs, which is all the algebra needs) against dense GF(2) rank.
TEST(SupportVectorIndependenceTest, AgreesWithDenseRankOnRandomCycleSequences) {
  std::mt19937 rng(31);
  testing::RandomGraphOptions options;
  options.max_vertices = 14;
  options.max_edges = 30;
  int64_t support_tests = 0, rejections = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Graph graph = testing::RandomGraph(options, &rng);
    const std::vector<Cycle> fundamental =
        FundamentalCycles(graph, BuildBreadthFirstForest(graph));
    if (fundamental.empty()) continue;
    // Offer single fundamental cycles and sums of two or three of them
    // (shuffled), so that dependent and support-vector cases both occur.
    std::vector<std::vector<int>> offers;
    std::uniform_int_distribution<int> pick(0, fundamental.size() - 1);
    for (int k = 0; k < 3 * static_cast<int>(fundamental.size()); ++k) {
      std::vector<int> sum;
      const int terms = 1 + k % 3;
      for (int t = 0; t < terms; ++t) {
        std::vector<int> next;
        const std::vector<int> add = Sorted(fundamental[pick(rng)]);
        std::set_symmetric_difference(sum.begin(), sum.end(), add.begin(),
                                      add.end(), std::back_inserter(next));
        sum = next;
      }
      if (!sum.empty()) offers.push_back(sum);
    }
    // Finally the fundamental cycles themselves: the result spans everything.
    for (const Cycle& cycle : fundamental) offers.push_back(Sorted(cycle));
    SupportVectorIndependenceTest test(graph);
    std::vector<std::vector<int>> accepted;
    for (const std::vector<int>& offer : offers) {
      std::vector<std::vector<int>> with = accepted;
      with.push_back(offer);
      const bool independent = testing::Gf2Rank(with, graph.NumEdges()) ==
                               static_cast<int>(with.size());
      ASSERT_EQ(test.TestAndAdd(offer), independent) << "trial " << trial;
      if (independent) accepted.push_back(offer);
      rejections += !independent;
    }
    EXPECT_EQ(test.num_accepted(), static_cast<int>(accepted.size()));
    EXPECT_EQ(test.num_accepted(), graph.CycleSpaceDimension());
    support_tests += test.num_support_vector_tests();
  }
  EXPECT_GT(support_tests, 1000);
  EXPECT_GT(rejections, 1000);
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
