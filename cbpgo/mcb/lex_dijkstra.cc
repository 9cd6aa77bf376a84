#include "cbpgo/mcb/lex_dijkstra.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include "cbpgo/mcb/check.h"
#include "cbpgo/mcb/parallel_for.h"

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
  arcs.reserve(offset[n]);
  for (int x = 0; x < n; ++x) {
    for (const Incidence& incidence : graph.Incident(x)) {
      if (incidence.neighbor == x) continue;
      const int64_t weight = graph.edge(incidence.edge).weight;
      arcs.push_back(Arc{incidence.neighbor, incidence.edge, weight});
      max_weight = std::max(max_weight, weight);
    }
  }
}

LexDijkstra::LexDijkstra(const Graph& graph, const LexDijkstraOptions& options)
    : graph_(graph), adjacency_(graph), queue_(adjacency_.max_weight) {
  state_.assign(graph.NumVertices(), kUnreached);
  label_.resize(graph.NumVertices());
  node_.resize(graph.NumVertices());
  is_target_.assign(graph.NumVertices(), 0);
  // Key of a path: w(P) * 2^b + r(P), compared as one integer, which is
  // steps 1-2 of the order if r(P) < 2^b. A simple path weighs at most the
  // total weight W and has < |V| <= 2^k edges; with 2^t > W, b = 62 - t
  // keeps (W + 1) 2^b <= 2^62 and r_e < 2^(b - k) keeps r(P) < 2^b.
  int64_t total_weight = 0;
  for (const CompactAdjacency::Arc& arc : adjacency_.arcs) {
    // Each edge twice: a safe overestimate; saturated (then b = 0, r = 0).
    total_weight = std::min(total_weight + arc.weight, int64_t{1} << 62);
  }
  int t = 0;
  while (t < 62 && (int64_t{1} << t) <= total_weight) ++t;
  int k = 0;
  while ((int64_t{1} << k) < graph.NumVertices()) ++k;
  key_shift_ = 62 - t;
  const int r_bits = key_shift_ - k;
  int hash_bits = 0;
  if (options.perturb && r_bits > 0) {
    // Index part: e < 2^m, so e 2^h + hash < 2^(m + h) = 2^r_bits.
    int m = 0;
    while ((int64_t{1} << m) < graph.NumEdges()) ++m;
    hash_bits = r_bits - m >= 16 ? r_bits - m : r_bits;
    if (hash_bits < r_bits) index_scale_ = uint64_t{1} << hash_bits;
    perturbation_shift_ = 64 - hash_bits;
    perturbation_mask_ = (uint64_t{1} << r_bits) - 1;
  }
  // With >= 16 hash bits, exact ties (and walks) are rare (sphere2500, 23
  // bits: none): parent steps suffice, and skipping the jump chain saves two
  // dependent loads per settle. Few bits (huge weights) tie often: keep them.
  use_jumps_ = perturbation_mask_ == 0 || hash_bits < 16;
  // The key increment of each arc, read in step with the arcs: hashing on
  // every equal-weight relaxation cost ~2/3 of a plain Dijkstra run on
  // sphere2500.
  arc_key_.resize(adjacency_.arcs.size());
  for (size_t a = 0; a < adjacency_.arcs.size(); ++a) {
    arc_key_[a] = (adjacency_.arcs[a].weight << key_shift_) +
                  EdgePerturbation(adjacency_.arcs[a].edge);
  }
}

void LexDijkstra::Reset(int source) {
  CBPGO_MCB_CHECK(source >= 0 && source < graph_.NumVertices());
  // Labels are written on the first relaxation and nodes when settled, before
  // either is read, so only the states need resetting.
  // Every vertex the last run reached is settled or still has a queue entry
  // (RunUntilSettled), so no list of touched vertices is kept.
  for (const int v : settled_) state_[v] = kUnreached;
  while (!queue_.Empty()) state_[queue_.Pop().second] = kUnreached;
  settled_.clear();
  queue_.Clear();
  num_tie_breaks_ = 0;
  source_ = source;
  state_[source] = kQueued;
  num_queued_ = 1;
  label_[source] = Label();
  queue_.Push(0, source);
}

bool LexDijkstra::LexicographicallyShorter(int u, int e, int y) const {
  // Both paths have NumEdges(y) edges, so u and Parent(y) have equal depth
  // and meet at their nearest common ancestor after the same number of steps
  // (Theorem 2). The segments below it are edge-disjoint: the symmetric
  // difference is exactly their union.
  int mine = e;
  int theirs = label_[y].parent_edge;
  const int p = label_[y].parent;
  // Whole-path minima: if they differ, the smaller lies below the common
  // prefix and decides; if equal, the minimum is shared and we must walk.
  const int mine_total =
      node_[u].min_edge < 0 ? mine : std::min(mine, node_[u].min_edge);
  const int theirs_total =
      node_[p].min_edge < 0 ? theirs : std::min(theirs, node_[p].min_edge);
  if (mine_total != theirs_total) return mine_total < theirs_total;
  int a = u;
  int b = p;
  while (a != b) {
    const Node& na = node_[a];
    const Node& nb = node_[b];
    if (na.jump != nb.jump) {  // equal depths -> jumps to equal depths
      mine = std::min(mine, na.jump_min);
      theirs = std::min(theirs, nb.jump_min);
      a = na.jump;
      b = nb.jump;
    } else {
      const Label& la = label_[a];
      const Label& lb = label_[b];
      mine = std::min(mine, la.parent_edge);
      theirs = std::min(theirs, lb.parent_edge);
      a = la.parent;
      b = lb.parent;
    }
  }
  return mine < theirs;
}

int LexDijkstra::SettleNext(int64_t max_distance) {
  while (!queue_.Empty()) {
    // Every queued or unreached vertex is at least MinKey() away (stale
    // entries only overestimate), so stopping here settles the exact ball.
    if (max_distance != kNoRadius && queue_.MinKey() > max_distance) {
      return -1;
    }
    const std::pair<int64_t, int> top = queue_.Pop();
    const int u = top.second;
    const Label& label = label_[u];
    if (state_[u] == kSettled || top.first != (label.key >> key_shift_)) {
      continue;  // stale entry
    }
    state_[u] = kSettled;
    --num_queued_;
    settled_.push_back(u);
    // Proposition 1 / Theorem 4: every equal-weight path into u has been
    // compared, since each predecessor has a strictly smaller distance and is
    // settled already; so u's path is final now. (Hence the queue needs only
    // the distance as key; the rest of the order is compared on relaxation.)
    Node& settled = node_[u];
    if (u != source_) {
      const int p = label.parent;
      const Node& parent = node_[p];
      settled.num_edges = parent.num_edges + 1;
      if (p == source_) {
        settled.branch_edge = label.parent_edge;
        settled.min_edge = label.parent_edge;
      } else {
        settled.branch_edge = parent.branch_edge;
        settled.min_edge = std::min(label.parent_edge, parent.min_edge);
      }
      settled.jump = p;
      settled.jump_min = label.parent_edge;
      // Myers' skew-binary rule: jump two equal-length jumps at once. (Only
      // when jumps are on: the grandparent's node is a dependent load that
      // stalled ~7% of a perturbed run.)
      if (use_jumps_ && p != source_ && parent.jump != source_) {
        const Node& up = node_[parent.jump];
        const int depth_j = up.num_edges;
        if (parent.num_edges - depth_j == depth_j - node_[up.jump].num_edges) {
          settled.jump = up.jump;
          settled.jump_min = std::min(
              label.parent_edge, std::min(parent.jump_min, up.jump_min));
        }
      }
    } else {
      settled = Node();
      settled.jump = u;
      settled.jump_min = std::numeric_limits<int>::max();
    }
    const int64_t base_key = label.key;
    const int base_edges = settled.num_edges;
    // Locals: the stores below would otherwise force reloads through this.
    State* const states = state_.data();
    Label* const labels = label_.data();
    const int shift = key_shift_;
    const CompactAdjacency::Arc* arc =
        adjacency_.arcs.data() + adjacency_.offset[u];
    const CompactAdjacency::Arc* end =
        adjacency_.arcs.data() + adjacency_.offset[u + 1];
    const int64_t* arc_key = arc_key_.data() + adjacency_.offset[u];
    int newly_queued = 0;
    for (; arc != end; ++arc, ++arc_key) {
      const int y = arc->neighbor;
      const State state = states[y];
      if (state == kSettled) continue;
      Label& current = labels[y];
      const int64_t key = base_key + *arc_key;
      if (state == kUnreached) {
        states[y] = kQueued;
        ++newly_queued;
      } else if (key > current.key) {
        continue;
      } else if (key == current.key) {
        // Exact tie of weight and r (always when r = 0): steps 3-4 decide.
        // Edge counts are those of the (settled) parents plus one.
        const int theirs = node_[current.parent].num_edges;
        if (base_edges != theirs) {
          if (base_edges > theirs) continue;
        } else {
          ++num_tie_breaks_;
          if (!LexicographicallyShorter(u, arc->edge, y)) continue;
        }
        current.parent = u;
        current.parent_edge = arc->edge;
        continue;
      } else if ((key >> shift) == (current.key >> shift)) {
        // Same weight, smaller r: same queue key, no new entry.
        current.key = key;
        current.parent = u;
        current.parent_edge = arc->edge;
        continue;
      }
      current.key = key;
      current.parent = u;
      current.parent_edge = arc->edge;
      queue_.Push(key >> shift, y);
    }
    num_queued_ += newly_queued;
    return u;
  }
  return -1;
}

void LexDijkstra::Run(int source, int64_t radius) {
  Reset(source);
  while (SettleNext(radius) >= 0) {
  }
}

void LexDijkstra::RunUntilSettled(int source, const std::vector<int>& targets,
                                  int64_t radius) {
  Reset(source);
  int remaining = 0;
  for (const int t : targets) {
    if (!is_target_[t]) {
      is_target_[t] = 1;
      ++remaining;
    }
  }
  while (remaining > 0) {
    const int u = SettleNext(radius);
    if (u < 0) break;
    if (is_target_[u]) --remaining;
  }
  for (const int t : targets) is_target_[t] = 0;
}

int LexDijkstra::Branch(int v) const {
  CBPGO_MCB_CHECK(Reached(v));
  if (v == source_) return source_;
  return graph_.Opposite(node_[v].branch_edge, source_);
}

Path LexDijkstra::PathTo(int v) const {
  CBPGO_MCB_CHECK(Reached(v));
  Path path;
  for (int x = v; x != source_; x = label_[x].parent) {
    const int e = label_[x].parent_edge;
    path.push_back(OrientedEdge{e, -graph_.DirectionFrom(e, x)});
  }
  std::reverse(path.begin(), path.end());
  return path;
}

Dijkstra::Dijkstra(const Graph& graph)
    : adjacency_(graph), queue_(adjacency_.max_weight) {
  distance_.assign(graph.NumVertices(), 0);
  parent_edge_.assign(graph.NumVertices(), kUnreachedMark);
  settled_.assign(graph.NumVertices(), 0);
}

void Dijkstra::Run(int source) {
  std::fill(parent_edge_.begin(), parent_edge_.end(), kUnreachedMark);
  std::fill(settled_.begin(), settled_.end(), 0);
  queue_.Clear();
  distance_[source] = 0;
  parent_edge_[source] = -1;
  queue_.Push(0, source);
  while (!queue_.Empty()) {
    const std::pair<int64_t, int> top = queue_.Pop();
    const int u = top.second;
    if (settled_[u] || top.first != distance_[u]) continue;
    settled_[u] = 1;
    for (int slot = adjacency_.offset[u]; slot < adjacency_.offset[u + 1];
         ++slot) {
      const CompactAdjacency::Arc& arc = adjacency_.arcs[slot];
      const int y = arc.neighbor;
      const int64_t distance = top.first + arc.weight;
      if (settled_[y]) continue;
      if (parent_edge_[y] == kUnreachedMark || distance < distance_[y]) {
        distance_[y] = distance;
        parent_edge_[y] = arc.edge;
        queue_.Push(distance, y);
      }
    }
  }
}

void ForEachLexDijkstraTree(
    const Graph& graph, int num_threads,
    const std::function<void(int thread, const LexDijkstra& tree)>& visit,
    const LexDijkstraOptions& options) {
  const int threads = std::max(
      1, std::min(ResolveNumThreads(num_threads), graph.NumVertices()));
  std::vector<std::unique_ptr<LexDijkstra>> trees(threads);
  for (auto& tree : trees) tree.reset(new LexDijkstra(graph, options));
  ParallelFor(0, graph.NumVertices(), threads, [&](int thread, int source) {
    trees[thread]->Run(source);
    visit(thread, *trees[thread]);
  });
}

void ForEachDijkstraTree(
    const Graph& graph, int num_threads,
    const std::function<void(int thread, int source, const Dijkstra& tree)>&
        visit) {
  const int threads = std::max(
      1, std::min(ResolveNumThreads(num_threads), graph.NumVertices()));
  std::vector<std::unique_ptr<Dijkstra>> trees(threads);
  for (auto& tree : trees) tree.reset(new Dijkstra(graph));
  ParallelFor(0, graph.NumVertices(), threads, [&](int thread, int source) {
    trees[thread]->Run(source);
    visit(thread, source, *trees[thread]);
  });
}

}  // namespace mcb
}  // namespace cbpgo
