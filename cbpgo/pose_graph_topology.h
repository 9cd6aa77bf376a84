// The topology of a pose graph as an mcb::Graph, for cycle bases.
//
// Vertices are all ids of the file (VERTEX lines and edge endpoints), dense
// index = rank of the id in ascending order (vertex_ids[index] = id). Edge k
// is the k-th constraint in file order, added as (id_begin, id_end) with
// weight 1, so a cycle's OrientedEdge{k, +1} walks constraint k from id_begin
// to id_end, the direction of its measurement.

#ifndef CBPGO_POSE_GRAPH_TOPOLOGY_H_
#define CBPGO_POSE_GRAPH_TOPOLOGY_H_

#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/graph.h"

namespace cbpgo {

// `vertex_ids` may be null.
mcb::Graph PoseGraphTopology(const PoseGraphFile& file,
                             std::vector<int>* vertex_ids);

}  // namespace cbpgo

#endif  // CBPGO_POSE_GRAPH_TOPOLOGY_H_
