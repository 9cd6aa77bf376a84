#include "cbpgo/mcb/fundamental_cycle_basis.h"

#include <utility>
#include <vector>

namespace cbpgo {
namespace mcb {

BreadthFirstForest BuildBreadthFirstForest(const Graph& graph) {
  const int n = graph.NumVertices();
  BreadthFirstForest forest;
  forest.parent_edge.assign(n, -1);
  forest.depth.assign(n, -1);
  std::vector<char> in_tree(graph.NumEdges(), 0);
  std::vector<int> queue;
  queue.reserve(n);
  // Edges heavier than 1 wait in `deferred` (FIFO) until the unit edges
  // reach nothing more from the tree; with unit weights it is plain BFS.
  std::vector<std::pair<int, int>> deferred;  // (from, incidence index)
  auto discover = [&](int x, const Incidence& incidence) {
    const int y = incidence.neighbor;
    forest.depth[y] = forest.depth[x] + 1;
    forest.parent_edge[y] = incidence.edge;
    in_tree[incidence.edge] = 1;
    queue.push_back(y);
  };
  for (int root = 0; root < n; ++root) {
    if (forest.depth[root] >= 0) continue;
    forest.depth[root] = 0;
    queue.clear();
    queue.push_back(root);
    deferred.clear();
    size_t head = 0, next_deferred = 0;
    while (true) {
      for (; head < queue.size(); ++head) {
        const int x = queue[head];
        const std::vector<Incidence>& incident = graph.Incident(x);
        for (size_t i = 0; i < incident.size(); ++i) {
          if (forest.depth[incident[i].neighbor] >= 0) continue;
          if (graph.edge(incident[i].edge).weight > 1) {
            deferred.emplace_back(x, static_cast<int>(i));
          } else {
            discover(x, incident[i]);
          }
        }
      }
      while (next_deferred < deferred.size()) {
        const auto [x, i] = deferred[next_deferred++];
        const Incidence& incidence = graph.Incident(x)[i];
        if (forest.depth[incidence.neighbor] >= 0) continue;
        discover(x, incidence);
        break;
      }
      if (head == queue.size()) break;
    }
  }
  for (int e = 0; e < graph.NumEdges(); ++e) {
    if (!in_tree[e]) forest.off_tree_edges.push_back(e);
  }
  return forest;
}

std::vector<Cycle> FundamentalCycles(const Graph& graph,
                                     const BreadthFirstForest& forest) {
  std::vector<Cycle> cycles;
  cycles.reserve(forest.off_tree_edges.size());
  Path down;  // from a up to the common ancestor, reversed at the end
  for (const int e : forest.off_tree_edges) {
    const Edge& edge = graph.edge(e);
    Cycle cycle{OrientedEdge{e, 1}};
    // Climb from both endpoints to their lowest common ancestor: the b side
    // is walked upwards (b -> ancestor), the a side is recorded and appended
    // reversed (ancestor -> a) so the walk closes at a.
    int b = edge.v;
    int a = edge.u;
    down.clear();
    while (b != a) {
      if (forest.depth[b] >= forest.depth[a]) {
        const int up = forest.parent_edge[b];
        cycle.push_back(OrientedEdge{up, graph.DirectionFrom(up, b)});
        b = graph.Opposite(up, b);
      } else {
        const int up = forest.parent_edge[a];
        down.push_back(OrientedEdge{up, -graph.DirectionFrom(up, a)});
        a = graph.Opposite(up, a);
      }
    }
    cycle.insert(cycle.end(), down.rbegin(), down.rend());
    cycles.push_back(std::move(cycle));
  }
  return cycles;
}

}  // namespace mcb
}  // namespace cbpgo
