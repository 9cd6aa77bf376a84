#include "cbpgo/robust/relative_pose_covariance.h"

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "Eigen/SparseCholesky"
#include "Eigen/SparseCore"
#include "cholmod.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/robust/innovation.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// The fill-reducing ordering of H: nested dissection (METIS, through
// CHOLMOD) of the pose graph, each pose's kDim columns kept together. A
// covariance query's forward solve walks the elimination tree from its two
// poses to the root, and nested dissection keeps that tree shallow: on
// kitti_00 (a long chain with few loops) AMD's tree gives queries a reach of
// ~2900 columns, this one ~70, for about the same nnz(L). AMD on the same
// pose graph if METIS fails.
template <int kDim>
struct PoseNestedDissection {
  template <typename MatrixType>
  void operator()(const MatrixType& h,
                  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic,
                                           int>& permutation) const {
    const int columns = static_cast<int>(h.cols());
    const int poses = columns / kDim;
    // The pose graph's pattern, lower triangle (CHOLMOD's stype -1).
    std::vector<int> outer(1, 0), inner;
    for (int pose = 0; pose < poses; ++pose) {
      std::vector<int> rows(1, pose);
      for (typename MatrixType::InnerIterator it(h, pose * kDim); it; ++it) {
        const int row = static_cast<int>(it.row()) / kDim;
        if (row > pose) rows.push_back(row);
      }
      std::sort(rows.begin(), rows.end());
      rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
      inner.insert(inner.end(), rows.begin(), rows.end());
      outer.push_back(static_cast<int>(inner.size()));
    }
    cholmod_common common;
    cholmod_start(&common);
    common.print = 0;
    cholmod_sparse graph{};
    graph.nrow = graph.ncol = poses;
    graph.nzmax = inner.size();
    graph.p = outer.data();
    graph.i = inner.data();
    graph.stype = -1;
    graph.itype = CHOLMOD_INT;
    graph.xtype = CHOLMOD_PATTERN;
    graph.dtype = CHOLMOD_DOUBLE;
    graph.sorted = 1;
    graph.packed = 1;
    std::vector<int> order(poses);
    if (poses > 0 &&
        !cholmod_metis(&graph, nullptr, 0, /*postorder=*/1, order.data(),
                       &common) &&
        !cholmod_amd(&graph, nullptr, 0, order.data(), &common)) {
      std::iota(order.begin(), order.end(), 0);
    }
    cholmod_finish(&common);
    // Eigen's convention, as CHOLMOD's: indices[new] = old.
    permutation.resize(columns);
    for (int k = 0; k < poses; ++k) {
      for (int d = 0; d < kDim; ++d) {
        permutation.indices()[k * kDim + d] = order[k] * kDim + d;
      }
    }
  }
};

}  // namespace

template <typename Traits>
struct RelativePoseCovariance<Traits>::Factor {
  static constexpr int kDim = Traits::kTangentSize;
  std::unordered_map<int, int> index;  // id -> pose index
  std::vector<Group> poses;            // by index
  std::vector<int> block;              // by index: first column, -1: anchor
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                       PoseNestedDissection<Traits::kTangentSize>>
      llt;
  // The elimination tree of L: parent[j] = the first off-diagonal row of
  // column j (-1 at a root). The forward solve of a right-hand side with
  // rows R touches only the columns on the tree paths from R to the roots.
  std::vector<int> parent;
  // The pattern of H at the last analyzePattern(): while it is the same
  // (the same poses, anchor and edges: Gauss-Newton iterations on one
  // accepted graph), the ordering and symbolic analysis are reused.
  std::vector<int> outer, inner;
  bool analyzed = false;
  // Workspaces of the forward solve, one per thread of Covariances(): n x
  // kDim (row-major: the solve works on rows), zero outside a solve.
  struct Workspace {
    Eigen::Matrix<double, Eigen::Dynamic, kDim, Eigen::RowMajor> y;
    std::vector<char> visited;
    std::vector<int> reach;
  };
  mutable std::vector<Workspace> workspaces;
  Matrix Solve(int id_a, int id_b, Workspace* w) const;
};

template <typename Traits>
RelativePoseCovariance<Traits>::RelativePoseCovariance() = default;
template <typename Traits>
RelativePoseCovariance<Traits>::~RelativePoseCovariance() = default;

template <typename Traits>
bool RelativePoseCovariance<Traits>::Compute(
    const typename Traits::Constraints& constraints,
    const typename Traits::Poses& poses, int anchor_id, std::string* error,
    Eigen::VectorXd* gauss_newton_step) {
  constexpr int kDim = Traits::kTangentSize;
  if (factor_ == nullptr) factor_ = std::make_unique<Factor>();
  Factor& f = *factor_;
  f.index.clear();
  f.poses.clear();
  f.block.clear();
  int columns = 0;
  for (const auto& [id, pose] : poses) {
    f.index.emplace(id, static_cast<int>(f.poses.size()));
    f.poses.push_back(Traits::ToGroup(pose));
    f.block.push_back(id == anchor_id ? -1 : columns);
    if (id != anchor_id) columns += kDim;
  }
  Eigen::VectorXd gradient = Eigen::VectorXd::Zero(columns);
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(constraints.size() * 4 * kDim * kDim);
  auto add = [&triplets](int row, int col, const Matrix& block) {
    if (row < 0 || col < 0) return;
    for (int i = 0; i < kDim; ++i) {
      for (int j = 0; j < kDim; ++j) {
        if (row + i >= col + j) triplets.emplace_back(row + i, col + j, block(i, j));
      }
    }
  };
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto& c = constraints[k];
    if (c.id_begin == c.id_end) continue;
    Matrix covariance;
    if (!ConstraintCovariance(c, static_cast<int>(k), &covariance, error)) {
      return false;
    }
    const int i = f.index.at(c.id_begin);
    const int j = f.index.at(c.id_end);
    const Group relative = f.poses[i].Inverse() * f.poses[j];
    const auto r = (Traits::Measurement(c).Inverse() * relative).Log();
    const Matrix a_j = RightJacobianInverse(r);
    const Matrix a_i = -a_j * relative.Inverse().Adjoint();
    const Matrix& omega = c.information;
    // Lower triangle only: the row block of the later column goes first.
    const int bi = f.block[i], bj = f.block[j];
    add(bi, bi, a_i.transpose() * omega * a_i);
    add(bj, bj, a_j.transpose() * omega * a_j);
    if (bi > bj) add(bi, bj, a_i.transpose() * omega * a_j);
    if (bj > bi) add(bj, bi, a_j.transpose() * omega * a_i);
    if (bi >= 0) gradient.segment<kDim>(bi) += a_i.transpose() * omega * r;
    if (bj >= 0) gradient.segment<kDim>(bj) += a_j.transpose() * omega * r;
  }
  Eigen::SparseMatrix<double> h(columns, columns);
  h.setFromTriplets(triplets.begin(), triplets.end());
  h.makeCompressed();
  const bool same_pattern =
      f.analyzed && f.outer.size() == static_cast<size_t>(h.outerSize()) + 1 &&
      f.inner.size() == static_cast<size_t>(h.nonZeros()) &&
      std::equal(f.outer.begin(), f.outer.end(), h.outerIndexPtr()) &&
      std::equal(f.inner.begin(), f.inner.end(), h.innerIndexPtr());
  if (!same_pattern) {
    f.llt.analyzePattern(h);
    f.outer.assign(h.outerIndexPtr(), h.outerIndexPtr() + h.outerSize() + 1);
    f.inner.assign(h.innerIndexPtr(), h.innerIndexPtr() + h.nonZeros());
    f.analyzed = true;
  }
  f.llt.factorize(h);
  if (f.llt.info() != Eigen::Success) {
    *error = "the information matrix of the poses is not positive definite";
    return false;
  }
  const Eigen::SparseMatrix<double>& l = f.llt.matrixL().nestedExpression();
  f.parent.assign(columns, -1);
  for (int j = 0; j < columns; ++j) {
    // Rows are sorted within a column, the diagonal first.
    const int begin = l.outerIndexPtr()[j], end = l.outerIndexPtr()[j + 1];
    if (end - begin > 1) f.parent[j] = l.innerIndexPtr()[begin + 1];
  }
  f.workspaces.resize(1);
  for (auto& w : f.workspaces) {
    w.y.setZero(columns, kDim);
    w.visited.assign(columns, 0);
  }
  if (gauss_newton_step != nullptr) {
    *gauss_newton_step = -f.llt.solve(gradient);
    if (!gauss_newton_step->allFinite()) {
      *error = "the Gauss-Newton step is not finite";
      return false;
    }
  }
  return true;
}

template <typename Traits>
void RelativePoseCovariance<Traits>::Retract(
    const Eigen::VectorXd& step, typename Traits::Poses* poses) const {
  constexpr int kDim = Traits::kTangentSize;
  CHECK(factor_ != nullptr);
  for (auto& [id, pose] : *poses) {
    const int column = factor_->block[factor_->index.at(id)];
    if (column < 0) continue;
    pose = Traits::ToPose(
        Traits::ToGroup(pose) *
        Group::Exp(typename Traits::Tangent(step.segment<kDim>(column))));
  }
}

template <typename Traits>
typename RelativePoseCovariance<Traits>::Matrix
RelativePoseCovariance<Traits>::Factor::Solve(int id_a, int id_b,
                                              Workspace* w) const {
  const Factor& f = *this;
  const int a = f.index.at(id_a);
  const int b = f.index.at(id_b);
  // U^T: the rows of pose a hold -Ad(T_b^-1 T_a)^T, those of b identity;
  // permuted into the factor's order (P H P^T = L L^T).
  const auto& permutation = f.llt.permutationP().indices();
  auto& y = w->y;
  std::vector<char>& visited = w->visited;
  std::vector<int>& reach = w->reach;
  reach.clear();
  auto set_rows = [&](int pose, const Matrix& block) {
    if (f.block[pose] < 0) return;
    for (int row = 0; row < kDim; ++row) {
      const int r = permutation[f.block[pose] + row];
      y.row(r) += block.row(row);
      for (int j = r; j >= 0 && !visited[j]; j = f.parent[j]) {
        visited[j] = 1;
        reach.push_back(j);
      }
    }
  };
  if (a != b) {
    set_rows(a, -(f.poses[b].Inverse() * f.poses[a]).Adjoint().transpose());
    set_rows(b, Matrix::Identity());
  }
  // Y = L^-1 P U^T over the reach, in increasing column order (a column's
  // ancestors come after it), then Cov = Y^T Y.
  std::sort(reach.begin(), reach.end());
  const Eigen::SparseMatrix<double>& l = f.llt.matrixL().nestedExpression();
  Matrix covariance = Matrix::Zero();
  for (const int j : reach) {
    const int begin = l.outerIndexPtr()[j], end = l.outerIndexPtr()[j + 1];
    y.row(j) /= l.valuePtr()[begin];
    for (int p = begin + 1; p < end; ++p) {
      y.row(l.innerIndexPtr()[p]) -= l.valuePtr()[p] * y.row(j);
    }
    covariance += y.row(j).transpose() * y.row(j);
  }
  for (const int j : reach) {
    y.row(j).setZero();
    visited[j] = 0;
  }
  return covariance;
}

template <typename Traits>
typename RelativePoseCovariance<Traits>::Matrix
RelativePoseCovariance<Traits>::Covariance(int id_a, int id_b) const {
  CHECK(factor_ != nullptr);
  return factor_->Solve(id_a, id_b, &factor_->workspaces[0]);
}

template <typename Traits>
void RelativePoseCovariance<Traits>::Covariances(
    const std::vector<std::pair<int, int>>& pairs, int num_threads,
    std::vector<Matrix, Eigen::aligned_allocator<Matrix>>* covariances) const {
  CHECK(factor_ != nullptr);
  const Factor& f = *factor_;
  const int threads = std::max(
      1, std::min(mcb::ResolveNumThreads(num_threads),
                  static_cast<int>(pairs.size())));
  const int columns = static_cast<int>(f.workspaces[0].y.rows());
  while (static_cast<int>(f.workspaces.size()) < threads) {
    typename Factor::Workspace w;
    w.y.setZero(columns, Traits::kTangentSize);
    w.visited.assign(columns, 0);
    f.workspaces.push_back(std::move(w));
  }
  covariances->resize(pairs.size());
  mcb::ParallelFor(0, static_cast<int>(pairs.size()), threads,
                   [&](int thread, int i) {
                     (*covariances)[i] = f.Solve(pairs[i].first,
                                                 pairs[i].second,
                                                 &f.workspaces[thread]);
                   });
}

template class RelativePoseCovariance<CycleTraits2d>;
template class RelativePoseCovariance<CycleTraits3d>;

}  // namespace cbpgo
