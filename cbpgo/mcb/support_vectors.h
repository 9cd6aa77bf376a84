// Greedy GF(2) independence test by support vectors (Sec. VI-C), after
// Amaldi, Iuliano and Rizzi.
//
// Cycles are offered in non-decreasing weight order; each is accepted iff it
// is linearly independent (over GF(2), as edge-incidence vectors) of those
// accepted before. The state:
//   T     a spanning forest grown adaptively from "new" edges (edges of no
//         accepted cycle): when a cycle with new edges is accepted, its new
//         edges enter T greedily unless they close a cycle of T (union-find).
//   S_j   support vectors: a basis of the orthogonal complement of the
//         accepted cycles, restricted to off-tree edges (Theorem 3, Lemma 3),
//         stored as sorted sparse vectors of edge indices. Support vectors of
//         still-unseen off-tree edges are the implicit singletons {e}.
//   E_S   off-tree edges contained in some support vector, with an inverted
//         index edge -> support vectors; E° off-tree edges in none.
// A cycle C is tested on C ∩ E_S only (tree and E° edges cannot change an
// inner product <C, S>):
//   * new-edge shortcut: if C has new edges, it is independent. Its new
//     off-tree edges e_1..e_k (k >= 1 always) give the implicit evidence
//     S_0 = {e_1}; S_j += S_0 for every old S_j with <C, S_j> = 1, and the
//     chain {e_j, e_j+1} becomes k - 1 new support vectors.
//   * otherwise C is independent iff some S_l has <C, S_l> = 1 (Lemma 3);
//     the sparsest such S_l is consumed and added to every other S_j with
//     <C, S_j> = 1.
// No dense GF(2) matrix is ever formed.

#ifndef CBPGO_MCB_SUPPORT_VECTORS_H_
#define CBPGO_MCB_SUPPORT_VECTORS_H_

#include <cstdint>
#include <vector>

#include "cbpgo/mcb/graph.h"

namespace cbpgo {
namespace mcb {

class SupportVectorIndependenceTest {
 public:
  // `graph` must outlive this object.
  explicit SupportVectorIndependenceTest(const Graph& graph);

  // `cycle_edges`: the edge indices of a cycle of the graph, ascending.
  // Returns true and accepts the cycle iff it is independent of the accepted
  // ones.
  bool TestAndAdd(const std::vector<int>& cycle_edges);

  // True iff some cycle through edge e could still be accepted: e is new
  // or in a support vector. A cycle with no such edge is dependent now and
  // stays dependent; the set of such edges only shrinks.
  bool CanMakeIndependent(int e) const {
    return status_[e] == kUnseen || status_[e] == kSupported;
  }

  int num_accepted() const { return num_accepted_; }
  int64_t num_new_edge_shortcuts() const { return num_new_edge_shortcuts_; }
  int64_t num_support_vector_tests() const { return num_support_tests_; }
  int num_active_support_vectors() const { return num_active_; }

 private:
  enum Status : char { kUnseen = 0, kTree, kSupported, kRetired };
  int Find(int x);
  // Adds/removes edge e to/from support vector j, keeping the index.
  void Toggle(int j, int e);
  // Computes the support vectors with odd inner product with `relevant`.
  void OddSupports(const std::vector<int>& relevant, std::vector<int>* odd);
  void UpdateStatus(int e);

  const Graph& graph_;
  std::vector<int> forest_parent_;
  std::vector<Status> status_;
  std::vector<std::vector<int>> supports_;          // sorted edge lists
  std::vector<std::vector<int>> supports_of_edge_;  // inverted index
  std::vector<int> parity_;  // scratch, per support vector
  std::vector<int> scratch_;
  int num_accepted_ = 0;
  int num_active_ = 0;
  int64_t num_new_edge_shortcuts_ = 0;
  int64_t num_support_tests_ = 0;
};

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_SUPPORT_VECTORS_H_
