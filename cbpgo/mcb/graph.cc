#include "cbpgo/mcb/graph.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

#include "cbpgo/mcb/check.h"

namespace cbpgo {
namespace mcb {

Graph::Graph(int num_vertices) {
  CBPGO_MCB_CHECK(num_vertices >= 0);
  adjacency_.resize(num_vertices);
}

int Graph::AddVertex() {
  adjacency_.emplace_back();
  return NumVertices() - 1;
}

int Graph::AddEdge(int u, int v, int64_t weight) {
  CBPGO_MCB_CHECK(u >= 0 && u < NumVertices());
  CBPGO_MCB_CHECK(v >= 0 && v < NumVertices());
  CBPGO_MCB_CHECK(weight > 0);
  const int e = NumEdges();
  edges_.push_back(Edge{u, v, weight});
  adjacency_[u].push_back(Incidence{e, v});
  adjacency_[v].push_back(Incidence{e, u});
  return e;
}

int Graph::Tail(const OrientedEdge& oriented) const {
  const Edge& e = edges_[oriented.edge];
  return oriented.direction > 0 ? e.u : e.v;
}

int Graph::Head(const OrientedEdge& oriented) const {
  const Edge& e = edges_[oriented.edge];
  return oriented.direction > 0 ? e.v : e.u;
}

int Graph::Opposite(int e, int x) const {
  const Edge& edge = edges_[e];
  CBPGO_MCB_CHECK(edge.u == x || edge.v == x);
  return edge.u == x ? edge.v : edge.u;
}

int Graph::DirectionFrom(int e, int x) const {
  const Edge& edge = edges_[e];
  CBPGO_MCB_CHECK(edge.u == x || edge.v == x);
  return edge.u == x ? 1 : -1;
}

int Graph::ConnectedComponents(std::vector<int>* component) const {
  std::vector<int> label(NumVertices(), -1);
  std::vector<int> stack;
  int count = 0;
  for (int root = 0; root < NumVertices(); ++root) {
    if (label[root] >= 0) continue;
    label[root] = count;
    stack.push_back(root);
    while (!stack.empty()) {
      const int x = stack.back();
      stack.pop_back();
      for (const Incidence& incidence : adjacency_[x]) {
        if (label[incidence.neighbor] < 0) {
          label[incidence.neighbor] = count;
          stack.push_back(incidence.neighbor);
        }
      }
    }
    ++count;
  }
  if (component != nullptr) *component = std::move(label);
  return count;
}

int Graph::CycleSpaceDimension() const {
  return NumEdges() - NumVertices() + ConnectedComponents(nullptr);
}

int64_t Graph::Weight(const std::vector<OrientedEdge>& walk) const {
  int64_t total = 0;
  for (const OrientedEdge& oriented : walk)
    total += edges_[oriented.edge].weight;
  return total;
}

bool Graph::IsCycle(const Cycle& cycle, std::string* why) const {
  std::string reason;
  if (cycle.empty()) {
    reason = "empty cycle";
  } else {
    std::vector<char> used(NumEdges(), 0);
    for (size_t i = 0; i < cycle.size() && reason.empty(); ++i) {
      const OrientedEdge& oriented = cycle[i];
      if (oriented.edge < 0 || oriented.edge >= NumEdges() ||
          (oriented.direction != 1 && oriented.direction != -1)) {
        reason = "invalid oriented edge at position " + std::to_string(i);
      } else if (used[oriented.edge]) {
        reason = "edge " + std::to_string(oriented.edge) + " repeated";
      } else {
        used[oriented.edge] = 1;
        const OrientedEdge& next = cycle[(i + 1) % cycle.size()];
        if (next.edge >= 0 && next.edge < NumEdges() &&
            Head(oriented) != Tail(next)) {
          reason = "walk breaks after position " + std::to_string(i);
        }
      }
    }
  }
  if (why != nullptr) *why = reason;
  return reason.empty();
}

Graph GraphFromIdPairs(const std::vector<std::pair<int, int>>& id_pairs,
                       const std::vector<int>& extra_ids,
                       std::vector<int>* ids) {
  std::vector<int> sorted(extra_ids);
  sorted.reserve(extra_ids.size() + 2 * id_pairs.size());
  for (const auto& pair : id_pairs) {
    sorted.push_back(pair.first);
    sorted.push_back(pair.second);
  }
  std::sort(sorted.begin(), sorted.end());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  auto index = [&](int id) {
    return static_cast<int>(std::lower_bound(sorted.begin(), sorted.end(), id) -
                            sorted.begin());
  };
  Graph graph(static_cast<int>(sorted.size()));
  for (const auto& pair : id_pairs) {
    graph.AddEdge(index(pair.first), index(pair.second));
  }
  if (ids != nullptr) *ids = std::move(sorted);
  return graph;
}

}  // namespace mcb
}  // namespace cbpgo
