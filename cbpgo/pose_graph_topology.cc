#include "cbpgo/pose_graph_topology.h"

#include <utility>
#include <vector>

namespace cbpgo {
namespace {

template <typename Graph>
void Collect(const Graph& graph, std::vector<std::pair<int, int>>* pairs,
             std::vector<int>* ids) {
  for (const auto& c : graph.constraints) {
    pairs->emplace_back(c.id_begin, c.id_end);
  }
  for (const auto& pose : graph.poses) ids->push_back(pose.first);
}

}  // namespace

mcb::Graph PoseGraphTopology(const PoseGraphFile& file,
                             std::vector<int>* vertex_ids) {
  std::vector<std::pair<int, int>> pairs;
  std::vector<int> ids;
  if (file.dimension == 2) {
    Collect(file.graph2d, &pairs, &ids);
  } else {
    Collect(file.graph3d, &pairs, &ids);
  }
  return mcb::GraphFromIdPairs(pairs, ids, vertex_ids);
}

}  // namespace cbpgo
