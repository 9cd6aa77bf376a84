// Single-source lexicographic shortest paths (LexDijkstra, Sec. VI-F).
//
// Dijkstra's algorithm whose update step keeps, for every vertex v, the
// lexicographically shortest s-v path of Definition 3 (Appendix C):
//   1. smaller weight, then
//   2. fewer edges, then
//   3. smaller minimum edge index in the symmetric difference of the paths.
// Case 3 walks both candidate paths back only to their nearest common vertex
// (Theorem 2); since both have the same number of edges and are tree paths,
// that vertex is reached by stepping both sides up in lockstep, using
// skew-binary jump pointers with segment minima (O(log depth) steps).
// Lexicographic shortest paths are unique and consistent (Lemma 4,
// Definition 1): every subpath of a chosen path is the chosen path, and
// P_ab = P_ba. Weights must be positive. Self-loops never lie on a path.
//
// LEMON-style use: construct with a graph (which must outlive the object),
// Run(source), then query. Storage is O(|V| + |E|) per instance, reused
// across runs; use one instance per thread for all-pairs runs.

#ifndef CBPGO_MCB_LEX_DIJKSTRA_H_
#define CBPGO_MCB_LEX_DIJKSTRA_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "cbpgo/mcb/graph.h"
#include "cbpgo/mcb/monotone_queue.h"

namespace cbpgo {
namespace mcb {

// Compressed adjacency (CSR) of a graph without its self-loops, for the hot
// loops of the shortest-path runs.
struct CompactAdjacency {
  struct Arc {
    int neighbor;
    int edge;
    int64_t weight;
  };
  explicit CompactAdjacency(const Graph& graph);
  std::vector<int> offset;  // size |V|+1; arcs of x: [offset[x], offset[x+1])
  std::vector<Arc> arcs;
  int64_t max_weight = 0;
};

class LexDijkstra {
 public:
  explicit LexDijkstra(const Graph& graph);

  // Full shortest-path tree from `source`.
  void Run(int source);
  // Stops as soon as every vertex of `targets` is settled (their queries are
  // then final); other vertices may be reported unreached.
  void RunUntilSettled(int source, const std::vector<int>& targets);

  int source() const { return source_; }
  // Settled by the last run (false for other components).
  bool Reached(int v) const { return node_[v].state == kSettled; }
  int64_t Distance(int v) const { return node_[v].distance; }
  // Number of edges of the chosen path (= depth in the tree).
  int NumEdges(int v) const { return node_[v].num_edges; }
  // Last edge of the chosen source-v path; -1 at the source.
  int ParentEdge(int v) const { return node_[v].parent_edge; }
  // Previous vertex on the path; -1 at the source.
  int Parent(int v) const { return node_[v].parent; }
  // First edge of the chosen source-v path; -1 at the source.
  int BranchEdge(int v) const { return node_[v].branch_edge; }
  // s_source(v): first vertex after the source on the path; the source
  // itself for v == source.
  int Branch(int v) const;
  // The chosen path from the source to v, oriented, in walk order.
  Path PathTo(int v) const;
  // Vertices in the order they were settled.
  const std::vector<int>& SettledOrder() const { return settled_; }
  // Case-3 comparisons of the last run.
  int64_t num_tie_breaks() const { return num_tie_breaks_; }

 private:
  enum State : char { kUnreached = 0, kQueued = 1, kSettled = 2 };
  void Reset(int source);
  // Settles the top of the heap; returns the settled vertex or -1.
  int SettleNext();
  // True if the path via (u, e) beats the current one via (Parent(y), f).
  bool LexicographicallyShorter(int u, int e, int y) const;

  // Everything a relaxation touches, in one cache line per vertex.
  struct Node {
    int64_t distance = 0;
    int num_edges = 0;
    int parent = -1;
    int parent_edge = -1;
    int branch_edge = -1;
    // Smallest edge index on the chosen source-v path (-1 at the source):
    // lets most case-3 comparisons finish without walking.
    int min_edge = -1;
    // Skew-binary jump pointer (Myers): an ancestor whose depth depends on
    // the depth only, and the smallest edge index between it and v. Lets the
    // Theorem-2 walk to the nearest common vertex take O(log depth) steps.
    int jump = -1;
    int jump_min = -1;
    State state = kUnreached;
  };

  const Graph& graph_;
  CompactAdjacency adjacency_;
  int source_ = -1;
  std::vector<Node> node_;
  std::vector<int> touched_;
  std::vector<int> settled_;
  MonotoneQueue queue_;
  std::vector<char> is_target_;
  int64_t num_tie_breaks_ = 0;
};

// Plain Dijkstra (arbitrary shortest paths, no tie-breaking): the baseline
// LexDijkstra is benchmarked against (Table II).
class Dijkstra {
 public:
  explicit Dijkstra(const Graph& graph);
  void Run(int source);
  bool Reached(int v) const { return parent_edge_[v] != kUnreachedMark; }
  int64_t Distance(int v) const { return distance_[v]; }
  int ParentEdge(int v) const { return parent_edge_[v]; }

 private:
  static constexpr int kUnreachedMark = -2;
  CompactAdjacency adjacency_;
  std::vector<int64_t> distance_;
  std::vector<int> parent_edge_;
  std::vector<char> settled_;
  MonotoneQueue queue_;
};

// All-pairs runs: a tree from every source 0..|V|-1 on `num_threads`
// std::threads (0 = all cores), one LexDijkstra / Dijkstra per thread;
// visit(thread, tree) is called right after tree.Run(tree.source()). Each tree
// is the same whatever the thread count; visit must write only to per-source
// or per-thread state for the overall result to be deterministic.
void ForEachLexDijkstraTree(
    const Graph& graph, int num_threads,
    const std::function<void(int thread, const LexDijkstra& tree)>& visit);
void ForEachDijkstraTree(
    const Graph& graph, int num_threads,
    const std::function<void(int thread, int source, const Dijkstra& tree)>&
        visit);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_LEX_DIJKSTRA_H_
