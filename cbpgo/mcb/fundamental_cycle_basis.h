// Fundamental cycle basis of a breadth-first spanning forest.
//
// The forest is grown by BFS from the smallest vertex of every connected
// component, visiting incident edges in insertion order; edges of weight > 1
// enter the tree only where the unit-weight edges reach no further (kept in
// order of discovery until then), so that a heavy edge is off the tree, on
// one fundamental cycle, whenever it can be. With unit weights this is plain
// BFS. Every off-tree edge
// e = (a, b) closes exactly one cycle with the tree: e from a to b, then the
// tree path from b up to the lowest common ancestor, then down to a. These
// ν cycles are a cycle basis (the FCB baseline of the paper, Sec. V-E); a
// self-loop gives the 1-cycle of itself, a parallel edge a 2-cycle with its
// tree twin.

#ifndef CBPGO_MCB_FUNDAMENTAL_CYCLE_BASIS_H_
#define CBPGO_MCB_FUNDAMENTAL_CYCLE_BASIS_H_

#include <vector>

#include "cbpgo/mcb/graph.h"

namespace cbpgo {
namespace mcb {

struct BreadthFirstForest {
  // Tree edge to the parent, -1 at a root.
  std::vector<int> parent_edge;
  // Number of tree edges to the root.
  std::vector<int> depth;
  // Edge indices not in the forest, ascending.
  std::vector<int> off_tree_edges;
};

BreadthFirstForest BuildBreadthFirstForest(const Graph& graph);

// One cycle per off-tree edge of `forest`, in ascending off-tree edge order.
std::vector<Cycle> FundamentalCycles(const Graph& graph,
                                     const BreadthFirstForest& forest);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_FUNDAMENTAL_CYCLE_BASIS_H_
