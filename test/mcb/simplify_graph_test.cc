#include "cbpgo/mcb/simplify_graph.h"

#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"

namespace cbpgo {
namespace mcb {
namespace {

TEST(SimplifyGraph, PrunesTreesAndSmoothsChains) {
  // Theta graph: 0 and 1 joined by three chains of lengths 1, 2 and 3, plus
  // a dangling tree 1-6-7, 6-8.
  Graph graph(9);
  graph.AddEdge(0, 1);  // 0: chain of length 1
  graph.AddEdge(0, 2);  // 1
  graph.AddEdge(2, 1);  // 2: chain 0-2-1
  graph.AddEdge(1, 3);  // 3
  graph.AddEdge(3, 4);  // 4
  graph.AddEdge(0, 4);  // 5: chain 1-3-4-0
  graph.AddEdge(1, 6);  // 6: tree
  graph.AddEdge(6, 7);  // 7
  graph.AddEdge(6, 8);  // 8
  const SimplifiedGraph simplified = SimplifyGraph(graph);
  ASSERT_EQ(simplified.graph.NumVertices(), 2);
  ASSERT_EQ(simplified.graph.NumEdges(), 3);
  EXPECT_EQ(simplified.original_vertex, (std::vector<int>{0, 1}));
  EXPECT_EQ(simplified.graph.CycleSpaceDimension(),
            graph.CycleSpaceDimension());
  int64_t total = 0;
  for (int e = 0; e < 3; ++e) {
    const Edge& edge = simplified.graph.edge(e);
    const Path& chain = simplified.chains[e];
    EXPECT_EQ(edge.weight, static_cast<int64_t>(chain.size()));
    EXPECT_EQ(graph.Tail(chain.front()), simplified.original_vertex[edge.u]);
    EXPECT_EQ(graph.Head(chain.back()), simplified.original_vertex[edge.v]);
    total += edge.weight;
  }
  EXPECT_EQ(total, 6);
}

TEST(SimplifyGraph, RingsBecomeSelfLoopsAndSelfLoopsStay) {
  Graph graph(7);
  graph.AddEdge(3, 4);  // ring 2-3-4
  graph.AddEdge(4, 2);
  graph.AddEdge(2, 3);
  graph.AddEdge(5, 5);  // lone self-loop
  graph.AddEdge(0, 1);  // a 2-cycle of parallel edges: a ring too
  graph.AddEdge(1, 0);
  const SimplifiedGraph simplified = SimplifyGraph(graph);
  // Kept: 0 (smallest of its ring), 2 (smallest of its ring), 5.
  EXPECT_EQ(simplified.original_vertex, (std::vector<int>{0, 2, 5}));
  ASSERT_EQ(simplified.graph.NumEdges(), 3);
  for (int e = 0; e < 3; ++e) {
    EXPECT_EQ(simplified.graph.edge(e).u, simplified.graph.edge(e).v);
  }
  EXPECT_EQ(simplified.graph.edge(0).weight, 2);
  EXPECT_EQ(simplified.graph.edge(1).weight, 3);
  EXPECT_EQ(simplified.graph.edge(2).weight, 1);
}

TEST(SimplifyGraph, AcyclicGraphVanishes) {
  Graph graph(5);
  graph.AddEdge(0, 1);
  graph.AddEdge(1, 2);
  graph.AddEdge(1, 3);
  const SimplifiedGraph simplified = SimplifyGraph(graph);
  EXPECT_EQ(simplified.graph.NumVertices(), 0);
  EXPECT_EQ(simplified.graph.NumEdges(), 0);
}

// On random multigraphs: ν is kept, no vertex of degree < 3 remains except a
// vertex whose only edge is a self-loop, weights are chain weights, every
// original edge on a cycle is in exactly one chain, and cycles map back to
// closed walks of the same weight.
TEST(SimplifyGraph, RandomGraphsKeepTheCycleSpace) {
  std::mt19937 rng(17);
  testing::RandomGraphOptions options;
  options.max_vertices = 12;
  options.max_edges = 16;
  for (int trial = 0; trial < 1000; ++trial) {
    options.max_weight = trial % 2 ? 4 : 1;
    const Graph graph = testing::RandomGraph(options, &rng);
    const SimplifiedGraph simplified = SimplifyGraph(graph);
    const Graph& reduced = simplified.graph;
    EXPECT_EQ(reduced.CycleSpaceDimension(), graph.CycleSpaceDimension());
    std::vector<int> uses(graph.NumEdges(), 0);
    for (int e = 0; e < reduced.NumEdges(); ++e) {
      int64_t weight = 0;
      for (const OrientedEdge& o : simplified.chains[e]) {
        ++uses[o.edge];
        weight += graph.edge(o.edge).weight;
      }
      EXPECT_EQ(weight, reduced.edge(e).weight);
      // The chain is a walk between the two kept end vertices.
      Cycle closed = simplified.chains[e];
      EXPECT_EQ(graph.Tail(closed.front()),
                simplified.original_vertex[reduced.edge(e).u]);
      EXPECT_EQ(graph.Head(closed.back()),
                simplified.original_vertex[reduced.edge(e).v]);
    }
    for (int x = 0; x < reduced.NumVertices(); ++x) {
      bool self_loop = false;
      for (const Incidence& i : reduced.Incident(x))
        self_loop |= i.neighbor == x;
      EXPECT_TRUE(reduced.Degree(x) >= 3 ||
                  (self_loop && reduced.Degree(x) == 2))
          << "vertex " << x << " degree " << reduced.Degree(x);
    }
    for (int e = 0; e < graph.NumEdges(); ++e) EXPECT_LE(uses[e], 1);
    // Round trip of every reduced self-loop and 2-cycle of parallel edges.
    for (int e = 0; e < reduced.NumEdges(); ++e) {
      if (reduced.edge(e).u != reduced.edge(e).v) continue;
      const Cycle cycle = ReconstructCycle(simplified, {{e, 1}});
      std::string why;
      EXPECT_TRUE(graph.IsCycle(cycle, &why)) << why;
      EXPECT_EQ(graph.Weight(cycle), reduced.edge(e).weight);
    }
    for (int e = 0; e < reduced.NumEdges(); ++e) {
      for (int f = e + 1; f < reduced.NumEdges(); ++f) {
        const Edge& a = reduced.edge(e);
        const Edge& b = reduced.edge(f);
        if (a.u == a.v ||
            !((a.u == b.u && a.v == b.v) || (a.u == b.v && a.v == b.u))) {
          continue;
        }
        const int back = a.u == b.u ? -1 : 1;
        const Cycle cycle = ReconstructCycle(simplified, {{e, 1}, {f, back}});
        std::string why;
        EXPECT_TRUE(graph.IsCycle(cycle, &why)) << why;
        EXPECT_EQ(graph.Weight(cycle), a.weight + b.weight);
      }
    }
  }
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
