#include "cbpgo/cycle_space_system.h"

#include <algorithm>

#include "Eigen/CholmodSupport"
#include "Eigen/Cholesky"
#include "cbpgo/internal/openmp_team_limit.h"
#include "cbpgo/mcb/parallel_for.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {
// Assembly of N: the fewest block columns a thread is started for (see
// mcb::ParallelFor; a column costs about its cycle's length in 6x6 products).
constexpr int kColumnsPerThread = 64;
}  // namespace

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
  // The factor covers the first `factored_cycles` cycles; the cycles after
  // them (the border, ExtendFactor) are eliminated densely:
  // X = N11^-1 N12 (kDim columns per border cycle, kept as computed; the
  // first x_columns columns of X(), room for the largest border so that a
  // joining cycle copies nothing) and the Cholesky factor of the Schur
  // complement S = N22 - N12^T X.
  int factored_cycles = 0;
  int x_columns = 0;
  // X's storage, only ever grown: a replay refactorizes hundreds of times,
  // and X (11 MB at the end of sphere2500) allocated anew each time kept
  // glibc's mmap threshold at its size, so the factors and solves of the
  // same size range came from the heap and stayed resident when freed.
  std::vector<double> x_storage;
  Eigen::Map<Eigen::MatrixXd> X() {
    return Eigen::Map<Eigen::MatrixXd>(x_storage.data(),
                                       kDim * factored_cycles, x_columns);
  }
  Eigen::Map<const Eigen::MatrixXd> X() const {
    return Eigen::Map<const Eigen::MatrixXd>(
        x_storage.data(), kDim * factored_cycles, x_columns);
  }
  Eigen::MatrixXd schur;
  Eigen::LLT<Eigen::MatrixXd> schur_factor;
};

template <int kDim>
CycleSpaceSystem<kDim>::CycleSpaceSystem(
    const std::vector<std::vector<int>>& cycle_edges, int num_edges,
    int num_threads)
    : num_threads_(std::max(1, num_threads)),
      entry_begin_{0},
      factorization_(new Factorization) {
  Append(cycle_edges, num_edges);
  BuildPattern();
}

template <int kDim>
void CycleSpaceSystem<kDim>::Append(
    const std::vector<std::vector<int>>& cycle_edges, int num_edges) {
  CHECK_GE(num_edges, this->num_edges());
  edge_entries_.resize(num_edges);
  w_.resize(num_edges, Block::Identity());
  for (const std::vector<int>& edges : cycle_edges) {
    const int i = num_cycles();
    for (const int edge : edges) {
      CHECK(edge >= 0 && edge < num_edges) << "edge " << edge;
      edge_entries_[edge].push_back(static_cast<int>(entry_edge_.size()));
      entry_edge_.push_back(edge);
      entry_cycle_.push_back(i);
    }
    entry_begin_.push_back(static_cast<int>(entry_edge_.size()));
  }
  g_.resize(entry_edge_.size(), Block::Zero());
  if (!cycle_edges.empty()) {
    // The old factor stays usable for the old cycles (ExtendFactor).
    pattern_current_ = false;
    factorization_->analyzed = false;
    factorization_->factorized = false;
  }
}

template <int kDim>
void CycleSpaceSystem<kDim>::BuildPattern() {
  const int num_cycles = this->num_cycles();
  block_row_.clear();
  block_column_.clear();
  block_start_.clear();
  column_stride_.clear();
  column_first_block_.clear();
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
  pattern_current_ = true;
}

template <int kDim>
CycleSpaceSystem<kDim>::~CycleSpaceSystem() = default;

template <int kDim>
bool CycleSpaceSystem<kDim>::Analyze(std::string* error) {
  if (!pattern_current_) BuildPattern();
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
  if (!factorization_->analyzed && !Analyze(error)) return false;
  factorization_->factorized = false;
  factorization_->factored_cycles = 0;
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
  }, kColumnsPerThread);
  {
    const internal::OpenMpTeamLimit limit(num_threads_);
    factorization_->cholmod.factorize(matrix_);
  }
  if (factorization_->cholmod.info() != Eigen::Success) {
    *error =
        "the cycle-space matrix G W G^T is not numerically positive definite "
        "(are the cycles independent?)";
    return false;
  }
  factorization_->factorized = true;
  factorization_->factored_cycles = num_cycles();
  // n1 rows and no border columns yet (ExtendFactor makes room for them).
  factorization_->x_columns = 0;
  factorization_->schur.resize(0, 0);
  return true;
}

template <int kDim>
bool CycleSpaceSystem<kDim>::ExtendFactor(int max_border_cycles) {
  Factorization& f = *factorization_;
  const int factored = f.factored_cycles;
  const int border = num_cycles() - factored;
  if (factored == 0 || border > max_border_cycles) return false;
  if (border == 0) return f.factorized;
  const int n1 = kDim * factored;
  const int nb = kDim * border;
  const int known = f.x_columns / kDim;  // border cycles
  // The blocks N_ij of the new border cycles j with every cycle i, from the
  // current G and W (as Factorize() assembles a column).
  Eigen::MatrixXd n12 = Eigen::MatrixXd::Zero(n1, nb - kDim * known);
  Eigen::MatrixXd n22 = Eigen::MatrixXd::Zero(nb, nb - kDim * known);
  for (int j = factored + known; j < num_cycles(); ++j) {
    const int column = kDim * (j - factored - known);
    for (int q = entry_begin_[j]; q < entry_begin_[j + 1]; ++q) {
      const int edge = entry_edge_[q];
      const Block w_gt = w_[edge] * g_[q].transpose();
      for (const int p : edge_entries_[edge]) {
        const int i = entry_cycle_[p];
        if (i < factored) {
          n12.template block<kDim, kDim>(kDim * i, column) += g_[p] * w_gt;
        } else {
          n22.template block<kDim, kDim>(kDim * (i - factored), column) +=
              g_[p] * w_gt;
        }
      }
    }
  }
  const Eigen::MatrixXd x_new = f.cholmod.solve(n12);
  if (f.cholmod.info() != Eigen::Success || !x_new.allFinite()) return false;
  // S = N22 - N12^T N11^-1 N12: the new columns from the current values,
  // the old ones as they were computed (the whole is a preconditioner).
  Eigen::MatrixXd schur(nb, nb);
  const int old = kDim * known;
  schur.topLeftCorner(old, old) = f.schur;
  Eigen::MatrixXd new_columns = n22;
  new_columns.topRows(old).noalias() -= f.X().leftCols(old).transpose() * n12;
  new_columns.bottomRows(nb - old).noalias() -= x_new.transpose() * n12;
  schur.rightCols(nb - old) = new_columns;
  schur.bottomLeftCorner(nb - old, old) =
      new_columns.topRows(old).transpose();
  f.schur_factor.compute(schur);
  if (f.schur_factor.info() != Eigen::Success) return false;
  // Room for the largest border (nb <= kDim max_border_cycles): joining
  // cycles write their columns in place (a copy of X per cycle was the
  // largest allocation of a 3D replay), the first ones stay where they are
  // (the rows do not change until the next Factorize()).
  const size_t needed = static_cast<size_t>(n1) * kDim * max_border_cycles;
  if (f.x_storage.size() < needed) {
    // A quarter ahead: n1 grows with every factorization.
    std::vector<double> grown(needed + needed / 4);
    std::copy(f.x_storage.begin(),
              f.x_storage.begin() + static_cast<size_t>(n1) * old,
              grown.begin());
    f.x_storage.swap(grown);
  }
  f.x_columns = nb;
  f.X().middleCols(old, nb - old) = x_new;
  f.schur.swap(schur);
  f.factorized = true;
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
  return SolveColumns(rhs);
}

template <int kDim>
Eigen::MatrixXd CycleSpaceSystem<kDim>::SolveColumns(
    const Eigen::MatrixXd& rhs) const {
  const Factorization& f = *factorization_;
  const int n1 = kDim * f.factored_cycles;
  if (n1 == rhs.rows()) return f.cholmod.solve(rhs);
  // Block elimination of the border: x2 = S^-1 (r2 - X^T r1),
  // x1 = N11^-1 r1 - X x2 (N12^T N11^-1 r1 = X^T r1).
  const int nb = static_cast<int>(rhs.rows()) - n1;
  CHECK_EQ(nb, f.x_columns) << "ExtendFactor() first";
  Eigen::MatrixXd out(rhs.rows(), rhs.cols());
  const auto x = f.X().leftCols(nb);
  out.bottomRows(nb) = f.schur_factor.solve(rhs.bottomRows(nb) -
                                            x.transpose() * rhs.topRows(n1));
  out.topRows(n1) = f.cholmod.solve(Eigen::MatrixXd(rhs.topRows(n1))) -
                    x * out.bottomRows(nb);
  return out;
}

template <int kDim>
bool CycleSpaceSystem<kDim>::ConditionalCovariance(
    const std::vector<int>& edges,
    const std::vector<Block, Eigen::aligned_allocator<Block>>& g,
    const Block& own, Block* conditional) const {
  CHECK_EQ(edges.size(), g.size());
  const Factorization& f = *factorization_;
  if (num_cycles() > 0 &&
      (!f.factorized ||
       kDim * num_cycles() != kDim * f.factored_cycles + f.x_columns)) {
    return false;
  }
  // The candidate's blocks summed per edge (a repeated edge adds up), as
  // Factorize() assembles a cycle's.
  std::vector<int> order(edges.size());
  for (size_t h = 0; h < order.size(); ++h) order[h] = static_cast<int>(h);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return edges[a] < edges[b]; });
  Block n_cc = own;
  Eigen::MatrixXd n_c = Eigen::MatrixXd::Zero(kDim * num_cycles(), kDim);
  for (size_t a = 0; a < order.size();) {
    const int edge = edges[order[a]];
    CHECK(edge >= 0 && edge < num_edges()) << "edge " << edge;
    Block sum = Block::Zero();
    for (; a < order.size() && edges[order[a]] == edge; ++a) {
      sum += g[order[a]];
    }
    const Block w_gt = w_[edge] * sum.transpose();
    n_cc += sum * w_gt;
    for (const int p : edge_entries_[edge]) {
      n_c.template middleRows<kDim>(kDim * entry_cycle_[p]) += g_[p] * w_gt;
    }
  }
  *conditional = n_cc;
  if (num_cycles() == 0) return true;
  const Eigen::MatrixXd x = SolveColumns(n_c);
  if (!x.allFinite()) return false;
  conditional->noalias() -= n_c.transpose() * x;
  return conditional->allFinite();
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
