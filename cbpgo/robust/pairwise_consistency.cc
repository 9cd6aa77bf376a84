#include "cbpgo/robust/pairwise_consistency.h"

#include <array>
#include <cmath>
#include <limits>

#include "Eigen/Cholesky"
#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/robust/innovation.h"

namespace cbpgo {

template <typename Traits>
bool PairwiseConsistency<Traits>::Build(
    const typename Traits::Constraints& constraints, const SpanningTree& tree,
    std::string* error) {
  constraints_ = &constraints;
  return odometry_.Build(constraints, tree, error);
}

template <typename Traits>
typename PairwiseConsistency<Traits>::Pair PairwiseConsistency<Traits>::Test(
    int i, int j, double max_chi_square) const {
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;
  const auto& ci = (*constraints_)[i];
  const auto& cj = (*constraints_)[j];
  const std::array<int, 4> v = {
      odometry_.Index(ci.id_begin), odometry_.Index(ci.id_end),
      odometry_.Index(cj.id_begin), odometry_.Index(cj.id_end)};
  const Group& t_bi = odometry_.Pose(v[1]);
  const Group& t_bj = odometry_.Pose(v[3]);
  const Group x_i =
      odometry_.Pose(v[0]) * Traits::Measurement(ci) * t_bi.Inverse();
  const Group x_j =
      odometry_.Pose(v[2]) * Traits::Measurement(cj) * t_bj.Inverse();
  const Group y = x_i.Inverse() * x_j;
  const Group inverse_bi = t_bi.Inverse();
  const auto c = (inverse_bi * y * t_bi).Log();

  const Matrix r = inverse_bi.Adjoint();
  const Matrix ad_y = y.Inverse().Adjoint();
  // g = sum_p G_p delta_vp + N_i n_i + N_j n_j.
  const std::array<Matrix, 4> g = {
      Matrix(-r * ad_y * x_i.Inverse().Adjoint()), r,
      Matrix(r * x_j.Inverse().Adjoint()), Matrix(-r)};
  Matrix odometry = Matrix::Zero();
  for (int p = 0; p < 4; ++p) {
    for (int q = 0; q < 4; ++q) {
      odometry += g[p] * odometry_.CrossCovariance(v[p], v[q]) *
                  g[q].transpose();
    }
  }
  const Matrix n_i = -r * ad_y * t_bi.Adjoint();
  const Matrix n_j = r * t_bj.Adjoint();
  const Matrix jacobian = RightJacobianInverse(c);
  const Matrix own = jacobian * n_i * odometry_.Covariance(i) *
                     n_i.transpose() * jacobian.transpose();
  const Matrix rest =
      jacobian *
      (odometry + n_j * odometry_.Covariance(j) * n_j.transpose()) *
      jacobian.transpose();

  Pair pair;
  const Matrix covariance = own + rest;
  const Eigen::LDLT<Matrix> ldlt(covariance);
  pair.chi_square = c.dot(ldlt.solve(c));
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !std::isfinite(pair.chi_square)) {
    pair.chi_square = std::numeric_limits<double>::infinity();
  }
  pair.spread =
      pair.chi_square <= max_chi_square
          ? PredictionSpread(own, Matrix(0.5 * (rest + rest.transpose())))
          : std::numeric_limits<double>::infinity();
  return pair;
}

template class PairwiseConsistency<CycleTraits2d>;
template class PairwiseConsistency<CycleTraits3d>;

}  // namespace cbpgo
