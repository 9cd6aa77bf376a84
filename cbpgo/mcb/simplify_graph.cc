#include "cbpgo/mcb/simplify_graph.h"

#include <vector>

#include "cbpgo/mcb/check.h"

namespace cbpgo {
namespace mcb {

SimplifiedGraph SimplifyGraph(const Graph& graph) {
  const int n = graph.NumVertices();
  const int m = graph.NumEdges();

  // 1. Peel degree-1 vertices (Sec. VI-D: trees carry no cycle).
  std::vector<int> degree(n);
  std::vector<char> edge_alive(m, 1);
  std::vector<char> vertex_alive(n, 1);
  std::vector<int> queue;
  for (int x = 0; x < n; ++x) {
    degree[x] = graph.Degree(x);
    if (degree[x] <= 1) queue.push_back(x);
  }
  while (!queue.empty()) {
    const int x = queue.back();
    queue.pop_back();
    if (!vertex_alive[x]) continue;
    vertex_alive[x] = 0;
    for (const Incidence& incidence : graph.Incident(x)) {
      if (!edge_alive[incidence.edge]) continue;
      edge_alive[incidence.edge] = 0;
      const int y = incidence.neighbor;
      if (--degree[y] == 1) queue.push_back(y);
    }
  }

  // 2. Kept vertices: core vertices of degree != 2, or carrying a self-loop.
  std::vector<char> kept(n, 0);
  for (int x = 0; x < n; ++x) {
    if (!vertex_alive[x]) continue;
    if (degree[x] != 2) {
      kept[x] = 1;
      continue;
    }
    for (const Incidence& incidence : graph.Incident(x)) {
      if (edge_alive[incidence.edge] && incidence.neighbor == x) kept[x] = 1;
    }
  }

  // Follows the chain leaving kept vertex `start` by `first_edge`; calls
  // visit(oriented_edge) along it and returns the kept end vertex.
  auto walk_chain = [&](int start, int first_edge, auto&& visit) {
    int x = start;
    int e = first_edge;
    while (true) {
      visit(OrientedEdge{e, graph.DirectionFrom(e, x)});
      const int y = graph.Opposite(e, x);
      if (kept[y]) return y;
      // y has exactly two live edge ends; leave by the other edge (compare
      // edges, not vertices: the two may be parallel).
      int next = -1;
      for (const Incidence& incidence : graph.Incident(y)) {
        if (edge_alive[incidence.edge] && incidence.edge != e) {
          next = incidence.edge;
          break;
        }
      }
      CBPGO_MCB_CHECK(next >= 0);
      x = y;
      e = next;
    }
  };

  // Rings: core components without any kept vertex keep their smallest
  // vertex. Mark what chains from kept vertices reach, then scan ascending.
  std::vector<char> reached(n, 0);
  auto mark = [&](const OrientedEdge& oriented) {
    reached[graph.Head(oriented)] = 1;
  };
  for (int x = 0; x < n; ++x) {
    if (!kept[x]) continue;
    reached[x] = 1;
    for (const Incidence& incidence : graph.Incident(x)) {
      if (edge_alive[incidence.edge]) walk_chain(x, incidence.edge, mark);
    }
  }
  for (int x = 0; x < n; ++x) {
    if (!vertex_alive[x] || reached[x]) continue;
    kept[x] = 1;
    reached[x] = 1;
    for (const Incidence& incidence : graph.Incident(x)) {
      if (edge_alive[incidence.edge]) {
        walk_chain(x, incidence.edge, mark);
        break;  // one direction covers the ring
      }
    }
  }

  SimplifiedGraph simplified;
  std::vector<int> reduced_index(n, -1);
  for (int x = 0; x < n; ++x) {
    if (kept[x]) {
      reduced_index[x] = simplified.graph.AddVertex();
      simplified.original_vertex.push_back(x);
    }
  }
  std::vector<char> edge_used(m, 0);
  for (int x = 0; x < n; ++x) {
    if (!kept[x]) continue;
    for (const Incidence& incidence : graph.Incident(x)) {
      if (!edge_alive[incidence.edge] || edge_used[incidence.edge]) continue;
      Path chain;
      int64_t weight = 0;
      const int end =
          walk_chain(x, incidence.edge, [&](const OrientedEdge& oriented) {
            chain.push_back(oriented);
            edge_used[oriented.edge] = 1;
            weight += graph.edge(oriented.edge).weight;
          });
      simplified.graph.AddEdge(reduced_index[x], reduced_index[end], weight);
      simplified.chains.push_back(std::move(chain));
    }
  }
  return simplified;
}

Cycle ReconstructCycle(const SimplifiedGraph& simplified,
                       const Cycle& reduced_cycle) {
  Cycle cycle;
  for (const OrientedEdge& oriented : reduced_cycle) {
    const Path& chain = simplified.chains[oriented.edge];
    if (oriented.direction > 0) {
      cycle.insert(cycle.end(), chain.begin(), chain.end());
    } else {
      for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
        cycle.push_back(OrientedEdge{it->edge, -it->direction});
      }
    }
  }
  return cycle;
}

}  // namespace mcb
}  // namespace cbpgo
