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

// The same for the candidates with min_weight_exclusive < weight <=
// max_weight only, found from the settled vertices of `tree` (which may be
// truncated at any radius >= max_weight / 2: see the weight band below);
// appended in edge order.
void AppendHortonCandidatesInBand(const Graph& graph, const LexDijkstra& tree,
                                  int64_t min_weight_exclusive,
                                  int64_t max_weight,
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
  // budget and the trees are full (no max_weight), pass 1 keeps the trees
  // and pass 2 is a lookup; otherwise the two-pass scheme runs. 0 forces
  // the two-pass scheme.
  int64_t max_tree_cache_bytes = int64_t{1} << 30;
  // Which consistent shortest paths the candidates use (the cycle set may
  // differ between choices where shortest paths tie; each contains an MCB).
  LexDijkstraOptions shortest_paths;
  // Weight band: only the isometric cycles with min_weight_exclusive <
  // weight <= max_weight are computed, and every tree is truncated at radius
  // floor(max_weight / 2) (full trees with the default max_weight). Exact:
  // a candidate C(x, ab) of weight W has max(d(x,a), d(x,b)) <= W / 2 (with
  // d(x,a) <= d(x,b) <= d(x,a) + w(ab), W >= 2 d(x,b)), so every candidate
  // of the band is generated, with the full trees' paths (LexDijkstra::Run);
  // its representations have the same weight, so they are too; and a
  // Lemma-2 query (x', v) that yields a link (case 2a or 2b) has
  // d(x', v) <= W / 2 (2a: C(x', e) has weight W; 2b: d(x',v) = d(x,u) -
  // w(xx') + w(e) and d(x',v) <= w(xx') + d(x,v)), so it is answered from
  // the ball; an unreached v can only be case 2c. Hence the band's cycles
  // and their order are exactly those of the full computation.
  int64_t min_weight_exclusive = 0;
  int64_t max_weight = LexDijkstra::kNoRadius;
};

struct IsometricCyclesStatistics {
  int64_t num_candidates = 0;
  int64_t num_queries = 0;
  int64_t peak_memory_estimate_bytes = 0;
  bool trees_cached = false;
  // Some tree stopped at the band's radius with vertices left: cycles
  // heavier than max_weight may exist that this call could not see.
  bool trees_truncated = false;
  int num_threads = 1;         // threads used (fewer than asked on tiny graphs)
  double pass1_seconds = 0.0;  // LexDijkstra from every source + candidates
  double pass2_seconds = 0.0;  // queries, links, component traversal
};

// All isometric cycles of `graph` (positive weights) in the weight band of
// the options, sorted by (weight, source, edge). False with *error set when the memory cap would be exceeded.
bool ComputeIsometricCycles(const Graph& graph,
                            const IsometricCyclesOptions& options,
                            std::vector<IsometricCycle>* cycles,
                            IsometricCyclesStatistics* statistics,
                            std::string* error);

// The Horton candidates C(x, e) with x in `sources`, weight in the band of
// the options, that contain an edge e' with relevant_edge[e'] != 0 (and the
// relevant self-loops of the band), as cycles sorted by (weight, source,
// edge); not reduced to isometric ones, so a cycle may appear once per
// source on it. The trees are truncated as in ComputeIsometricCycles, so the
// band's candidates of these sources are all there. Used by the late rounds
// of MinimumCycleBasis: there only cycles through the few edges that can
// still make a cycle independent matter, every isometric cycle is C(x, e)
// for each of its vertices x (Theorem 1), so the endpoints of those edges
// suffice as sources (cf. Mehlhorn and Michail's feedback-vertex-set roots).
// statistics->trees_truncated as above; pass1_seconds is the whole time.
bool ComputeHortonCyclesFromSources(const Graph& graph,
                                    const std::vector<int>& sources,
                                    const std::vector<char>& relevant_edge,
                                    const IsometricCyclesOptions& options,
                                    std::vector<IsometricCycle>* cycles,
                                    IsometricCyclesStatistics* statistics,
                                    std::string* error);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_ISOMETRIC_CYCLES_H_
