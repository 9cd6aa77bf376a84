#include "cbpgo/mcb/isometric_cycles.h"

#include <algorithm>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "cbpgo/mcb/lex_dijkstra.h"
#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"

namespace cbpgo {
namespace mcb {
namespace {

// All circuits (connected, 2-regular edge sets) of a tiny graph, as bit masks.
std::vector<uint32_t> Circuits(const Graph& graph) {
  std::vector<uint32_t> circuits;
  const int m = graph.NumEdges();
  for (uint32_t mask = 1; mask < (uint32_t{1} << m); ++mask) {
    Graph sub(graph.NumVertices());
    for (int e = 0; e < m; ++e) {
      if (mask >> e & 1) sub.AddEdge(graph.edge(e).u, graph.edge(e).v);
    }
    bool ok = true;
    int touched = 0;
    for (int x = 0; x < sub.NumVertices(); ++x) {
      ok &= sub.Degree(x) == 0 || sub.Degree(x) == 2;
      touched += sub.Degree(x) > 0;
    }
    // Connected on its touched vertices: components = untouched + 1.
    if (ok &&
        sub.ConnectedComponents(nullptr) == sub.NumVertices() - touched + 1) {
      circuits.push_back(mask);
    }
  }
  return circuits;
}

// Isometric by definition [79]: for every two vertices a, b of C the chosen
// (lexicographic) path P_ab lies in C.
bool IsIsometric(const Graph& graph, const LexDijkstraOptions& options,
                 uint32_t mask) {
  std::set<int> vertices;
  for (int e = 0; e < graph.NumEdges(); ++e) {
    if (mask >> e & 1) {
      vertices.insert(graph.edge(e).u);
      vertices.insert(graph.edge(e).v);
    }
  }
  LexDijkstra tree(graph, options);
  for (const int a : vertices) {
    tree.Run(a);
    for (const int b : vertices) {
      for (const OrientedEdge& o : tree.PathTo(b)) {
        if (!(mask >> o.edge & 1)) return false;
      }
    }
  }
  return true;
}

TEST(IsometricCycles, MatchBruteForceIsometricCircuits) {
  std::mt19937 rng(99);
  testing::RandomGraphOptions options;
  options.max_vertices = 7;
  options.max_edges = 11;
  int total = 0;
  for (int trial = 0; trial < 600; ++trial) {
    options.max_weight = trial % 2 ? 1 : 4;
    const Graph graph = testing::RandomGraph(options, &rng);
    // With and without the perturbation: both are consistent path sets.
    IsometricCyclesOptions isometric_options;
    isometric_options.shortest_paths.perturb = trial % 4 < 2;
    std::multiset<uint32_t> expected;
    for (const uint32_t mask : Circuits(graph)) {
      if (IsIsometric(graph, isometric_options.shortest_paths, mask)) {
        expected.insert(mask);
      }
    }
    isometric_options.num_threads = 1 + trial % 2;
    isometric_options.max_tree_cache_bytes = trial % 3 == 0 ? 0 : 1 << 20;
    std::vector<IsometricCycle> cycles;
    IsometricCyclesStatistics statistics;
    std::string error;
    ASSERT_TRUE(ComputeIsometricCycles(graph, isometric_options, &cycles,
                                       &statistics, &error))
        << error;
    std::multiset<uint32_t> found;
    int64_t previous_weight = 0;
    for (const IsometricCycle& cycle : cycles) {
      std::string why;
      EXPECT_TRUE(graph.IsCycle(cycle.walk, &why)) << why;
      EXPECT_EQ(graph.Weight(cycle.walk), cycle.weight);
      EXPECT_GE(cycle.weight, previous_weight);  // sorted by weight
      previous_weight = cycle.weight;
      EXPECT_TRUE(std::is_sorted(cycle.edges.begin(), cycle.edges.end()));
      uint32_t mask = 0;
      for (const int e : cycle.edges) mask |= uint32_t{1} << e;
      found.insert(mask);
    }
    // Exactly one representation per isometric cycle, nothing else.
    EXPECT_EQ(found, expected) << "trial " << trial;
    total += static_cast<int>(expected.size());
  }
  EXPECT_GT(total, 1000);
}

// Weight bands with truncated trees: their concatenation is the full list,
// cycle by cycle and in order, with and without the tree cache.
TEST(IsometricCycles, WeightBandsConcatenateToTheFullList) {
  std::mt19937 rng(41);
  testing::RandomGraphOptions options;
  options.max_vertices = 14;
  options.max_edges = 30;
  for (int trial = 0; trial < 300; ++trial) {
    const int64_t kMaxWeights[] = {1, 2, 5, int64_t{1} << 40};
    options.max_weight = kMaxWeights[trial % 4];
    const Graph graph = testing::RandomGraph(options, &rng);
    IsometricCyclesOptions isometric_options;
    isometric_options.num_threads = 1 + trial % 2;
    isometric_options.max_tree_cache_bytes = trial % 3 == 0 ? 0 : 1 << 20;
    std::vector<IsometricCycle> full, band;
    IsometricCyclesStatistics statistics;
    std::string error;
    ASSERT_TRUE(ComputeIsometricCycles(graph, isometric_options, &full,
                                       &statistics, &error));
    EXPECT_FALSE(statistics.trees_truncated);
    std::vector<IsometricCycle> concatenated;
    // Bands (L/2, L] from L = 1 (or a random bound for huge weights).
    int64_t covered = 0;
    int64_t bound = trial % 4 == 3 ? int64_t{1} << 38 : 1;
    bool truncated = true;
    while (truncated) {
      isometric_options.min_weight_exclusive = covered;
      isometric_options.max_weight = bound;
      ASSERT_TRUE(ComputeIsometricCycles(graph, isometric_options, &band,
                                         &statistics, &error));
      for (const IsometricCycle& cycle : band) {
        EXPECT_GT(cycle.weight, covered);
        EXPECT_LE(cycle.weight, bound);
        concatenated.push_back(cycle);
      }
      truncated = statistics.trees_truncated;
      covered = bound;
      bound = 2 * bound + 1;
    }
    // Complete trees: nothing heavier than the last band... except cycles
    // through heavy edges beyond it, which the caller gets with no bound.
    isometric_options.min_weight_exclusive = covered;
    isometric_options.max_weight = LexDijkstra::kNoRadius;
    ASSERT_TRUE(ComputeIsometricCycles(graph, isometric_options, &band,
                                       &statistics, &error));
    concatenated.insert(concatenated.end(), band.begin(), band.end());
    ASSERT_EQ(concatenated.size(), full.size()) << "trial " << trial;
    for (size_t i = 0; i < full.size(); ++i) {
      EXPECT_EQ(concatenated[i].weight, full[i].weight);
      EXPECT_EQ(concatenated[i].source, full[i].source);
      EXPECT_EQ(concatenated[i].edge, full[i].edge);
      EXPECT_EQ(concatenated[i].edges, full[i].edges);
    }
  }
}

TEST(IsometricCycles, HortonCandidatesAreNonDegenerateSimpleCycles) {
  // K4 plus a parallel edge: every candidate C(x, e) must be a simple cycle.
  Graph graph(4);
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) graph.AddEdge(a, b);
  }
  graph.AddEdge(0, 1);
  LexDijkstra tree(graph);
  for (int x = 0; x < 4; ++x) {
    tree.Run(x);
    std::vector<HortonCandidate> candidates;
    AppendHortonCandidates(graph, tree, &candidates);
    EXPECT_FALSE(candidates.empty());
    // The band version with no bound finds the same, in the same order.
    std::vector<HortonCandidate> band;
    AppendHortonCandidatesInBand(graph, tree, 0, LexDijkstra::kNoRadius,
                                 &band);
    ASSERT_EQ(band.size(), candidates.size());
    for (size_t i = 0; i < band.size(); ++i) {
      EXPECT_EQ(band[i].edge, candidates[i].edge);
      EXPECT_EQ(band[i].weight, candidates[i].weight);
      EXPECT_EQ(band[i].first_edge_u, candidates[i].first_edge_u);
      EXPECT_EQ(band[i].first_edge_v, candidates[i].first_edge_v);
      EXPECT_EQ(band[i].length, candidates[i].length);
    }
    for (const HortonCandidate& c : candidates) {
      const Edge& e = graph.edge(c.edge);
      Cycle cycle = tree.PathTo(e.u);
      cycle.push_back(OrientedEdge{c.edge, 1});
      const Path back = tree.PathTo(e.v);
      for (auto it = back.rbegin(); it != back.rend(); ++it) {
        cycle.push_back(OrientedEdge{it->edge, -it->direction});
      }
      std::string why;
      EXPECT_TRUE(graph.IsCycle(cycle, &why)) << why;
      EXPECT_EQ(static_cast<int>(cycle.size()), c.length);
      EXPECT_EQ(graph.Weight(cycle), c.weight);
    }
  }
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
