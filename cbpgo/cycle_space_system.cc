#include "cbpgo/cycle_space_system.h"

#include <algorithm>

#include "Eigen/CholmodSupport"
#include "cbpgo/mcb/parallel_for.h"
#include "glog/logging.h"

namespace cbpgo {

template <int kDim>
struct CycleSpaceSystem<kDim>::Factorization {
  // The library reports failures through Factorize()'s return value; keep
  // CHOLMOD from printing its own warnings to stdout.
  Factorization() { cholmod.cholmod().print = 0; }

  // CHOLMOD picks simplicial or supernodal LL^T from the symbolic analysis.
  Eigen::CholmodDecomposition<Eigen::SparseMatrix<double>, Eigen::Lower>
      cholmod;
  bool analyzed = false;
  bool factorized = false;
};

template <int kDim>
CycleSpaceSystem<kDim>::CycleSpaceSystem(
    const std::vector<std::vector<int>>& cycle_edges, int num_edges,
    int num_threads)
    : num_threads_(std::max(1, num_threads)),
      edge_entries_(num_edges),
      w_(num_edges, Block::Identity()),
      factorization_(new Factorization) {
  const int num_cycles = static_cast<int>(cycle_edges.size());
  entry_begin_.reserve(num_cycles + 1);
  entry_begin_.push_back(0);
  for (int i = 0; i < num_cycles; ++i) {
    for (const int edge : cycle_edges[i]) {
      CHECK(edge >= 0 && edge < num_edges) << "edge " << edge;
      edge_entries_[edge].push_back(static_cast<int>(entry_edge_.size()));
      entry_edge_.push_back(edge);
      entry_cycle_.push_back(i);
    }
    entry_begin_.push_back(static_cast<int>(entry_edge_.size()));
  }
  g_.assign(entry_edge_.size(), Block::Zero());

  // The pattern, block column by block column: cycle i >= j shares an edge
  // with cycle j iff N_ij != 0 (generically). A marker array keeps the cost
  // at O(sum_k m_k^2) with no per-pair storage.
  std::vector<int> marker(num_cycles, -1);
  std::vector<int> rows;
  std::vector<int> outer(kDim * num_cycles + 1, 0);
  std::vector<int> inner;
  int value_count = 0;
  for (int j = 0; j < num_cycles; ++j) {
    rows.clear();
    for (int q = entry_begin_[j]; q < entry_begin_[j + 1]; ++q) {
      for (const int p : edge_entries_[entry_edge_[q]]) {
        const int i = entry_cycle_[p];
        if (i >= j && marker[i] != j) {
          marker[i] = j;
          rows.push_back(i);
        }
      }
    }
    std::sort(rows.begin(), rows.end());
    const int count = static_cast<int>(rows.size());
    for (int c = 0; c < kDim; ++c) {
      outer[kDim * j + c] = value_count + c * count * kDim;
      for (const int i : rows) {
        for (int r = 0; r < kDim; ++r) inner.push_back(kDim * i + r);
      }
    }
    for (int b = 0; b < count; ++b) {
      block_column_.push_back(j);
      block_row_.push_back(rows[b]);
      block_start_.push_back(value_count + b * kDim);
    }
    column_stride_.push_back(count * kDim);
    column_first_block_.push_back(static_cast<int>(block_row_.size()) - count);
    value_count += count * kDim * kDim;
  }
  column_first_block_.push_back(static_cast<int>(block_row_.size()));
  outer[kDim * num_cycles] = value_count;

  const int n = kDim * num_cycles;
  matrix_.resize(n, n);
  matrix_.resizeNonZeros(value_count);
  std::copy(outer.begin(), outer.end(), matrix_.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), matrix_.innerIndexPtr());
  std::fill(matrix_.valuePtr(), matrix_.valuePtr() + value_count, 0.0);
}

template <int kDim>
CycleSpaceSystem<kDim>::~CycleSpaceSystem() = default;

template <int kDim>
bool CycleSpaceSystem<kDim>::Analyze(std::string* error) {
  if (num_cycles() == 0) {
    factorization_->analyzed = true;
    return true;
  }
  // Any positive definite values give the symbolic analysis its pattern.
  for (int b = 0; b < num_blocks(); ++b) {
    BlockAt(b) = block_row_[b] == block_column_[b]
                     ? Block(Block::Identity())
                     : Block(Block::Zero());
  }
  factorization_->cholmod.analyzePattern(matrix_);
  if (factorization_->cholmod.info() != Eigen::Success) {
    *error = "CHOLMOD symbolic analysis failed";
    return false;
  }
  factorization_->analyzed = true;
  return true;
}

template <int kDim>
int64_t CycleSpaceSystem<kDim>::BlockBytes(int64_t num_entries,
                                           int num_edges) {
  const int64_t block = sizeof(Block);
  // G and three ints per entry; W, an index vector and its header per edge.
  return num_entries * (block + 3 * sizeof(int)) +
         int64_t{num_edges} * (block + sizeof(std::vector<int>));
}

template <int kDim>
int64_t CycleSpaceSystem<kDim>::MemoryBytes() const {
  const int64_t pattern =
      int64_t{matrix_.nonZeros()} * (sizeof(double) + sizeof(int)) +
      int64_t{num_blocks()} * 3 * sizeof(int);
  return BlockBytes(num_entries(), num_edges()) + pattern;
}

template <int kDim>
int64_t CycleSpaceSystem<kDim>::FactorBytes() const {
  CHECK(factorization_->analyzed) << "Analyze() first";
  if (num_cycles() == 0) return 0;
  const double lnz = factorization_->cholmod.cholmod().lnz;
  return static_cast<int64_t>(lnz * (sizeof(double) + sizeof(int))) +
         int64_t{matrix_.nonZeros()} * (sizeof(double) + sizeof(int));
}

template <int kDim>
bool CycleSpaceSystem<kDim>::Factorize(std::string* error) {
  CHECK(factorization_->analyzed) << "Analyze() first";
  factorization_->factorized = false;
  if (num_cycles() == 0) {
    factorization_->factorized = true;
    return true;
  }
  // Block column j owns the blocks N_ij, i >= j: columns are assembled
  // independently, each thread with its own row -> block map.
  std::vector<std::vector<int>> block_of_row(
      num_threads_, std::vector<int>(num_cycles(), -1));
  mcb::ParallelFor(0, num_cycles(), num_threads_, [&](int thread, int j) {
    std::vector<int>& block = block_of_row[thread];
    for (int b = column_first_block_[j]; b < column_first_block_[j + 1];
         ++b) {
      block[block_row_[b]] = b;
      BlockAt(b).setZero();
    }
    // N_ij += G_p (W_k G_q^T) for the entries q of cycle j and p of cycle
    // i >= j on the same edge k.
    for (int q = entry_begin_[j]; q < entry_begin_[j + 1]; ++q) {
      const int edge = entry_edge_[q];
      const Block w_gt = w_[edge] * g_[q].transpose();
      for (const int p : edge_entries_[edge]) {
        const int i = entry_cycle_[p];
        if (i < j) continue;
        BlockAt(block[i]).noalias() += g_[p] * w_gt;
      }
    }
  });
  factorization_->cholmod.factorize(matrix_);
  if (factorization_->cholmod.info() != Eigen::Success) {
    *error =
        "the cycle-space matrix G W G^T is not numerically positive definite "
        "(are the cycles independent?)";
    return false;
  }
  factorization_->factorized = true;
  return true;
}

template <int kDim>
Eigen::Map<typename CycleSpaceSystem<kDim>::Block, 0, Eigen::OuterStride<>>
CycleSpaceSystem<kDim>::BlockAt(int b) {
  return Eigen::Map<Block, 0, Eigen::OuterStride<>>(
      matrix_.valuePtr() + block_start_[b],
      Eigen::OuterStride<>(column_stride_[block_column_[b]]));
}

template <int kDim>
Eigen::VectorXd CycleSpaceSystem<kDim>::Solve(
    const Eigen::VectorXd& rhs) const {
  CHECK(factorization_->factorized) << "Factorize() first";
  CHECK_EQ(rhs.size(), kDim * num_cycles());
  if (num_cycles() == 0) return Eigen::VectorXd();
  return factorization_->cholmod.solve(rhs);
}

template <int kDim>
Eigen::VectorXd CycleSpaceSystem<kDim>::MultiplyG(
    const Eigen::VectorXd& x) const {
  CHECK_EQ(x.size(), kDim * num_edges());
  Eigen::VectorXd out = Eigen::VectorXd::Zero(kDim * num_cycles());
  for (int e = 0; e < num_entries(); ++e) {
    out.template segment<kDim>(kDim * entry_cycle_[e]) +=
        g_[e] * x.template segment<kDim>(kDim * entry_edge_[e]);
  }
  return out;
}

template <int kDim>
Eigen::VectorXd CycleSpaceSystem<kDim>::MultiplyWGTranspose(
    const Eigen::VectorXd& lambda) const {
  CHECK_EQ(lambda.size(), kDim * num_cycles());
  Eigen::VectorXd gt_lambda = Eigen::VectorXd::Zero(kDim * num_edges());
  for (int e = 0; e < num_entries(); ++e) {
    gt_lambda.template segment<kDim>(kDim * entry_edge_[e]) +=
        g_[e].transpose() *
        lambda.template segment<kDim>(kDim * entry_cycle_[e]);
  }
  for (int k = 0; k < num_edges(); ++k) {
    gt_lambda.template segment<kDim>(kDim * k) =
        w_[k] * gt_lambda.template segment<kDim>(kDim * k);
  }
  return gt_lambda;
}

template class CycleSpaceSystem<3>;
template class CycleSpaceSystem<6>;

}  // namespace cbpgo
