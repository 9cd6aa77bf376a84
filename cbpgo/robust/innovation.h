// The chi-square of a loop closure against a prediction of its relative
// pose: the test behind odometry_cycles.h and the posterior second chance of
// robust_solver.h.
//
// Noise model (objective.h): Z = Z̄ Exp(n), n ~ N(0, Omega^-1). The
// prediction P = P̄ Exp(eps), eps ~ N(0, Sigma_P) (right perturbation),
// independent of n. With E = Z^-1 P,
//     e = Log(E) ~= ē + J_r(ē)^-1 (eps - Ad(Ē^-1) n),
// so Sigma_e = J_r^-1 (Sigma_P + Ad(Ē^-1) Omega^-1 Ad(Ē^-1)^T) J_r^-T and
// chi2 = ē^T Sigma_e^-1 ē ~ chi2(d) for a consistent loop closure.

#ifndef CBPGO_ROBUST_INNOVATION_H_
#define CBPGO_ROBUST_INNOVATION_H_

#include <cmath>
#include <limits>
#include <string>

#include "Eigen/Cholesky"
#include "Eigen/Core"
#include "cbpgo/geometry/se2.h"
#include "cbpgo/geometry/se3.h"

namespace cbpgo {

inline Eigen::Matrix3d RightJacobianInverse(const Eigen::Vector3d& xi) {
  return SE2RightJacobianInverse<double>(xi);
}
inline Eigen::Matrix<double, 6, 6> RightJacobianInverse(
    const Eigen::Matrix<double, 6, 1>& xi) {
  return SE3RightJacobianInverse<double>(xi);
}

// Omega^-1 of a constraint; false, with *error naming it, if `information`
// is not positive definite (or not finite).
template <typename Constraint, typename Matrix>
bool ConstraintCovariance(const Constraint& constraint, int index,
                          Matrix* covariance, std::string* error) {
  const Matrix information = constraint.information;
  const Eigen::LLT<Matrix> llt(information);
  if (llt.info() != Eigen::Success || !information.allFinite()) {
    *error = "constraint " + std::to_string(index) + " (" +
             std::to_string(constraint.id_begin) + " -> " +
             std::to_string(constraint.id_end) +
             "): information matrix is not positive definite";
    return false;
  }
  *covariance = llt.solve(Matrix::Identity());
  return covariance->allFinite();
}

// chi2 of measurement `z` with covariance `z_covariance` against the
// prediction `prediction` with covariance `prediction_covariance`; +inf when
// not finite or the covariance is not positive definite.
template <typename Group, typename Matrix>
double InnovationChiSquare(const Group& z, const Matrix& z_covariance,
                           const Group& prediction,
                           const Matrix& prediction_covariance) {
  const Group error = z.Inverse() * prediction;
  const auto e = error.Log();
  const Matrix ad = error.Inverse().Adjoint();
  const Matrix j = RightJacobianInverse(e);
  const Matrix covariance =
      j * (prediction_covariance + ad * z_covariance * ad.transpose()) *
      j.transpose();
  const Eigen::LDLT<Matrix> ldlt(covariance);
  const double chi2 = e.dot(ldlt.solve(e));
  if (ldlt.info() != Eigen::Success || !std::isfinite(chi2) ||
      !ldlt.isPositive()) {
    return std::numeric_limits<double>::infinity();
  }
  return chi2;
}

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_INNOVATION_H_
