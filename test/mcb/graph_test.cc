#include "cbpgo/mcb/graph.h"

#include <string>
#include <vector>

#include "gtest/gtest.h"

namespace cbpgo {
namespace mcb {
namespace {

TEST(Graph, EdgesKeepInsertionOrderAndAdjacency) {
  Graph graph(3);
  EXPECT_EQ(graph.AddEdge(0, 1), 0);
  EXPECT_EQ(graph.AddEdge(1, 2, 5), 1);
  EXPECT_EQ(graph.AddEdge(1, 2), 2);  // parallel
  EXPECT_EQ(graph.AddEdge(2, 2), 3);  // self-loop
  EXPECT_EQ(graph.NumEdges(), 4);
  EXPECT_EQ(graph.edge(1).weight, 5);
  EXPECT_EQ(graph.Degree(0), 1);
  EXPECT_EQ(graph.Degree(1), 3);
  EXPECT_EQ(graph.Degree(2), 4);  // self-loop counts twice
  ASSERT_EQ(graph.Incident(1).size(), 3u);
  EXPECT_EQ(graph.Incident(1)[0].edge, 0);
  EXPECT_EQ(graph.Incident(1)[0].neighbor, 0);
  EXPECT_EQ(graph.Incident(1)[2].edge, 2);
  EXPECT_EQ(graph.Opposite(1, 2), 1);
  EXPECT_EQ(graph.Opposite(3, 2), 2);
  EXPECT_EQ(graph.DirectionFrom(0, 1), -1);
  EXPECT_EQ(graph.Tail(OrientedEdge{1, -1}), 2);
  EXPECT_EQ(graph.Head(OrientedEdge{1, -1}), 1);
}

TEST(Graph, ComponentsAndCycleSpaceDimension) {
  Graph graph(6);
  graph.AddEdge(4, 5);
  graph.AddEdge(0, 1);
  graph.AddEdge(1, 0);
  graph.AddEdge(3, 3);
  std::vector<int> component;
  EXPECT_EQ(graph.ConnectedComponents(&component), 4);
  EXPECT_EQ(component, (std::vector<int>{0, 0, 1, 2, 3, 3}));
  // 4 edges - 6 vertices + 4 components: the 2-cycle and the self-loop.
  EXPECT_EQ(graph.CycleSpaceDimension(), 2);
}

TEST(Graph, IsCycleAcceptsClosedWalksOnly) {
  Graph graph(3);
  graph.AddEdge(0, 1);  // 0
  graph.AddEdge(1, 2);  // 1
  graph.AddEdge(0, 2);  // 2
  graph.AddEdge(0, 1);  // 3, parallel to 0
  graph.AddEdge(2, 2);  // 4, self-loop
  std::string why;
  EXPECT_TRUE(graph.IsCycle({{0, 1}, {1, 1}, {2, -1}}, &why)) << why;
  EXPECT_TRUE(graph.IsCycle({{2, 1}, {1, -1}, {0, -1}}, &why)) << why;
  EXPECT_TRUE(graph.IsCycle({{0, 1}, {3, -1}}, &why)) << why;
  EXPECT_TRUE(graph.IsCycle({{4, 1}}, &why)) << why;
  EXPECT_FALSE(graph.IsCycle({}, &why));
  EXPECT_FALSE(graph.IsCycle({{0, 1}, {1, 1}, {2, 1}}, &why));  // wrong way
  EXPECT_FALSE(graph.IsCycle({{0, 1}, {0, -1}}, &why));         // repeated edge
  EXPECT_FALSE(graph.IsCycle({{0, 1}, {1, 1}}, &why));          // not closed
  EXPECT_FALSE(graph.IsCycle({{7, 1}}, &why));
}

TEST(Graph, WeightSumsEdgeWeights) {
  Graph graph(2);
  graph.AddEdge(0, 1, 3);
  graph.AddEdge(0, 1, 4);
  EXPECT_EQ(graph.Weight({{0, 1}, {1, -1}}), 7);
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
