// The linear algebra of one SQP step of cycle-based PGO (Eq. (5)-(6)).
//
// The linearized problem, in the tangent spaces xi_k of the relative poses
// (k = 0..|E|-1) and with the cycle residuals beta_i (i = 0..nu-1), is
//     min sum_k ||S_k (eta_k + A_k xi_k)||^2  s.t.  sum_k G_ik xi_k = -beta_i.
// With J_k = S_k A_k, r_k = S_k eta_k, M_k = J_k^-1, W_k = M_k M_k^T and
// q_k = M_k r_k (= A_k^-1 eta_k), its solution is
//     lambda = N^-1 (G q - beta),   N = G W G^T,   xi = W G^T lambda - q,
// i.e. y = B̄^T (B̄ B̄^T)^-1 b̄ of Eq. (6) with B̄ = G blkdiag(M_k),
// b̄ = G q - beta, written without forming B̄. N is the nu x nu block matrix
// (blocks kDim x kDim) with N_ij = sum over the edges k shared by cycles i
// and j of G_ik W_k G_jk^T; it is positive definite when the cycles are
// independent.
//
// Storage: G is kept per *entry* — the h-th oriented edge of cycle i, entry
// index entry_begin(i) + h — so that a cycle that uses an edge twice is
// handled too (its blocks add up). W is kept per edge. The sparsity of N is
// fixed by the basis: the block pattern (lower triangle, column-major, its
// scalar CSC structure) and CHOLMOD's fill-reducing ordering and symbolic
// factorization are computed once, in the constructor and Analyze(); every
// Factorize() only assembles values and refactorizes. The scatter from a pair
// of entries sharing an edge to its block goes through a row -> block map of
// the current block column (O(blocks) to fill), so no O(sum_k m_k^2) table of
// pairs is stored. The diagonal blocks are stored whole; CHOLMOD reads the
// lower triangle. Assembly costs O(sum_k m_k^2) block products (m_k = entries
// on edge k).

#ifndef CBPGO_CYCLE_SPACE_SYSTEM_H_
#define CBPGO_CYCLE_SPACE_SYSTEM_H_

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "Eigen/SparseCore"

namespace cbpgo {

template <int kDim>
class CycleSpaceSystem {
 public:
  using Block = Eigen::Matrix<double, kDim, kDim>;

  // cycle_edges[i] lists the edge of every entry of cycle i, in walk order;
  // every edge index is in [0, num_edges). Factorize() assembles N on
  // `num_threads` threads (block columns are independent; the values do not
  // depend on the thread count).
  CycleSpaceSystem(const std::vector<std::vector<int>>& cycle_edges,
                   int num_edges, int num_threads = 1);
  ~CycleSpaceSystem();

  int num_cycles() const { return static_cast<int>(entry_begin_.size()) - 1; }
  int num_edges() const { return static_cast<int>(edge_entries_.size()); }
  int num_entries() const { return static_cast<int>(entry_edge_.size()); }
  int entry_begin(int cycle) const { return entry_begin_[cycle]; }
  int entry_edge(int entry) const { return entry_edge_[entry]; }
  // Nonzero kDim x kDim blocks of the lower triangle of N.
  int num_blocks() const { return static_cast<int>(block_column_.size()); }

  // The blocks, written by the caller before Factorize().
  Block& G(int entry) { return g_[entry]; }
  const Block& G(int entry) const { return g_[entry]; }
  Block& W(int edge) { return w_[edge]; }
  const Block& W(int edge) const { return w_[edge]; }

  // Grows the system (the incremental solver): new cycles after the old
  // ones (their edges in [0, num_edges), num_edges >= num_edges()); old
  // entries, G and W keep their indices and values, new blocks start at 0
  // (G) and the identity (W). The pattern and its analysis are redone by
  // the next Analyze() or Factorize(); until then the old factor still
  // solves for the old cycles and ExtendFactor() can border it.
  void Append(const std::vector<std::vector<int>>& cycle_edges,
              int num_edges);

  // Fill-reducing ordering and symbolic factorization of N (CHOLMOD); once
  // per pattern.
  bool Analyze(std::string* error);
  // Assembles N = G W G^T from the current blocks and factorizes it
  // (analyzing the pattern first if it changed). False (with a reason) if
  // N is not numerically positive definite.
  bool Factorize(std::string* error);
  // Extends the last Factorize() to the cycles appended since, without a
  // symbolic analysis or a new sparse factorization, by block elimination:
  // with N = [N11 N12; N12^T N22] (N11 factorized, b = kDim x the border
  // cycles), X = N11^-1 N12 (b solves for each new border cycle, kept) and
  // the dense Cholesky factor of S = N22 - N12^T X; Solve() then costs one
  // solve with N11's factor and O(b dim N) more. The border's blocks are
  // taken from the current G and W when a cycle joins it, so once values
  // change the extended factor solves a nearby matrix: callers that change
  // G or W use it as a preconditioner (cycle_based_solver.cc refines the
  // step against the current G and W). False, leaving the factor as it
  // was, if there is no factor, more than `max_border_cycles` border
  // cycles, or S is not positive definite: then Factorize().
  bool ExtendFactor(int max_border_cycles);

  // x = N^-1 rhs (both kDim * num_cycles()), with the last factorization.
  Eigen::VectorXd Solve(const Eigen::VectorXd& rhs) const;

  // The covariance of a candidate cycle's residual given the system's
  // cycles, for a cycle not in the system (the robust gate of the
  // incremental solver): with its entries on the system's edges `edges[h]`
  // with blocks g[h] (an edge may repeat) and `own` the sum of G W G^T over
  // its entries on edges outside the system, N_cc = sum G W G^T + own and
  // N_c its blocks with the system's cycles, as a border cycle's in
  // ExtendFactor(): *conditional = N_cc - N_c^T N^-1 N_c, the Schur
  // complement, from the current G and W and the last factor. False if
  // there is no factor of every cycle (after Append(), before the next
  // Factorize() or ExtendFactor()).
  bool ConditionalCovariance(
      const std::vector<int>& edges,
      const std::vector<Block, Eigen::aligned_allocator<Block>>& g,
      const Block& own, Block* conditional) const;
  // (G x)_i = sum_h G_(i,h) x_(edge of (i,h)); x has kDim * num_edges().
  Eigen::VectorXd MultiplyG(const Eigen::VectorXd& x) const;
  // (W G^T lambda)_k = W_k sum_{entries e on k} G_e^T lambda_(cycle of e).
  Eigen::VectorXd MultiplyWGTranspose(const Eigen::VectorXd& lambda) const;

  // Memory, for SolverOptions::max_memory_bytes. BlockBytes: what the
  // constructor allocates per entry and edge (G, W, the index arrays), known
  // from the basis before constructing. MemoryBytes: what this object holds
  // (those plus the pattern of N). FactorBytes, after Analyze(): CHOLMOD's
  // count of the nonzeros of L (values and row indices) that Factorize()
  // allocates, plus N's values again (CHOLMOD's copy).
  static int64_t BlockBytes(int64_t num_entries, int num_edges);
  int64_t MemoryBytes() const;
  int64_t FactorBytes() const;

  // The assembled lower triangle of N (for tests and diagnostics).
  const Eigen::SparseMatrix<double>& matrix() const { return matrix_; }

 private:
  struct Factorization;

  // N^-1 rhs for every column of rhs (Solve()).
  Eigen::MatrixXd SolveColumns(const Eigen::MatrixXd& rhs) const;
  // The pattern of N (block_* below and matrix_'s structure) from the
  // entries; false after Append() until the next Analyze().
  void BuildPattern();

  const int num_threads_;
  bool pattern_current_ = false;
  std::vector<int> entry_begin_;                // per cycle, + end
  std::vector<int> entry_edge_;                 // per entry
  std::vector<int> entry_cycle_;                // per entry
  std::vector<std::vector<int>> edge_entries_;  // per edge

  // Block b of the lower triangle of N, in column-major block order: its
  // block row and column and the value index of its (0, 0) entry; its
  // column c starts column_stride_[column] values later per c.
  Eigen::Map<Block, 0, Eigen::OuterStride<>> BlockAt(int b);
  std::vector<int> block_row_;
  std::vector<int> block_column_;
  std::vector<int> block_start_;
  std::vector<int> column_stride_;       // per block column
  std::vector<int> column_first_block_;  // per block column, + end

  std::vector<Block, Eigen::aligned_allocator<Block>> g_;
  std::vector<Block, Eigen::aligned_allocator<Block>> w_;
  Eigen::SparseMatrix<double> matrix_;
  std::unique_ptr<Factorization> factorization_;
};

extern template class CycleSpaceSystem<3>;
extern template class CycleSpaceSystem<6>;

}  // namespace cbpgo

#endif  // CBPGO_CYCLE_SPACE_SYSTEM_H_
