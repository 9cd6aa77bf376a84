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
void PairwiseConsistency<Traits>::Cycle(int i, int j, Vector* c, Matrix* own,
                                        Matrix* rest) const {
  using Group = typename Traits::Group;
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
  *c = (inverse_bi * y * t_bi).Log();

  const Matrix r = inverse_bi.Adjoint();
  const Matrix ad_y = y.Inverse().Adjoint();
  // g = sum_p G_p delta_vp + N_i n_i + N_j n_j; Cov(delta) is symmetric in
  // (p, q), so each pair of terms is one product and its transpose.
  const std::array<Matrix, 4> g = {
      Matrix(-r * ad_y * x_i.Inverse().Adjoint()), r,
      Matrix(r * x_j.Inverse().Adjoint()), Matrix(-r)};
  Matrix odometry = Matrix::Zero(), cross = Matrix::Zero();
  for (int p = 0; p < 4; ++p) {
    odometry.noalias() +=
        g[p] * odometry_.CrossCovariance(v[p], v[p]) * g[p].transpose();
    for (int q = p + 1; q < 4; ++q) {
      cross.noalias() +=
          g[p] * odometry_.CrossCovariance(v[p], v[q]) * g[q].transpose();
    }
  }
  odometry += cross + cross.transpose();
  const Matrix n_i = -r * ad_y * t_bi.Adjoint();
  const Matrix n_j = r * t_bj.Adjoint();
  const Matrix jacobian = RightJacobianInverse(*c);
  *own = jacobian * n_i * odometry_.Covariance(i) * n_i.transpose() *
         jacobian.transpose();
  *rest = jacobian *
          (odometry + n_j * odometry_.Covariance(j) * n_j.transpose()) *
          jacobian.transpose();
  *rest = 0.5 * (*rest + rest->transpose());
}

template <typename Traits>
double PairwiseConsistency<Traits>::ChiSquare(const Vector& c,
                                              const Matrix& covariance) {
  const Eigen::LDLT<Matrix> ldlt(covariance);
  const double chi_square = c.dot(ldlt.solve(c));
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() ||
      !std::isfinite(chi_square)) {
    return std::numeric_limits<double>::infinity();
  }
  return chi_square;
}

template <typename Traits>
typename PairwiseConsistency<Traits>::Pair PairwiseConsistency<Traits>::Test(
    int i, int j, double max_chi_square) const {
  Vector c;
  Matrix own, rest;
  Cycle(i, j, &c, &own, &rest);
  Pair pair;
  pair.chi_square = ChiSquare(c, own + rest);
  pair.spread = pair.chi_square <= max_chi_square
                    ? PredictionSpread(own, rest)
                    : std::numeric_limits<double>::infinity();
  return pair;
}

template <typename Traits>
bool PairwiseConsistency<Traits>::Corroborates(int i, int j,
                                               double max_chi_square,
                                               double max_spread) const {
  Vector c;
  Matrix own, rest;
  Cycle(i, j, &c, &own, &rest);
  if (!(ChiSquare(c, own + rest) <= max_chi_square)) return false;
  if (!(max_spread < std::numeric_limits<double>::infinity())) {
    return std::isfinite(PredictionSpread(own, rest));
  }
  // spread < max_spread, the largest generalized eigenvalue of (rest, own)
  // below it, iff max_spread own - rest is positive definite: a Cholesky
  // factorization, not the eigenproblem (a third of a test).
  const Eigen::LLT<Matrix> llt(max_spread * own - rest);
  return llt.info() == Eigen::Success;
}

template class PairwiseConsistency<CycleTraits2d>;
template class PairwiseConsistency<CycleTraits3d>;

}  // namespace cbpgo
