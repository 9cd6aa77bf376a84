// The order in which a robot would have produced a pose graph file: the
// replay of the incremental tools and tests (issue #13).
//
// Vertices arrive in increasing id; each edge arrives with the later of its
// two vertices (max(id_begin, id_end)), in file order among those. The first
// arrival, the smallest id, is the anchor (Solve()'s too) and brings the
// edges that are self-loops on it, if any.

#ifndef CBPGO_INCREMENTAL_ARRIVAL_ORDER_H_
#define CBPGO_INCREMENTAL_ARRIVAL_ORDER_H_

#include <utility>
#include <vector>

namespace cbpgo {

struct Arrival {
  int id = 0;                    // the vertex that arrives
  std::vector<int> constraints;  // indices of the edges it brings
};

// One Arrival per vertex id of `edges` ((id_begin, id_end) per constraint,
// e.g. EdgeEndpoints()), by increasing id.
std::vector<Arrival> ArrivalOrder(
    const std::vector<std::pair<int, int>>& edges);

}  // namespace cbpgo

#endif  // CBPGO_INCREMENTAL_ARRIVAL_ORDER_H_
