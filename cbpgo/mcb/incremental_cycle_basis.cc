#include "cbpgo/mcb/incremental_cycle_basis.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <queue>
#include <unordered_map>
#include <utility>

#include "cbpgo/mcb/check.h"

namespace cbpgo {
namespace mcb {
namespace {
constexpr int64_t kUnreached = std::numeric_limits<int64_t>::max();
}  // namespace

int IncrementalCycleBasis::AddVertex() {
  const int x = graph_.AddVertex();
  component_.push_back(x);
  distance_.push_back(kUnreached);
  predecessor_edge_.push_back(-1);
  return x;
}

int IncrementalCycleBasis::Find(int x) {
  while (component_[x] != x) {
    component_[x] = component_[component_[x]];  // path halving
    x = component_[x];
  }
  return x;
}

int IncrementalCycleBasis::AddEdge(int u, int v, int64_t weight,
                                   bool* new_cycle) {
  CBPGO_MCB_CHECK(u >= 0 && u < graph_.NumVertices());
  CBPGO_MCB_CHECK(v >= 0 && v < graph_.NumVertices());
  CBPGO_MCB_CHECK(weight > 0);
  const int root_u = Find(u);
  const int root_v = Find(v);
  const bool closes = root_u == root_v;
  // The path is searched before the edge exists, so it never uses it.
  const Path path = closes && u != v ? ShortestPath(v, u) : Path();
  const int e = graph_.AddEdge(u, v, weight);
  edge_cycles_.emplace_back();
  if (new_cycle != nullptr) *new_cycle = closes;
  if (!closes) {
    component_[root_u] = root_v;
    return e;
  }
  Cycle cycle;
  cycle.reserve(path.size() + 1);
  cycle.push_back({e, 1});  // u -> v, then the path v -> u
  cycle.insert(cycle.end(), path.begin(), path.end());
  total_weight_ += graph_.Weight(cycle);
  cycles_.push_back(std::move(cycle));
  const int index = static_cast<int>(cycles_.size()) - 1;
  IndexCycle(index, +1);
  if (repair_ && defer_repairs_) {
    pending_repairs_.push_back(index);
  } else if (repair_) {
    Repair(index);
  }
  return e;
}

Path IncrementalCycleBasis::ShortestPath(int from, int to, int avoid) {
  if (avoid == from || avoid == to) avoid = -1;
  using Item = std::pair<int64_t, int>;  // (distance, vertex)
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
  distance_[from] = 0;
  touched_.push_back(from);
  queue.push({0, from});
  while (!queue.empty()) {
    const auto [d, x] = queue.top();
    queue.pop();
    if (d > distance_[x]) continue;
    if (x == to) break;
    for (const Incidence& incidence : graph_.Incident(x)) {
      const int y = incidence.neighbor;
      if (y == avoid) continue;
      const int64_t candidate = d + graph_.edge(incidence.edge).weight;
      if (candidate < distance_[y]) {
        if (distance_[y] == kUnreached) touched_.push_back(y);
        distance_[y] = candidate;
        predecessor_edge_[y] = incidence.edge;
        queue.push({candidate, y});
      }
    }
  }
  if (avoid >= 0 && distance_[to] == kUnreached) {
    ResetSearch();
    return ShortestPath(from, to);  // only through `avoid`
  }
  CBPGO_MCB_CHECK(distance_[to] != kUnreached);
  Path path;
  for (int x = to; x != from;) {
    const int e = predecessor_edge_[x];
    const int previous = graph_.Opposite(e, x);
    path.push_back({e, graph_.DirectionFrom(e, previous)});
    x = previous;
  }
  std::reverse(path.begin(), path.end());
  ResetSearch();
  return path;
}

void IncrementalCycleBasis::ResetSearch() {
  for (const int x : touched_) {
    distance_[x] = kUnreached;
    predecessor_edge_[x] = -1;
  }
  touched_.clear();
}

void IncrementalCycleBasis::IndexCycle(int index, int sign) {
  for (const OrientedEdge& entry : cycles_[index]) {
    std::vector<int>& through = edge_cycles_[entry.edge];
    if (sign > 0) {
      through.push_back(index);
    } else {
      through.erase(std::find(through.begin(), through.end(), index));
    }
  }
}

bool IncrementalCycleBasis::SymmetricDifferenceCycle(const Cycle& a,
                                                     const Cycle& b,
                                                     Cycle* sum) const {
  // Neither cycle repeats an edge, so an edge is in a + b iff it is in
  // exactly one of them.
  std::unordered_map<int, int> count;
  for (const OrientedEdge& entry : a) ++count[entry.edge];
  for (const OrientedEdge& entry : b) ++count[entry.edge];
  std::vector<int> edges;
  for (const OrientedEdge& entry : a) {
    if (count[entry.edge] == 1) edges.push_back(entry.edge);
  }
  for (const OrientedEdge& entry : b) {
    if (count[entry.edge] == 1) edges.push_back(entry.edge);
  }
  if (edges.empty()) return false;
  // A single cycle: every vertex has degree 2, and one walk covers it all.
  std::unordered_map<int, std::vector<int>> at;
  for (const int e : edges) {
    at[graph_.edge(e).u].push_back(e);
    at[graph_.edge(e).v].push_back(e);
  }
  for (const auto& [x, incident] : at) {
    if (incident.size() != 2) return false;
  }
  sum->clear();
  const int start = edges.front();
  int e = start;
  int x = graph_.edge(start).u;
  do {
    sum->push_back({e, graph_.DirectionFrom(e, x)});
    x = graph_.Opposite(e, x);
    const std::vector<int>& incident = at[x];
    e = incident[0] == e ? incident[1] : incident[0];
  } while (e != start && sum->size() <= edges.size());
  return sum->size() == edges.size();
}

void IncrementalCycleBasis::Repair(int new_cycle) {
  const Cycle& n = cycles_[new_cycle];
  const int64_t n_weight = graph_.Weight(n);
  // Weight each old cycle shares with N: w(C + N) = w(C) + w(N) - 2 shared.
  std::unordered_map<int, int64_t> shared;
  for (const OrientedEdge& entry : n) {
    for (const int c : edge_cycles_[entry.edge]) {
      if (c != new_cycle) shared[c] += graph_.edge(entry.edge).weight;
    }
  }
  std::vector<int> candidates;
  for (const auto& [c, weight] : shared) {
    if (2 * weight > n_weight) candidates.push_back(c);
  }
  std::sort(candidates.begin(), candidates.end());
  Cycle sum;
  for (const int c : candidates) {
    if (!SymmetricDifferenceCycle(cycles_[c], n, &sum)) continue;
    const int64_t old_weight = graph_.Weight(cycles_[c]);
    const int64_t new_weight = graph_.Weight(sum);
    if (new_weight >= old_weight) continue;
    IndexCycle(c, -1);
    cycles_[c].swap(sum);
    IndexCycle(c, +1);
    total_weight_ += new_weight - old_weight;
    ++num_repairs_;
  }
}

int IncrementalCycleBasis::RepairPending() {
  const int before = num_repairs_;
  for (const int c : pending_repairs_) Repair(c);
  pending_repairs_.clear();
  return num_repairs_ - before;
}

bool IncrementalCycleBasis::Rebuild(const MinimumCycleBasisOptions& options,
                                    std::string* error) {
  MinimumCycleBasisSummary summary;
  std::vector<Cycle> cycles = MinimumCycleBasis(graph_, options, &summary);
  if (!summary.success) {
    *error = "minimum cycle basis: " + summary.message;
    return false;
  }
  cycles_.swap(cycles);
  for (std::vector<int>& through : edge_cycles_) through.clear();
  for (int i = 0; i < static_cast<int>(cycles_.size()); ++i) IndexCycle(i, +1);
  total_weight_ = summary.total_weight;
  pending_repairs_.clear();
  return true;
}

}  // namespace mcb
}  // namespace cbpgo
