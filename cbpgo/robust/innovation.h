// The chi-square of a loop closure against a prediction of its relative
// pose: the test behind odometry_cycles.h and the posterior tests of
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
#include <vector>

#include "Eigen/Cholesky"
#include "Eigen/Core"
#include "Eigen/Eigenvalues"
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
  // May overflow for information near 1e-308; the tests then see an
  // infinite chi2.
  *covariance = llt.solve(Matrix::Identity());
  return true;
}

// The error of measurement `z` (covariance `z_covariance`) at relative pose
// `x`: e = Log(z^-1 x), J = J_r(e)^-1 and z's covariance in e's frame,
// J Ad(E^-1) Sigma_z Ad(E^-1)^T J^T (the noise model above).
template <typename Group, typename Matrix>
struct MeasurementError {
  MeasurementError(const Group& z, const Matrix& z_covariance, const Group& x) {
    const Group error = z.Inverse() * x;
    e = error.Log();
    j = RightJacobianInverse(e);
    const Matrix ad = error.Inverse().Adjoint();
    z_part = j * ad * z_covariance * ad.transpose() * j.transpose();
  }
  Eigen::Matrix<double, Matrix::RowsAtCompileTime, 1> e;
  Matrix j;
  Matrix z_part;
};

// chi2 of measurement `z` with covariance `z_covariance` against the
// prediction `prediction` with covariance `prediction_covariance`; +inf when
// not finite or the covariance is not positive definite. chi2 is also, to
// first order, the rise of the optimal f when the measurement joins (its
// cost to the rest of the graph). If `joint_s` is not null it receives the
// measurement's own term s = r^T Omega r at that joint optimum (the Kalman
// update's post-fit residual, r = Sigma_z' Sigma_e^-1 e): small for a stiff
// measurement the rest of the graph can follow.
template <typename Group, typename Matrix>
double InnovationChiSquare(const Group& z, const Matrix& z_covariance,
                           const Group& prediction,
                           const Matrix& prediction_covariance,
                           double* joint_s = nullptr) {
  const MeasurementError<Group, Matrix> m(z, z_covariance, prediction);
  const Matrix covariance =
      m.j * prediction_covariance * m.j.transpose() + m.z_part;
  const Eigen::LDLT<Matrix> ldlt(covariance);
  const auto whitened = ldlt.solve(m.e);
  const double chi2 = m.e.dot(whitened);
  if (ldlt.info() != Eigen::Success || !std::isfinite(chi2) ||
      !ldlt.isPositive()) {
    if (joint_s != nullptr) *joint_s = std::numeric_limits<double>::infinity();
    return std::numeric_limits<double>::infinity();
  }
  if (joint_s != nullptr) *joint_s = whitened.dot(m.z_part * whitened);
  return chi2;
}

// e^T Q^-1 e for Q = z_part - joint_part, the covariance of a residual e at
// a joint estimate (data snooping, below), in the measurements' whitened
// frame, where Q's eigenvalues are the redundancy numbers in [0, 1]: a
// direction with redundancy below 1e-6 is one the measurements alone
// determine (nothing else tests it, and e vanishes there with it) and is
// left out; a direct inverse of Q there loses the whole test to round-off
// (MIT: half of its loop closures came out 0, one at a true cost of 64).
template <typename Matrix, typename Vector>
double RedundancyChiSquare(const Matrix& z_part, const Matrix& joint_part,
                           const Vector& e) {
  constexpr double kMinRedundancy = 1e-6;
  const Eigen::LLT<Matrix> z_llt(z_part);
  if (z_llt.info() != Eigen::Success) return 0.0;
  // L^-1 Q L^-T = I - L^-1 joint_part L^-T.
  const Matrix joint_whitened = z_llt.matrixL().solve(
      z_llt.matrixL().solve(joint_part).transpose());
  const Matrix q_whitened =
      Matrix::Identity(e.size(), e.size()) -
      0.5 * (joint_whitened + joint_whitened.transpose());
  const auto e_whitened = z_llt.matrixL().solve(e).eval();
  // Every redundancy beyond the floor (the usual case: every loop closure
  // closes a cycle with the odometry) iff Q - floor I is positive definite;
  // then nothing is left out and a Cholesky factor of Q gives the same
  // chi2 at a fraction of the eigensolver's cost (group tests of 48 x 48:
  // the eigensolver was 10% of smallGrid3D + 100 random's time).
  Matrix q_floored = q_whitened;
  q_floored.diagonal().array() -= kMinRedundancy;
  if (Eigen::LLT<Matrix>(q_floored).info() == Eigen::Success) {
    const Eigen::LLT<Matrix> q_llt(q_whitened);
    if (q_llt.info() == Eigen::Success) {
      const double chi2 = q_llt.matrixL().solve(e_whitened).squaredNorm();
      return std::isfinite(chi2) ? chi2
                                 : std::numeric_limits<double>::infinity();
    }
  }
  const Eigen::SelfAdjointEigenSolver<Matrix> eigen(q_whitened);
  if (eigen.info() != Eigen::Success) {
    return std::numeric_limits<double>::infinity();
  }
  const auto projected =
      (eigen.eigenvectors().transpose() * e_whitened).eval();
  double chi2 = 0.0;
  for (int i = 0; i < projected.size(); ++i) {
    const double redundancy = eigen.eigenvalues()(i);
    if (redundancy > kMinRedundancy) {
      chi2 += projected(i) * projected(i) / redundancy;
    }
  }
  return std::isfinite(chi2) ? chi2 : std::numeric_limits<double>::infinity();
}

// The same test for a measurement that is already part of the estimate
// (Baarda's data snooping): its residual e at the joint estimate `joint`
// with the joint posterior covariance `joint_covariance` of that relative
// pose has covariance Q = Sigma_z' - Sigma_joint', and e^T Q^-1 e is its
// innovation chi2 against the other measurements (leave one out), without
// re-solving.
template <typename Group, typename Matrix>
double LeaveOneOutChiSquare(const Group& z, const Matrix& z_covariance,
                            const Group& joint,
                            const Matrix& joint_covariance) {
  const MeasurementError<Group, Matrix> m(z, z_covariance, joint);
  return RedundancyChiSquare(
      m.z_part, Matrix(m.j * joint_covariance * m.j.transpose()), m.e);
}

// Data snooping of n measurements left out together: `errors` at the joint
// estimate and `joint_covariance`, the (n d) x (n d) joint posterior
// covariance of their relative poses (cross-covariances included). Siblings
// that hold each other in place (wrong loop closures sharing one error, each
// passing leave-one-out while the others stay) are tested against the rest
// of the graph alone: their chi2 together, ~ chi2(n d) if consistent.
template <typename Group, typename Matrix>
double GroupLeaveOneOutChiSquare(
    const std::vector<MeasurementError<Group, Matrix>>& errors,
    const Eigen::MatrixXd& joint_covariance) {
  constexpr int kDim = Matrix::RowsAtCompileTime;
  const int n = static_cast<int>(errors.size());
  Eigen::MatrixXd z_part = Eigen::MatrixXd::Zero(n * kDim, n * kDim);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(n * kDim, n * kDim);
  Eigen::VectorXd e(n * kDim);
  for (int i = 0; i < n; ++i) {
    z_part.block<kDim, kDim>(i * kDim, i * kDim) = errors[i].z_part;
    j.block<kDim, kDim>(i * kDim, i * kDim) = errors[i].j;
    e.segment<kDim>(i * kDim) = errors[i].e;
  }
  return RedundancyChiSquare(
      z_part, Eigen::MatrixXd(j * joint_covariance * j.transpose()), e);
}

// How loose the prediction is for the test: the largest eigenvalue of
// Omega Sigma_P (Sigma_P relative to the measurement's own covariance). At
// spread <= k a loop closure that passes the test at chi2 <= q is within
// about sqrt(q (1 + k)) of its own standard deviations from the prediction,
// so a wrong one that passes costs little; at a large spread the test
// cannot tell a wrong loop closure that drift hides. +inf if not finite.
template <typename Matrix>
double PredictionSpread(const Matrix& z_covariance,
                        const Matrix& prediction_covariance) {
  const Eigen::GeneralizedSelfAdjointEigenSolver<Matrix> solver(
      prediction_covariance, z_covariance, Eigen::EigenvaluesOnly);
  if (solver.info() != Eigen::Success) {
    return std::numeric_limits<double>::infinity();
  }
  const double spread = solver.eigenvalues().maxCoeff();
  return std::isfinite(spread) ? spread
                               : std::numeric_limits<double>::infinity();
}

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_INNOVATION_H_
