// Isometric cycles of a weighted multigraph (Sec. VI-A, VI-B).
//
// Horton candidates: for a source x and an edge e = (a, b) (not a self-loop),
// C(x, e) = P_xa + e + P_bx with P the lexicographic shortest paths
// (LexDijkstra). A candidate is degenerate, and dropped, if e lies on P_xa or
// P_xb, or s_x(a) == s_x(b) (both paths leave x by the same edge); otherwise
// it is a simple cycle of weight d(x,a) + w(e) + d(x,b).
//
// Lemma 2 links every candidate to (at most) two others that represent the
// same cycle; taking u = a, v = b or u = b, v = a, with x' = s_x(u):
//   1.  x == u                               -> C(v, e)
//   2a. P_x'v starts with the edge e_xx'     -> C(x', e)
//   2b. else, P_x'v ends with the edge e     -> C(v, e_xx')
//   2c. else: the cycle is not isometric.
// In a multigraph the tests compare edges, not vertices. Both queries about
// P_x'v are answered by the ONE tree rooted at x' (P_ab = P_ba), which is what
// makes the two-pass scheme possible: pass 1 runs LexDijkstra from every
// source and emits its non-degenerate candidates and the queries they raise;
// pass 2 runs LexDijkstra again from every queried source, stopping once the
// queried vertices are settled, and answers them.
//
// By Theorem 1 the |C| representations of an isometric cycle form a
// double-linked directed cycle of the link graph; it is traversed without
// recursion or stack, one representation is kept (the first in (x, e)
// order), and components with a missing link (case 2c, or a link to a
// degenerate candidate) are dropped as non-isometric. The cycle's edges come
// from the representations themselves: the one at vertex x knows both cycle
// edges at x (the first edges of P_xa and P_xb, or e), so no tree is needed
// afterwards. Self-loops are isometric cycles of one edge and are added
// directly.
//
// Memory: O(candidates + threads * (|V| + |E|)); nothing is O(|V|^2) unless
// the trees fit the (optional) tree cache budget.

#ifndef CBPGO_MCB_ISOMETRIC_CYCLES_H_
#define CBPGO_MCB_ISOMETRIC_CYCLES_H_

#include <cstdint>
#include <string>
#include <vector>

#include "cbpgo/mcb/graph.h"
#include "cbpgo/mcb/lex_dijkstra.h"

namespace cbpgo {
namespace mcb {

// A non-degenerate Horton candidate C(source, edge).
struct HortonCandidate {
  int source = 0;
  int edge = 0;
  // First edge of P_source,u(edge) / P_source,v(edge); -1 if that endpoint is
  // the source.
  int first_edge_u = -1;
  int first_edge_v = -1;
  int length = 0;  // number of edges of the cycle
  int64_t weight = 0;
};

// Appends the non-degenerate candidates C(tree.source(), e) for every edge e
// with both endpoints reached by `tree` (a completed Run), in edge order.
void AppendHortonCandidates(const Graph& graph, const LexDijkstra& tree,
                            std::vector<HortonCandidate>* candidates);

struct IsometricCycle {
  int64_t weight = 0;
  // The representation kept (self-loops: their vertex and edge).
  int source = 0;
  int edge = 0;
  Cycle walk;              // closed walk starting at `source`
  std::vector<int> edges;  // edge indices, ascending
};

struct IsometricCyclesOptions {
  int num_threads = 1;  // >= 1
  int64_t max_memory_bytes = int64_t{16} << 30;
  // If 2 |V|^2 bytes (first and last edge of every tree path) fit in this
  // budget, pass 1 keeps the trees and pass 2 is a lookup; otherwise the
  // two-pass scheme runs. 0 forces the two-pass scheme.
  int64_t max_tree_cache_bytes = int64_t{1} << 30;
  // Which consistent shortest paths the candidates use (the cycle set may
  // differ between choices where shortest paths tie; each contains an MCB).
  LexDijkstraOptions shortest_paths;
};

struct IsometricCyclesStatistics {
  int64_t num_candidates = 0;
  int64_t num_queries = 0;
  int64_t peak_memory_estimate_bytes = 0;
  bool trees_cached = false;
  int num_threads = 1;         // threads used (fewer than asked on tiny graphs)
  double pass1_seconds = 0.0;  // LexDijkstra from every source + candidates
  double pass2_seconds = 0.0;  // queries, links, component traversal
};

// All isometric cycles of `graph` (positive weights), sorted by (weight,
// source, edge). False with *error set when the memory cap would be exceeded.
bool ComputeIsometricCycles(const Graph& graph,
                            const IsometricCyclesOptions& options,
                            std::vector<IsometricCycle>* cycles,
                            IsometricCyclesStatistics* statistics,
                            std::string* error);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_ISOMETRIC_CYCLES_H_
