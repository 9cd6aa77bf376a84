// Loading the topology of a dataset file as an mcb::Graph, for the tests.

#ifndef CBPGO_TEST_MCB_DATASET_GRAPH_H_
#define CBPGO_TEST_MCB_DATASET_GRAPH_H_

#include <string>
#include <utility>
#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/graph.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace mcb {
namespace testing {

// Edge k = the k-th edge line of the file; vertices = all ids.
inline Graph LoadTopology(const std::string& path) {
  PoseGraphFile file;
  std::string error;
  EXPECT_TRUE(ReadPoseGraphFile(path, &file, &error)) << error;
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> ids;
  if (file.dimension == 2) {
    for (const auto& c : file.graph2d.constraints) {
      pairs.emplace_back(c.id_begin, c.id_end);
    }
    for (const auto& pose : file.graph2d.poses) ids.push_back(pose.first);
  } else {
    for (const auto& c : file.graph3d.constraints) {
      pairs.emplace_back(c.id_begin, c.id_end);
    }
    for (const auto& pose : file.graph3d.poses) ids.push_back(pose.first);
  }
  return GraphFromIdPairs(pairs, ids, nullptr);
}

}  // namespace testing
}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_TEST_MCB_DATASET_GRAPH_H_
