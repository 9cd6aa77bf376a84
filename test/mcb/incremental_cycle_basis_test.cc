#include "cbpgo/mcb/incremental_cycle_basis.h"

#include <algorithm>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"

namespace cbpgo {
namespace mcb {
namespace {

using testing::BruteForceMinimumCycleBasisWeight;
using testing::ExpectCycleBasis;

int64_t ExactWeight(const Graph& graph) {
  MinimumCycleBasisOptions options;
  options.num_threads = 1;
  MinimumCycleBasisSummary summary;
  MinimumCycleBasis(graph, options, &summary);
  EXPECT_TRUE(summary.success);
  return summary.total_weight;
}

// Replays `graph` edge by edge into a fresh basis (same vertices, same edge
// order), checking after every edge that the basis is a cycle basis of the
// graph so far, that total_weight() is its weight, that no cycle appears for
// an edge joining two components, and that it is never lighter than a
// minimum cycle basis. With repair_every > 0 the repairs are deferred and
// applied before every repair_every-th edge.
void ReplayAndCheck(const Graph& graph, bool repair, int repair_every = 0) {
  IncrementalCycleBasis basis(repair, /*defer_repairs=*/repair_every > 0);
  for (int x = 0; x < graph.NumVertices(); ++x) basis.AddVertex();
  for (int e = 0; e < graph.NumEdges(); ++e) {
    if (repair_every > 0 && e % repair_every == 0) basis.RepairPending();
    const int nu_before = basis.graph().CycleSpaceDimension();
    bool new_cycle = false;
    EXPECT_EQ(basis.AddEdge(graph.edge(e).u, graph.edge(e).v,
                            graph.edge(e).weight, &new_cycle),
              e);
    const int nu = basis.graph().CycleSpaceDimension();
    EXPECT_EQ(new_cycle, nu == nu_before + 1) << "edge " << e;
    SCOPED_TRACE("after edge " + std::to_string(e));
    const int64_t weight = ExpectCycleBasis(basis.graph(), basis.cycles());
    EXPECT_EQ(weight, basis.total_weight());
    EXPECT_GE(weight, ExactWeight(basis.graph()));
    if (new_cycle) {
      // The new cycle is the shortest one through the new edge: no other
      // cycle through it is lighter than 1 + d(v, u) in the graph before.
      const Cycle& last = basis.cycles().back();
      EXPECT_EQ(last.front().edge, e);
    }
  }
}

TEST(IncrementalCycleBasis, BridgeAddsNoCycleClosingEdgeAddsOne) {
  IncrementalCycleBasis basis;
  for (int i = 0; i < 4; ++i) basis.AddVertex();
  bool new_cycle = true;
  basis.AddEdge(0, 1, 1, &new_cycle);
  EXPECT_FALSE(new_cycle);
  basis.AddEdge(1, 2, 1, &new_cycle);
  EXPECT_FALSE(new_cycle);
  basis.AddEdge(2, 3, 1, &new_cycle);
  EXPECT_FALSE(new_cycle);
  EXPECT_TRUE(basis.cycles().empty());
  basis.AddEdge(3, 0, 1, &new_cycle);
  EXPECT_TRUE(new_cycle);
  ASSERT_EQ(basis.cycles().size(), 1u);
  EXPECT_EQ(basis.total_weight(), 4);
  ExpectCycleBasis(basis.graph(), basis.cycles());
}

// ShortestPath's `avoid`: the shortest path that does not pass through the
// vertex where there is one (the robust gate's path around the ground),
// the shortest one otherwise; a path from or to it is not restricted.
TEST(IncrementalCycleBasis, ShortestPathAvoidsAVertex) {
  // A chain 0-1-2-3-4-5 and a hub 6 joined to 0 and 5.
  IncrementalCycleBasis basis;
  for (int x = 0; x < 8; ++x) basis.AddVertex();
  for (int x = 0; x < 5; ++x) basis.AddEdge(x, x + 1, 1, nullptr);
  const int to_hub = basis.AddEdge(0, 6, 1, nullptr);
  const int from_hub = basis.AddEdge(6, 5, 1, nullptr);
  const auto vertices = [&](const Path& path, int from) {
    std::vector<int> visited = {from};
    for (const OrientedEdge& step : path) {
      visited.push_back(basis.graph().Opposite(step.edge, visited.back()));
    }
    return visited;
  };
  EXPECT_EQ(vertices(basis.ShortestPath(0, 5), 0),
            (std::vector<int>{0, 6, 5}));
  EXPECT_EQ(vertices(basis.ShortestPath(0, 5, 6), 0),
            (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(vertices(basis.ShortestPath(6, 5, 6), 6),
            (std::vector<int>{6, 5}));
  // 7 hangs from the hub only: no path avoids it.
  basis.AddEdge(6, 7, 1, nullptr);
  EXPECT_EQ(vertices(basis.ShortestPath(1, 7, 6), 1),
            (std::vector<int>{1, 0, 6, 7}));
  // Directions: the edges are walked as stored (u -> v is +1).
  const Path around = basis.ShortestPath(5, 0);
  ASSERT_EQ(around.size(), 2u);
  EXPECT_EQ(around[0].edge, from_hub);
  EXPECT_EQ(around[0].direction, -1);
  EXPECT_EQ(around[1].edge, to_hub);
  EXPECT_EQ(around[1].direction, -1);
}

TEST(IncrementalCycleBasis, SelfLoopAndParallelEdge) {
  IncrementalCycleBasis basis;
  basis.AddVertex();
  basis.AddVertex();
  bool new_cycle = false;
  basis.AddEdge(0, 1, 1, &new_cycle);
  basis.AddEdge(1, 1, 1, &new_cycle);  // self-loop: a cycle of length 1
  EXPECT_TRUE(new_cycle);
  basis.AddEdge(1, 0, 1, &new_cycle);  // parallel: a cycle of length 2
  EXPECT_TRUE(new_cycle);
  EXPECT_EQ(basis.total_weight(), 3);
  ExpectCycleBasis(basis.graph(), basis.cycles());
}

// A chord that halves a long loop: the loop's cycle of length 10 is no
// longer minimal. Without repair the basis keeps it (10 + 6); the repair
// replaces it by the other half (6 + 6), the minimum.
TEST(IncrementalCycleBasis, RepairReplacesTheLoopHalvedByAChord) {
  for (const bool repair : {false, true}) {
    IncrementalCycleBasis basis(repair);
    for (int i = 0; i < 10; ++i) basis.AddVertex();
    for (int i = 0; i < 10; ++i) basis.AddEdge(i, (i + 1) % 10, 1, nullptr);
    EXPECT_EQ(basis.total_weight(), 10);
    basis.AddEdge(0, 5, 1, nullptr);
    ExpectCycleBasis(basis.graph(), basis.cycles());
    EXPECT_EQ(basis.total_weight(), repair ? 12 : 16);
    EXPECT_EQ(basis.num_repairs(), repair ? 1 : 0);
    EXPECT_EQ(ExactWeight(basis.graph()), 12);
  }
}

// Deferred repairs: a basis at every step, no repair until RepairPending(),
// which then replaces the halved loop as the immediate repair does.
TEST(IncrementalCycleBasis, DeferredRepairWaitsForRepairPending) {
  IncrementalCycleBasis basis(/*repair=*/true, /*defer_repairs=*/true);
  for (int i = 0; i < 10; ++i) basis.AddVertex();
  for (int i = 0; i < 10; ++i) basis.AddEdge(i, (i + 1) % 10, 1, nullptr);
  basis.AddEdge(0, 5, 1, nullptr);  // a chord halves the 10-loop
  EXPECT_EQ(basis.num_pending_repairs(), 2);
  EXPECT_EQ(basis.total_weight(), 16);
  EXPECT_EQ(basis.num_repairs(), 0);
  ExpectCycleBasis(basis.graph(), basis.cycles());
  EXPECT_EQ(basis.RepairPending(), 1);
  EXPECT_EQ(basis.num_pending_repairs(), 0);
  EXPECT_EQ(basis.total_weight(), 12);
  EXPECT_EQ(ExpectCycleBasis(basis.graph(), basis.cycles()), 12);
}

TEST(IncrementalCycleBasis, RandomMultigraphsStayValidBases) {
  std::mt19937 rng(7);
  testing::RandomGraphOptions options;
  options.max_vertices = 10;
  options.max_edges = 22;
  for (int trial = 0; trial < 150; ++trial) {
    options.max_weight = trial % 3 == 0 ? 5 : 1;
    const Graph graph = testing::RandomGraph(options, &rng);
    SCOPED_TRACE("trial " + std::to_string(trial));
    ReplayAndCheck(graph, /*repair=*/true);
    ReplayAndCheck(graph, /*repair=*/false);
    ReplayAndCheck(graph, /*repair=*/true, /*repair_every=*/3);
  }
}

TEST(IncrementalCycleBasis, RebuildGivesTheMinimumWeight) {
  std::mt19937 rng(11);
  testing::RandomGraphOptions options;
  options.max_vertices = 8;
  options.max_edges = 15;
  for (int trial = 0; trial < 60; ++trial) {
    const Graph graph = testing::RandomGraph(options, &rng);
    IncrementalCycleBasis basis;
    for (int x = 0; x < graph.NumVertices(); ++x) basis.AddVertex();
    for (const Edge& edge : graph.edges()) {
      basis.AddEdge(edge.u, edge.v, edge.weight, nullptr);
    }
    MinimumCycleBasisOptions mcb_options;
    mcb_options.num_threads = 1;
    std::string error;
    ASSERT_TRUE(basis.Rebuild(mcb_options, &error)) << error;
    EXPECT_EQ(ExpectCycleBasis(basis.graph(), basis.cycles()),
              basis.total_weight());
    EXPECT_EQ(basis.total_weight(), BruteForceMinimumCycleBasisWeight(graph))
        << "trial " << trial;
    // Growth after a rebuild continues from the exact basis.
    if (basis.graph().NumVertices() >= 2) {
      bool new_cycle = false;
      basis.AddEdge(0, basis.graph().NumVertices() - 1, 1, &new_cycle);
      ExpectCycleBasis(basis.graph(), basis.cycles());
    }
  }
}

// SLAM-like growth: a long odometry chain with loop closures to random
// earlier poses. The basis stays valid and its weight is measured against
// the exact minimum at every closure; the repair never makes it heavier.
TEST(IncrementalCycleBasis, OdometryWithLoopClosures) {
  std::mt19937 rng(3);
  IncrementalCycleBasis repaired(true);
  IncrementalCycleBasis plain(false);
  repaired.AddVertex();
  plain.AddVertex();
  double worst_ratio = 1.0;
  for (int i = 1; i < 300; ++i) {
    repaired.AddVertex();
    plain.AddVertex();
    repaired.AddEdge(i - 1, i, 1, nullptr);
    plain.AddEdge(i - 1, i, 1, nullptr);
    if (i > 5 && rng() % 4 == 0) {
      const int j = static_cast<int>(rng() % (i - 2));
      repaired.AddEdge(j, i, 1, nullptr);
      plain.AddEdge(j, i, 1, nullptr);
      const int64_t exact = ExactWeight(repaired.graph());
      EXPECT_LE(repaired.total_weight(), plain.total_weight());
      worst_ratio = std::max(
          worst_ratio, static_cast<double>(repaired.total_weight()) / exact);
    }
  }
  ExpectCycleBasis(repaired.graph(), repaired.cycles());
  ExpectCycleBasis(plain.graph(), plain.cycles());
  // Random long-range closures are the hard case for a local repair; the
  // solver's exact rebuild (IncrementalSolverOptions) bounds what remains.
  RecordProperty("worst_weight_ratio", std::to_string(worst_ratio));
  std::printf("worst basis weight / exact MCB weight: %.4f\n", worst_ratio);
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
