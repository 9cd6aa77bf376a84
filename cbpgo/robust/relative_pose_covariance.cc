#include "cbpgo/robust/relative_pose_covariance.h"

#include <unordered_map>

#include "Eigen/SparseCholesky"
#include "Eigen/SparseCore"
#include "cbpgo/robust/innovation.h"
#include "glog/logging.h"

namespace cbpgo {

template <typename Traits>
struct RelativePoseCovariance<Traits>::Factor {
  static constexpr int kDim = Traits::kTangentSize;
  std::unordered_map<int, int> index;  // id -> pose index
  std::vector<Group> poses;            // by index
  std::vector<int> block;              // by index: first column, -1: anchor
  Eigen::SimplicialLLT<Eigen::SparseMatrix<double>, Eigen::Lower,
                       Eigen::AMDOrdering<int>>
      llt;
};

template <typename Traits>
RelativePoseCovariance<Traits>::RelativePoseCovariance() = default;
template <typename Traits>
RelativePoseCovariance<Traits>::~RelativePoseCovariance() = default;

template <typename Traits>
bool RelativePoseCovariance<Traits>::Compute(
    const typename Traits::Constraints& constraints,
    const typename Traits::Poses& poses, int anchor_id, std::string* error) {
  constexpr int kDim = Traits::kTangentSize;
  factor_ = std::make_unique<Factor>();
  Factor& f = *factor_;
  int columns = 0;
  for (const auto& [id, pose] : poses) {
    f.index.emplace(id, static_cast<int>(f.poses.size()));
    f.poses.push_back(Traits::ToGroup(pose));
    f.block.push_back(id == anchor_id ? -1 : columns);
    if (id != anchor_id) columns += kDim;
  }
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
  }
  Eigen::SparseMatrix<double> h(columns, columns);
  h.setFromTriplets(triplets.begin(), triplets.end());
  f.llt.compute(h);
  if (f.llt.info() != Eigen::Success) {
    *error = "the information matrix of the poses is not positive definite";
    return false;
  }
  return true;
}

template <typename Traits>
typename RelativePoseCovariance<Traits>::Matrix
RelativePoseCovariance<Traits>::Covariance(int id_a, int id_b) const {
  constexpr int kDim = Traits::kTangentSize;
  CHECK(factor_ != nullptr);
  const Factor& f = *factor_;
  const int a = f.index.at(id_a);
  const int b = f.index.at(id_b);
  // U^T: the columns of pose a hold -Ad(T_b^-1 T_a)^T, those of b identity.
  const Matrix ad = (f.poses[b].Inverse() * f.poses[a]).Adjoint();
  const int n = static_cast<int>(f.llt.permutationP().size());
  Eigen::SparseMatrix<double> ut(n, kDim);
  std::vector<Eigen::Triplet<double>> entries;
  const auto& permutation = f.llt.permutationP().indices();
  for (int col = 0; col < kDim; ++col) {
    for (int row = 0; row < kDim; ++row) {
      if (f.block[a] >= 0 && a != b) {
        entries.emplace_back(permutation[f.block[a] + row], col,
                             -ad(col, row));
      }
      if (f.block[b] >= 0 && a != b) {
        if (row == col) entries.emplace_back(permutation[f.block[b] + row], col, 1.0);
      }
    }
  }
  ut.setFromTriplets(entries.begin(), entries.end());
  // A sparse right-hand side: the solve touches only the columns the
  // elimination tree reaches from those of a and b.
  f.llt.matrixL().solveInPlace(ut);
  return Matrix(Eigen::MatrixXd(ut.transpose() * ut));
}

template class RelativePoseCovariance<CycleTraits2d>;
template class RelativePoseCovariance<CycleTraits3d>;

}  // namespace cbpgo
