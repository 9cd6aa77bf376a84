#include "cbpgo/pose_graph_topology.h"

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

TEST(PoseGraphTopology, SparseIdsReversedAndParallelEdgesKeepFileOrder) {
  const std::string path =
      std::string(CBPGO_BINARY_DIR) + "/pose_graph_topology_test.g2o";
  {
    std::ofstream out(path);
    out << "VERTEX_SE2 10 0 0 0\nVERTEX_SE2 30 1 0 0\nVERTEX_SE2 20 2 0 0\n"
           "VERTEX_SE2 40 3 0 0\n"
           "EDGE_SE2 10 20 1 0 0 1 0 0 1 0 1\n"
           "EDGE_SE2 30 20 1 0 0 1 0 0 1 0 1\n"
           "EDGE_SE2 20 30 1 0 0 1 0 0 1 0 1\n";
  }
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(ReadPoseGraphFile(path, &file, &error)) << error;
  std::vector<int> ids;
  const mcb::Graph graph = PoseGraphTopology(file, &ids);
  EXPECT_EQ(ids, (std::vector<int>{10, 20, 30, 40}));  // 40: isolated vertex
  ASSERT_EQ(graph.NumVertices(), 4);
  ASSERT_EQ(graph.NumEdges(), 3);
  EXPECT_EQ(graph.edge(0).u, 0);  // 10 -> 20
  EXPECT_EQ(graph.edge(0).v, 1);
  EXPECT_EQ(graph.edge(1).u, 2);  // 30 -> 20, reversed
  EXPECT_EQ(graph.edge(1).v, 1);
  EXPECT_EQ(graph.edge(2).u, 1);  // 20 -> 30, parallel to edge 1
  EXPECT_EQ(graph.edge(2).v, 2);
  EXPECT_EQ(graph.CycleSpaceDimension(), 1);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace cbpgo
