// Loading the topology of a dataset file as an mcb::Graph, for the tests.

#ifndef CBPGO_TEST_MCB_DATASET_GRAPH_H_
#define CBPGO_TEST_MCB_DATASET_GRAPH_H_

#include <string>
#include <utility>
#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/graph.h"
#include "cbpgo/pose_graph_topology.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace mcb {
namespace testing {

// Edge k = the k-th edge line of the file; vertices = all ids.
inline Graph LoadTopology(const std::string& path) {
  PoseGraphFile file;
  std::string error;
  EXPECT_TRUE(ReadPoseGraphFile(path, &file, &error)) << error;
  return PoseGraphTopology(file, nullptr);
}

}  // namespace testing
}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_TEST_MCB_DATASET_GRAPH_H_
