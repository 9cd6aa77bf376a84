// Single-source lexicographic shortest paths (LexDijkstra, Sec. VI-F).
//
// Dijkstra's algorithm whose update step keeps, for every vertex v, the
// smallest s-v path under a total order on paths:
//   1. smaller weight w(P), then
//   2. smaller perturbation r(P) = sum of r_e over the edges of P, then
//   3. fewer edges, then
//   4. smaller minimum edge index in the symmetric difference of the paths.
// Without step 2 this is Definition 3 (Appendix C); with it, Definition 3 is
// applied to the paths of equal (w, r). r_e is a fixed pseudo-random integer
// per edge index, 0 <= r_e < 2^(b - ceil(log2 |V|)) with
// b = 62 - ceil(log2(W + 1)), W the total arc weight, so r(P) < 2^b for a
// simple path and steps 1-2 are one comparison of the int64 key
// w(P) 2^b + r(P). Why: on graphs with integer chain-length weights almost
// every vertex has several shortest paths, and steps 3-4 would run at nearly
// every relaxation; distinct keys decide them in that one comparison. (If
// b <= ceil(log2 |V|), i.e. astronomically large weights, every r_e = 0.)
// r_e = e 2^h + (h high bits of splitmix64(e)) when that leaves h >= 16 hash
// bits, else the hash alone: leading with the index keeps Definition 3's
// preference for low edge indices, so trees of neighbouring sources stay
// aligned and fewer edges cross between branches (sphere2500: 310k Horton
// candidates, the pure hash 387k, Definition 3 alone 313k); the hash bits
// still separate almost every remaining tie.
//
// The order is still consistent. Steps 1-3 compare sums of per-edge values,
// and step 4 compares edge sets, so all four are unchanged by adding a
// common prefix or suffix and by reversing both paths; hence, as in Lemma 4,
// the minimal paths are unique, every subpath of a chosen path is the chosen
// path (Definition 1) and P_ab = P_ba. Amaldi et al.'s isometric-cycle
// method (Sec. VI-A/B, Lemma 2, Theorem 1) needs any consistent set of
// shortest paths, not a particular one; step 1 keeps them shortest, so cycle
// weights and the MCB weight are unchanged. With
// LexDijkstraOptions::perturb = false every r_e = 0: exactly Definition 3.
//
// Step 4 walks both candidate paths back only to their nearest common vertex
// (Theorem 2); since both have the same number of edges and are tree paths,
// that vertex is reached by stepping both sides up in lockstep. Without r
// the walk runs often and uses skew-binary jump pointers with segment minima
// (O(log depth) steps); with >= 16 hash bits in r it (almost) never runs and
// steps parents.
// Weights must be positive. Self-loops never lie on a path.
//
// LEMON-style use: construct with a graph (which must outlive the object),
// Run(source), then query. Storage is O(|V| + |E|) per instance, reused
// across runs; use one instance per thread for all-pairs runs.

#ifndef CBPGO_MCB_LEX_DIJKSTRA_H_
#define CBPGO_MCB_LEX_DIJKSTRA_H_

#include <cstdint>
#include <functional>
#include <limits>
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

struct LexDijkstraOptions {
  // Order by the perturbation r(P) after the weight (see above); false sets
  // every r_e = 0, i.e. plain Definition 3 (slower on tie-heavy graphs).
  bool perturb = true;
};

class LexDijkstra {
 public:
  explicit LexDijkstra(const Graph& graph,
                       const LexDijkstraOptions& options = LexDijkstraOptions());

  static constexpr int64_t kNoRadius = std::numeric_limits<int64_t>::max();

  // Shortest-path tree from `source`, truncated at `radius`: exactly the
  // vertices v with d(source, v) <= radius are settled (all of them with the
  // default), the others report unreached. Inside that ball the tree is the
  // full run's: a vertex's label is final when it is settled (Proposition 1),
  // and it depends only on paths through vertices of smaller distance, all
  // settled before it, and on the tree paths of settled vertices (step 4).
  void Run(int source, int64_t radius = kNoRadius);
  // Stops as soon as every vertex of `targets` is settled (their queries are
  // then final), or every vertex within `radius` is; other vertices may be
  // reported unreached.
  void RunUntilSettled(int source, const std::vector<int>& targets,
                       int64_t radius = kNoRadius);
  // False iff the last run left a vertex queued but not settled, i.e. (after
  // Run()) some vertex of the source's component lies beyond the radius.
  bool Complete() const { return num_queued_ == 0; }

  int source() const { return source_; }
  // Settled by the last run (false for other components). The queries below
  // answer 0 / -1 for a vertex that is not.
  bool Reached(int v) const { return state_[v] == kSettled; }
  int64_t Distance(int v) const {
    return Reached(v) ? label_[v].key >> key_shift_ : 0;
  }
  // r(P) of the chosen source-v path (0 at the source).
  int64_t Perturbation(int v) const {
    return Reached(v) ? label_[v].key & ((int64_t{1} << key_shift_) - 1) : 0;
  }
  // r_e of edge e (0 <= e < NumEdges()): the same for every run and instance
  // on graphs with the same numbers of vertices and edges and total weight;
  // 0 if !options.perturb.
  int64_t EdgePerturbation(int e) const {
    // splitmix64 finalizer (Steele et al.) of the edge index.
    uint64_t z = static_cast<uint64_t>(e) + 0x9e3779b97f4a7c15ULL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    z ^= z >> 31;
    return static_cast<int64_t>(
        (static_cast<uint64_t>(e) * index_scale_ + (z >> perturbation_shift_)) &
        perturbation_mask_);
  }
  // Number of edges of the chosen path (= depth in the tree).
  int NumEdges(int v) const { return Reached(v) ? node_[v].num_edges : 0; }
  // Last edge of the chosen source-v path; -1 at the source.
  int ParentEdge(int v) const {
    return Reached(v) ? label_[v].parent_edge : -1;
  }
  // Previous vertex on the path; -1 at the source.
  int Parent(int v) const { return Reached(v) ? label_[v].parent : -1; }
  // First edge of the chosen source-v path; -1 at the source.
  int BranchEdge(int v) const {
    return Reached(v) ? node_[v].branch_edge : -1;
  }
  // s_source(v): first vertex after the source on the path; the source
  // itself for v == source.
  int Branch(int v) const;
  // The chosen path from the source to v, oriented, in walk order. Branch
  // and PathTo require Reached(v).
  Path PathTo(int v) const;
  // Vertices in the order they were settled.
  const std::vector<int>& SettledOrder() const { return settled_; }
  // Step-4 comparisons (exact ties of weight, r and edge count) of the last
  // run.
  int64_t num_tie_breaks() const { return num_tie_breaks_; }

 private:
  enum State : char { kUnreached = 0, kQueued = 1, kSettled = 2 };
  void Reset(int source);
  // Settles the top of the heap if its distance is <= max_distance; returns
  // the settled vertex or -1.
  int SettleNext(int64_t max_distance);
  // True if the path via (u, e) beats the current one via (Parent(y), f).
  bool LexicographicallyShorter(int u, int e, int y) const;

  // Split by access pattern so the relaxation loop, which reads the state
  // and distance of every neighbor, touches 1 + 16 bytes per vertex (plain
  // Dijkstra: 13), not a whole cache line: on the datasets' reduced graphs
  // the hot arrays then stay in L1/L2.
  // Written by relaxations: the current best path into v.
  struct Label {
    int64_t key = 0;  // w * 2^key_shift_ + r of the current path
    int parent = -1;
    int parent_edge = -1;
  };
  // Written once, when v is settled.
  struct Node {
    int num_edges = 0;
    int branch_edge = -1;
    // Smallest edge index on the chosen source-v path (-1 at the source):
    // lets most step-4 comparisons finish without walking.
    int min_edge = -1;
    // Skew-binary jump pointer (Myers), or the parent if !use_jumps_: an
    // ancestor whose depth depends on the depth only, and the smallest edge
    // index between it and v. Lets the Theorem-2 walk to the nearest common
    // vertex take O(log depth) steps.
    int jump = -1;
    int jump_min = -1;
  };

  const Graph& graph_;
  CompactAdjacency adjacency_;
  std::vector<int64_t> arc_key_;  // w_e * 2^key_shift_ + r_e per arc
  int source_ = -1;
  std::vector<State> state_;
  std::vector<Label> label_;
  std::vector<Node> node_;
  std::vector<int> settled_;
  MonotoneQueue queue_;
  std::vector<char> is_target_;
  int64_t num_tie_breaks_ = 0;
  int num_queued_ = 0;  // vertices in state kQueued
  int key_shift_ = 0;
  int perturbation_shift_ = 63;
  uint64_t index_scale_ = 0;  // 2^h if r_e leads with the edge index, else 0
  uint64_t perturbation_mask_ = 0;  // 0: every r_e = 0
  bool use_jumps_ = true;  // else every jump is the parent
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
    const std::function<void(int thread, const LexDijkstra& tree)>& visit,
    const LexDijkstraOptions& options = LexDijkstraOptions());
void ForEachDijkstraTree(
    const Graph& graph, int num_threads,
    const std::function<void(int thread, int source, const Dijkstra& tree)>&
        visit);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_LEX_DIJKSTRA_H_
