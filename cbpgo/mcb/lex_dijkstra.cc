#include "cbpgo/mcb/lex_dijkstra.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <utility>
#include <vector>

#include "cbpgo/mcb/check.h"

namespace cbpgo {
namespace mcb {

CompactAdjacency::CompactAdjacency(const Graph& graph) {
  const int n = graph.NumVertices();
  offset.assign(n + 1, 0);
  for (int x = 0; x < n; ++x) {
    int count = 0;
    for (const Incidence& incidence : graph.Incident(x)) {
      if (incidence.neighbor != x) ++count;
    }
    offset[x + 1] = offset[x] + count;
  }
  neighbor.resize(offset[n]);
  edge.resize(offset[n]);
  weight.resize(offset[n]);
  for (int x = 0; x < n; ++x) {
    int slot = offset[x];
    for (const Incidence& incidence : graph.Incident(x)) {
      if (incidence.neighbor == x) continue;
      neighbor[slot] = incidence.neighbor;
      edge[slot] = incidence.edge;
      weight[slot] = graph.edge(incidence.edge).weight;
      ++slot;
    }
  }
}

namespace {

// Min-heap order on (distance, number of edges): Definition 3, cases 1-2.
template <typename Entry>
struct Later {
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.distance != b.distance) return a.distance > b.distance;
    return a.num_edges > b.num_edges;
  }
};

}  // namespace

LexDijkstra::LexDijkstra(const Graph& graph)
    : graph_(graph), adjacency_(graph) {
  const int n = graph.NumVertices();
  distance_.assign(n, 0);
  num_edges_.assign(n, 0);
  parent_edge_.assign(n, -1);
  parent_.assign(n, -1);
  branch_edge_.assign(n, -1);
  state_.assign(n, kUnreached);
  is_target_.assign(n, 0);
}

void LexDijkstra::Reset(int source) {
  CBPGO_MCB_CHECK(source >= 0 && source < graph_.NumVertices());
  for (const int v : touched_) {
    state_[v] = kUnreached;
    parent_edge_[v] = -1;
    parent_[v] = -1;
    branch_edge_[v] = -1;
  }
  touched_.clear();
  settled_.clear();
  heap_.clear();
  num_tie_breaks_ = 0;
  source_ = source;
  distance_[source] = 0;
  num_edges_[source] = 0;
  state_[source] = kQueued;
  touched_.push_back(source);
  heap_.push_back(Entry{0, 0, source});
}

bool LexDijkstra::LexicographicallyShorter(int u, int e, int y) const {
  // Both paths have NumEdges(y) edges, so u and Parent(y) have equal depth
  // and meet at their nearest common ancestor after the same number of steps
  // (Theorem 2). The segments below it are edge-disjoint: the symmetric
  // difference is exactly their union.
  int mine = e;
  int theirs = parent_edge_[y];
  int a = u;
  int b = parent_[y];
  while (a != b) {
    mine = std::min(mine, parent_edge_[a]);
    theirs = std::min(theirs, parent_edge_[b]);
    a = parent_[a];
    b = parent_[b];
  }
  return mine < theirs;
}

int LexDijkstra::SettleNext() {
  const Later<Entry> later;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const Entry top = heap_.back();
    heap_.pop_back();
    const int u = top.vertex;
    if (state_[u] == kSettled || top.distance != distance_[u] ||
        top.num_edges != num_edges_[u]) {
      continue;  // stale entry
    }
    state_[u] = kSettled;
    settled_.push_back(u);
    // Proposition 1: every equal-weight path into u has been compared (all
    // predecessors are settled earlier), so u's path is final now.
    if (u != source_) {
      const int p = parent_[u];
      branch_edge_[u] = p == source_ ? parent_edge_[u] : branch_edge_[p];
    }
    const int64_t base = distance_[u];
    const int edges = num_edges_[u] + 1;
    for (int slot = adjacency_.offset[u]; slot < adjacency_.offset[u + 1];
         ++slot) {
      const int y = adjacency_.neighbor[slot];
      if (state_[y] == kSettled) continue;
      const int e = adjacency_.edge[slot];
      const int64_t distance = base + adjacency_.weight[slot];
      bool better;
      if (state_[y] == kUnreached) {
        state_[y] = kQueued;
        touched_.push_back(y);
        better = true;
      } else if (distance != distance_[y]) {
        better = distance < distance_[y];
      } else if (edges != num_edges_[y]) {
        better = edges < num_edges_[y];
      } else {
        ++num_tie_breaks_;
        if (LexicographicallyShorter(u, e, y)) {
          parent_[y] = u;  // same key: no new heap entry needed
          parent_edge_[y] = e;
        }
        continue;
      }
      if (!better) continue;
      distance_[y] = distance;
      num_edges_[y] = edges;
      parent_[y] = u;
      parent_edge_[y] = e;
      heap_.push_back(Entry{distance, edges, y});
      std::push_heap(heap_.begin(), heap_.end(), later);
    }
    return u;
  }
  return -1;
}

void LexDijkstra::Run(int source) {
  Reset(source);
  while (SettleNext() >= 0) {
  }
}

void LexDijkstra::RunUntilSettled(int source, const std::vector<int>& targets) {
  Reset(source);
  int remaining = 0;
  for (const int t : targets) {
    if (!is_target_[t]) {
      is_target_[t] = 1;
      ++remaining;
    }
  }
  while (remaining > 0) {
    const int u = SettleNext();
    if (u < 0) break;
    if (is_target_[u]) --remaining;
  }
  for (const int t : targets) is_target_[t] = 0;
}

int LexDijkstra::Branch(int v) const {
  if (v == source_) return source_;
  return graph_.Opposite(branch_edge_[v], source_);
}

Path LexDijkstra::PathTo(int v) const {
  Path path;
  for (int x = v; x != source_; x = parent_[x]) {
    const int e = parent_edge_[x];
    path.push_back(OrientedEdge{e, -graph_.DirectionFrom(e, x)});
  }
  std::reverse(path.begin(), path.end());
  return path;
}

Dijkstra::Dijkstra(const Graph& graph) : adjacency_(graph) {
  distance_.assign(graph.NumVertices(), 0);
  parent_edge_.assign(graph.NumVertices(), kUnreachedMark);
  settled_.assign(graph.NumVertices(), 0);
}

void Dijkstra::Run(int source) {
  std::fill(parent_edge_.begin(), parent_edge_.end(), kUnreachedMark);
  std::fill(settled_.begin(), settled_.end(), 0);
  using Item = std::pair<int64_t, int>;
  const std::greater<Item> later;
  heap_.clear();
  distance_[source] = 0;
  parent_edge_[source] = -1;
  heap_.emplace_back(0, source);
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), later);
    const Item top = heap_.back();
    heap_.pop_back();
    const int u = top.second;
    if (settled_[u] || top.first != distance_[u]) continue;
    settled_[u] = 1;
    for (int slot = adjacency_.offset[u]; slot < adjacency_.offset[u + 1];
         ++slot) {
      const int y = adjacency_.neighbor[slot];
      const int64_t distance = top.first + adjacency_.weight[slot];
      if (settled_[y]) continue;
      if (parent_edge_[y] == kUnreachedMark || distance < distance_[y]) {
        distance_[y] = distance;
        parent_edge_[y] = adjacency_.edge[slot];
        heap_.emplace_back(distance, y);
        std::push_heap(heap_.begin(), heap_.end(), later);
      }
    }
  }
}

}  // namespace mcb
}  // namespace cbpgo
