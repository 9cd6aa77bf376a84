// Reduction of a multigraph to its cycle structure (Sec. VI-D, Fig. 4).
//
// 1. Prune dangling trees: repeatedly delete vertices of degree <= 1 (with
//    their edge); they lie on no cycle. What remains is the 2-core.
// 2. Smooth out degree-2 chains: every maximal walk through core vertices of
//    degree 2 (a vertex whose only edge is a self-loop is kept) becomes one
//    "chain edge" between its two kept end vertices, weighted by the sum of
//    its edges' weights. A component that is a plain ring keeps its smallest
//    vertex, which gets a self-loop.
//
// The reduced graph has the same cycle space dimension ν and the same
// minimum-cycle-basis weight as the input; cycles map back one-to-one through
// the chains. Reduced vertices are the kept vertices in ascending original
// order; reduced edges are created by scanning kept vertices in ascending
// order and their incident edges in insertion order.

#ifndef CBPGO_MCB_SIMPLIFY_GRAPH_H_
#define CBPGO_MCB_SIMPLIFY_GRAPH_H_

#include <vector>

#include "cbpgo/mcb/graph.h"

namespace cbpgo {
namespace mcb {

struct SimplifiedGraph {
  // The reduced weighted multigraph.
  Graph graph;
  // Reduced vertex -> vertex of the original graph.
  std::vector<int> original_vertex;
  // Reduced edge e -> the original edges it replaces, oriented and in walk
  // order from original_vertex[graph.edge(e).u] to original_vertex[...v].
  std::vector<Path> chains;
};

SimplifiedGraph SimplifyGraph(const Graph& graph);

// Maps a cycle of simplified.graph to the same cycle on the original edges,
// keeping walk order and directions.
Cycle ReconstructCycle(const SimplifiedGraph& simplified,
                       const Cycle& reduced_cycle);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_SIMPLIFY_GRAPH_H_
