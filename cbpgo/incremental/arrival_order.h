// The order in which a robot would have produced a pose graph file: the
// replay of the incremental tools and tests (issue #13).
//
// Vertices arrive in increasing id; each edge arrives with the later of its
// two vertices (max(id_begin, id_end)), in file order among those. The first
// arrival, the smallest id, is the anchor (Solve()'s too) and brings the
// edges that are self-loops on it, if any. A FIX comes with its vertex,
// before the vertex's edges (IncrementalSolver::AddFixedPose must precede
// them); a prior with its vertex, after them.

#ifndef CBPGO_INCREMENTAL_ARRIVAL_ORDER_H_
#define CBPGO_INCREMENTAL_ARRIVAL_ORDER_H_

#include <utility>
#include <vector>

namespace cbpgo {

struct Arrival {
  int id = 0;                    // the vertex that arrives
  bool fixed = false;            // it is in fixed_ids
  std::vector<int> constraints;  // indices of the edges it brings
  std::vector<int> priors;       // indices of the priors on it
};

// One Arrival per vertex id of `edges` ((id_begin, id_end) per constraint,
// e.g. EdgeEndpoints()), of `prior_ids` (the vertex of each prior) and of
// `fixed_ids`, by increasing id.
std::vector<Arrival> ArrivalOrder(
    const std::vector<std::pair<int, int>>& edges,
    const std::vector<int>& prior_ids = {},
    const std::vector<int>& fixed_ids = {});

}  // namespace cbpgo

#endif  // CBPGO_INCREMENTAL_ARRIVAL_ORDER_H_
