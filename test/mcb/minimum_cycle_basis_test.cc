#include "cbpgo/mcb/minimum_cycle_basis.h"

#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"

namespace cbpgo {
namespace mcb {
namespace {

// cache_trees = false forces the two-pass (O(candidates) memory) scheme;
// truncate_trees = false one round of full trees (no deepening).
std::vector<Cycle> Mcb(const Graph& graph, int threads,
                       MinimumCycleBasisSummary* summary,
                       bool cache_trees = true, bool truncate_trees = true) {
  MinimumCycleBasisOptions options;
  options.num_threads = threads;
  options.truncate_trees = truncate_trees;
  if (!cache_trees) options.max_tree_cache_bytes = 0;
  return MinimumCycleBasis(graph, options, summary);
}

TEST(MinimumCycleBasis, EmptyAndAcyclicGraphs) {
  MinimumCycleBasisSummary summary;
  EXPECT_TRUE(Mcb(Graph(), 1, &summary).empty());
  EXPECT_TRUE(summary.success);
  Graph path(3);
  path.AddEdge(0, 1);
  path.AddEdge(1, 2);
  EXPECT_TRUE(Mcb(path, 1, &summary).empty());
  EXPECT_TRUE(summary.success);
  EXPECT_EQ(summary.nu, 0);
}

TEST(MinimumCycleBasis, SquareWithDiagonalUsesTriangles) {
  Graph graph(4);
  graph.AddEdge(0, 1);
  graph.AddEdge(1, 2);
  graph.AddEdge(2, 3);
  graph.AddEdge(3, 0);
  graph.AddEdge(0, 2);
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis = Mcb(graph, 1, &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(testing::ExpectCycleBasis(graph, basis), 6);
  EXPECT_EQ(summary.total_weight, 6);
}

TEST(MinimumCycleBasis, SelfLoopsParallelEdgesRingsAndTrees) {
  Graph graph(9);
  graph.AddEdge(0, 0);  // self-loop on an isolated vertex
  graph.AddEdge(1, 2);  // parallel pair
  graph.AddEdge(2, 1);
  graph.AddEdge(2, 3);  // dangling tree
  graph.AddEdge(4, 5);  // ring 4-5-6
  graph.AddEdge(5, 6);
  graph.AddEdge(6, 4);
  graph.AddEdge(7, 8);  // 2-cycle with a chain
  graph.AddEdge(8, 7);
  graph.AddEdge(7, 7);
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis = Mcb(graph, 2, &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(testing::ExpectCycleBasis(graph, basis), 1 + 2 + 3 + 2 + 1);
}

TEST(MinimumCycleBasis, WheelOfTwelveSpokesKeepsTriangles) {
  Graph graph(13);
  for (int i = 0; i < 12; ++i) {
    graph.AddEdge(12, i);
    graph.AddEdge(i, (i + 1) % 12);
  }
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis = Mcb(graph, 2, &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(testing::ExpectCycleBasis(graph, basis), 12 * 3);
}

TEST(MinimumCycleBasis, GridGraphBasisIsItsFaces) {
  const int k = 7;
  Graph graph(k * k);
  for (int r = 0; r < k; ++r) {
    for (int c = 0; c < k; ++c) {
      if (c + 1 < k) graph.AddEdge(r * k + c, r * k + c + 1);
      if (r + 1 < k) graph.AddEdge(r * k + c, (r + 1) * k + c);
    }
  }
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis = Mcb(graph, 2, &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(testing::ExpectCycleBasis(graph, basis), 4 * (k - 1) * (k - 1));
}

// The reference: every circuit enumerated, greedy GF(2) elimination.
TEST(MinimumCycleBasis, MatchesBruteForceOnRandomMultigraphs) {
  std::mt19937 rng(2021);
  int64_t total_nu = 0;
  int weighted_differs_from_length = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    testing::RandomGraphOptions options;
    // Unit, small (bucket queue) and huge (binary heap) weights.
    const int64_t kMaxWeights[] = {1, 3, 9, int64_t{1} << 40};
    options.max_weight = kMaxWeights[trial % 4];
    const Graph graph = testing::RandomGraph(options, &rng);
    MinimumCycleBasisSummary summary;
    // Full trees (one round, cache or two-pass) and the deepening.
    const bool truncate = trial % 4 >= 2;
    const std::vector<Cycle> basis =
        Mcb(graph, 1 + trial % 3, &summary, trial % 2 == 0, truncate);
    ASSERT_TRUE(summary.success) << summary.message;
    if (!truncate) {
      EXPECT_EQ(summary.trees_cached, trial % 2 == 0);
    }
    const int64_t weight = testing::ExpectCycleBasis(graph, basis);
    EXPECT_EQ(weight, summary.total_weight);
    ASSERT_EQ(weight, testing::BruteForceMinimumCycleBasisWeight(graph))
        << "trial " << trial;
    total_nu += summary.nu;
    int64_t length = 0;
    for (const Cycle& cycle : basis) length += cycle.size();
    weighted_differs_from_length += length != weight;
  }
  // The generator must exercise non-trivial bases, weighted ones too.
  EXPECT_GT(total_nu, 4000 * 3);
  EXPECT_GT(weighted_differs_from_length, 1000);
}

// A k x k grid with random weights 1-2, random diagonals and a few parallel
// edges: big enough (> 2e6 relaxations) for the thread cap to allow 3.
Graph RandomGrid(int k, std::mt19937* rng) {
  std::uniform_int_distribution<int> weight(1, 2);
  std::uniform_int_distribution<int> percent(0, 99);
  Graph graph(k * k);
  for (int r = 0; r < k; ++r) {
    for (int c = 0; c < k; ++c) {
      const int x = r * k + c;
      if (c + 1 < k) graph.AddEdge(x, x + 1, weight(*rng));
      if (r + 1 < k) graph.AddEdge(x, x + k, weight(*rng));
      if (r + 1 < k && c + 1 < k && percent(*rng) < 10) {
        graph.AddEdge(x, x + k + 1, weight(*rng));
      }
      if (c + 1 < k && percent(*rng) < 3) graph.AddEdge(x + 1, x, weight(*rng));
    }
  }
  return graph;
}

TEST(MinimumCycleBasis, ResultDoesNotDependOnThreadCount) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 2; ++trial) {
    const Graph graph = RandomGrid(33 + trial, &rng);
    MinimumCycleBasisSummary one, three, two_pass;
    const std::vector<Cycle> a = Mcb(graph, 1, &one);
    const std::vector<Cycle> b = Mcb(graph, 3, &three);
    const std::vector<Cycle> c = Mcb(graph, 2, &two_pass, false);
    ASSERT_TRUE(one.success && three.success && two_pass.success);
    EXPECT_EQ(one.num_threads, 1);
    EXPECT_EQ(three.num_threads, 3);
    EXPECT_EQ(two_pass.num_threads, 2);
    ASSERT_EQ(a.size(), b.size());
    ASSERT_EQ(a.size(), c.size());
    for (size_t i = 0; i < a.size(); ++i) {
      EXPECT_EQ(a[i], b[i]);
      EXPECT_EQ(a[i], c[i]);
    }
    EXPECT_EQ(testing::ExpectCycleBasis(graph, a), one.total_weight);
  }
}

// Iterative deepening against one round of full trees: the same weight (the
// late rounds may pick other cycles of equal weight) and a valid basis, on
// random multigraphs (parallel edges, self-loops, unit, small and huge
// weights), from several first radii; without late rounds, the same cycles.
TEST(MinimumCycleBasis, TruncatedTreesGiveTheFullTreesBasis) {
  std::mt19937 rng(77);
  int several_rounds = 0;
  for (int trial = 0; trial < 1500; ++trial) {
    testing::RandomGraphOptions graph_options;
    graph_options.max_vertices = 12;
    graph_options.max_edges = 24;
    const int64_t kMaxWeights[] = {1, 3, 9, int64_t{1} << 40};
    graph_options.max_weight = kMaxWeights[trial % 4];
    const Graph graph = testing::RandomGraph(graph_options, &rng);
    MinimumCycleBasisOptions options;
    options.num_threads = 1 + trial % 2;
    if (trial % 3 == 0) options.max_tree_cache_bytes = 0;
    options.truncate_trees = false;
    MinimumCycleBasisSummary full_summary, summary;
    const std::vector<Cycle> full =
        MinimumCycleBasis(graph, options, &full_summary);
    ASSERT_TRUE(full_summary.success) << full_summary.message;
    EXPECT_EQ(full_summary.num_rounds, 1);
    options.truncate_trees = true;
    options.initial_radius = trial % 5;  // 0: automatic
    const std::vector<Cycle> basis = MinimumCycleBasis(graph, options, &summary);
    ASSERT_TRUE(summary.success) << summary.message;
    EXPECT_EQ(summary.total_weight, full_summary.total_weight);
    EXPECT_EQ(testing::ExpectCycleBasis(graph, basis), summary.total_weight);
    ASSERT_EQ(basis.size(), full.size());
    if (summary.num_rounds == 1) {
      for (size_t i = 0; i < full.size(); ++i) {
        EXPECT_EQ(basis[i], full[i]) << "trial " << trial << " cycle " << i;
      }
    }
    several_rounds += summary.num_rounds > 1;
  }
  EXPECT_GT(several_rounds, 300);
}

// A circular ladder C_n x K_2: n squares and one n-cycle, whose weight n
// only a radius >= n / 2 reaches, so the deepening needs several rounds;
// and it stops there, at rank nu, with truncated trees.
TEST(MinimumCycleBasis, LongCycleForcesSeveralDeepeningRounds) {
  const int n = 64;
  Graph graph(2 * n);
  for (int i = 0; i < n; ++i) {
    graph.AddEdge(i, (i + 1) % n);
    graph.AddEdge(n + i, n + (i + 1) % n);
    graph.AddEdge(i, n + i);
  }
  MinimumCycleBasisOptions options;
  options.num_threads = 2;
  options.initial_radius = 1;
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis = MinimumCycleBasis(graph, options, &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(testing::ExpectCycleBasis(graph, basis), 4 * n + n);
  EXPECT_EQ(summary.total_weight, 4 * n + n);
  // R = 1, 2, 4, ..., 32: L = 3, 5, 9, 17, 33, 65 >= 64.
  EXPECT_EQ(summary.num_rounds, 6);
  EXPECT_EQ(summary.max_weight_covered, 65);
}

// K4 with a parallel edge of weight 100: the trees are complete at radius 1
// but the 2-cycle weighs 101 > L = 3, so a last round without a bound must
// follow.
TEST(MinimumCycleBasis, HeavyCycleBeyondCompleteTreesNeedsTheLastRound) {
  Graph graph(4);
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) graph.AddEdge(a, b);
  }
  graph.AddEdge(0, 1, 100);
  MinimumCycleBasisOptions options;
  options.num_threads = 1;
  options.initial_radius = 1;
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis = MinimumCycleBasis(graph, options, &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(testing::ExpectCycleBasis(graph, basis), 3 * 3 + 101);
  EXPECT_EQ(summary.num_rounds, 2);
  EXPECT_EQ(summary.max_weight_covered, -1);
}

TEST(MinimumCycleBasisSummary, ReportsNameTheNumbers) {
  Graph graph(3);
  graph.AddEdge(0, 1);
  graph.AddEdge(1, 2);
  graph.AddEdge(2, 0);
  graph.AddEdge(2, 0);
  MinimumCycleBasisSummary summary;
  Mcb(graph, 1, &summary);
  ASSERT_TRUE(summary.success);
  EXPECT_NE(summary.BriefReport().find("SUCCESS"), std::string::npos);
  EXPECT_NE(summary.BriefReport().find("nu=2"), std::string::npos);
  EXPECT_NE(summary.BriefReport().find("total_weight=5"), std::string::npos);
  const std::string full = summary.FullReport();
  for (const char* field :
       {"reduced vertices", "candidates", "isometric", "independence",
        "reconstruct", "total weight", "deepening rounds"}) {
    EXPECT_NE(full.find(field), std::string::npos) << field;
  }
  MinimumCycleBasisOptions bad;
  bad.num_threads = -1;
  EXPECT_TRUE(MinimumCycleBasis(graph, bad, &summary).empty());
  EXPECT_FALSE(summary.success);
  EXPECT_NE(summary.BriefReport().find("FAILURE"), std::string::npos);
  EXPECT_NE(summary.message.find("num_threads"), std::string::npos);
}

TEST(MinimumCycleBasis, FailsCleanlyUnderTheMemoryCap) {
  Graph graph(50);
  for (int i = 0; i < 50; ++i) {
    graph.AddEdge(i, (i + 1) % 50);
    graph.AddEdge(i, (i + 7) % 50);
  }
  MinimumCycleBasisOptions options;
  options.max_memory_bytes = 1000;
  MinimumCycleBasisSummary summary;
  EXPECT_TRUE(MinimumCycleBasis(graph, options, &summary).empty());
  EXPECT_FALSE(summary.success);
  EXPECT_NE(summary.message.find("memory"), std::string::npos);
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
