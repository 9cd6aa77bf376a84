// Ceres cost functions of pose graph optimization, as templated functors for
// ceres::AutoDiffCostFunction. Parameters use the ambient layouts of
// SE3Manifold ([qx, qy, qz, qw, tx, ty, tz]) and SE2Manifold ([x, y, theta]);
// residuals are tangent vectors, translation first (cbpgo/geometry/se3.h).
//
// Weighting: every weighted residual is S r with S^T S = Omega
// (SqrtInformation), so that Ceres' cost 1/2 sum |S r|^2 is exactly half of
// the objective f = sum r^T Omega r of cbpgo/objective.h.
//
//  - PoseGraph3dErrorTerm / 2d: vertex-based edge, params (T_a, T_b):
//        S Log(Z^-1 T_a^-1 T_b)                               (Eq. (2))
//  - RelativePose3dErrorTerm / 2d: cycle-based edge, param T_k:
//        S Log(Z_k^-1 T_k)                                    (Eq. (4))
//  - CycleEdge3dTerm / 2d: one (cycle, edge) block of the CB constraint, param
//    T_k, with the rest of the cycle held constant:
//        Log(prefix * T_k^direction * suffix),  direction = +1 or -1.
//    At the current T_k its tangent Jacobian is the block B_{i,k} of
//    Appendix A-B premultiplied by J_l(beta)^-1: direction +1:
//    J_l^-1(beta) Ad(prefix T_k); direction -1: -J_l^-1(beta) Ad(prefix).

#ifndef CBPGO_CERES_ADAPTER_POSE_GRAPH_COST_FUNCTIONS_H_
#define CBPGO_CERES_ADAPTER_POSE_GRAPH_COST_FUNCTIONS_H_

#include <cmath>

#include "Eigen/Cholesky"
#include "Eigen/Core"
#include "cbpgo/ceres_adapter/se2_manifold.h"
#include "cbpgo/ceres_adapter/se3_manifold.h"
#include "cbpgo/geometry/conversions.h"
#include "cbpgo/geometry/se2.h"
#include "cbpgo/geometry/se3.h"
#include "cbpgo/types.h"
#include "ceres/autodiff_cost_function.h"
#include "ceres/cost_function.h"
#include "ceres/manifold.h"
#include "glog/logging.h"

namespace cbpgo {

// S = L^T for the Cholesky factor Omega_s = L L^T of the symmetric part
// Omega_s = (Omega + Omega^T) / 2, so that S^T S = Omega_s and
// |S r|^2 = r^T Omega r for every r (up to rounding). The stock Ceres
// pose-graph examples weight by L itself: |L r|^2 = r^T L^T L r, which equals
// r^T Omega r only when L^T L = L L^T, e.g. for diagonal Omega (Ceres issues
// #449, #924, #1135). Returns false if Omega is not finite, not symmetric (to
// 1e-9 relative) or not positive definite.
template <int N>
bool SqrtInformation(const Eigen::Matrix<double, N, N>& information,
                     Eigen::Matrix<double, N, N>* sqrt_information) {
  CHECK(sqrt_information != nullptr);
  if (!information.allFinite()) return false;
  const double scale = information.cwiseAbs().maxCoeff();
  if ((information - information.transpose()).cwiseAbs().maxCoeff() >
      1e-9 * scale) {
    return false;
  }
  const Eigen::Matrix<double, N, N> symmetric =
      0.5 * (information + information.transpose());
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(symmetric);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, N, N> l = llt.matrixL();
  if (!(l.diagonal().array() > 0.0).all()) return false;
  *sqrt_information = l.transpose();
  return true;
}

// ---------------------------------------------------------------------------
// Vertex-based edge terms.

class PoseGraph3dErrorTerm {
 public:
  PoseGraph3dErrorTerm(const Pose3d& t_ab,
                       const Eigen::Matrix<double, 6, 6>& sqrt_information)
      : t_ab_inverse_(ToSE3(t_ab).Inverse()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, T* residuals) const {
    const SE3<T> error = t_ab_inverse_.cast<T>() *
                         SE3Manifold::ToGroup(pose_a).Inverse() *
                         SE3Manifold::ToGroup(pose_b);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residuals);
    r = sqrt_information_.cast<T>() * error.Log();
    return true;
  }

  static ceres::CostFunction* Create(
      const Pose3d& t_ab, const Eigen::Matrix<double, 6, 6>& sqrt_information) {
    return new ceres::AutoDiffCostFunction<PoseGraph3dErrorTerm, 6, 7, 7>(
        new PoseGraph3dErrorTerm(t_ab, sqrt_information));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const SE3<double> t_ab_inverse_;
  const Eigen::Matrix<double, 6, 6> sqrt_information_;
};

class PoseGraph2dErrorTerm {
 public:
  PoseGraph2dErrorTerm(const Pose2d& t_ab,
                       const Eigen::Matrix3d& sqrt_information)
      : t_ab_inverse_(ToSE2(t_ab).Inverse()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, T* residuals) const {
    const SE2<T> error = t_ab_inverse_.cast<T>() *
                         SE2Manifold::ToGroup(pose_a).Inverse() *
                         SE2Manifold::ToGroup(pose_b);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residuals);
    r = sqrt_information_.cast<T>() * error.Log();
    return true;
  }

  static ceres::CostFunction* Create(const Pose2d& t_ab,
                                     const Eigen::Matrix3d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<PoseGraph2dErrorTerm, 3, 3, 3>(
        new PoseGraph2dErrorTerm(t_ab, sqrt_information));
  }

 private:
  const SE2<double> t_ab_inverse_;
  const Eigen::Matrix3d sqrt_information_;
};

// ---------------------------------------------------------------------------
// Cycle-based edge terms: one parameter, the relative pose T_k.

class RelativePose3dErrorTerm {
 public:
  RelativePose3dErrorTerm(const SE3<double>& measurement,
                          const Eigen::Matrix<double, 6, 6>& sqrt_information)
      : measurement_inverse_(measurement.Inverse()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* relative_pose, T* residuals) const {
    const SE3<T> error =
        measurement_inverse_.cast<T>() * SE3Manifold::ToGroup(relative_pose);
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residuals);
    r = sqrt_information_.cast<T>() * error.Log();
    return true;
  }

  static ceres::CostFunction* Create(
      const SE3<double>& measurement,
      const Eigen::Matrix<double, 6, 6>& sqrt_information) {
    return new ceres::AutoDiffCostFunction<RelativePose3dErrorTerm, 6, 7>(
        new RelativePose3dErrorTerm(measurement, sqrt_information));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const SE3<double> measurement_inverse_;
  const Eigen::Matrix<double, 6, 6> sqrt_information_;
};

class RelativePose2dErrorTerm {
 public:
  RelativePose2dErrorTerm(const SE2<double>& measurement,
                          const Eigen::Matrix3d& sqrt_information)
      : measurement_inverse_(measurement.Inverse()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* relative_pose, T* residuals) const {
    const SE2<T> error =
        measurement_inverse_.cast<T>() * SE2Manifold::ToGroup(relative_pose);
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residuals);
    r = sqrt_information_.cast<T>() * error.Log();
    return true;
  }

  static ceres::CostFunction* Create(const SE2<double>& measurement,
                                     const Eigen::Matrix3d& sqrt_information) {
    return new ceres::AutoDiffCostFunction<RelativePose2dErrorTerm, 3, 3>(
        new RelativePose2dErrorTerm(measurement, sqrt_information));
  }

 private:
  const SE2<double> measurement_inverse_;
  const Eigen::Matrix3d sqrt_information_;
};

class CycleEdge3dTerm {
 public:
  // direction: +1 if the cycle traverses the edge from id_begin to id_end,
  // -1 otherwise.
  CycleEdge3dTerm(const SE3<double>& prefix, const SE3<double>& suffix,
                  int direction)
      : prefix_(prefix), suffix_(suffix), direction_(direction) {
    CHECK(direction == 1 || direction == -1) << direction;
  }

  template <typename T>
  bool operator()(const T* relative_pose, T* residuals) const {
    const SE3<T> t = SE3Manifold::ToGroup(relative_pose);
    const SE3<T> cycle = prefix_.cast<T>() *
                         (direction_ == 1 ? t : t.Inverse()) *
                         suffix_.cast<T>();
    Eigen::Map<Eigen::Matrix<T, 6, 1>> r(residuals);
    r = cycle.Log();
    return true;
  }

  static ceres::CostFunction* Create(const SE3<double>& prefix,
                                     const SE3<double>& suffix, int direction) {
    return new ceres::AutoDiffCostFunction<CycleEdge3dTerm, 6, 7>(
        new CycleEdge3dTerm(prefix, suffix, direction));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const SE3<double> prefix_;
  const SE3<double> suffix_;
  const int direction_;
};

class CycleEdge2dTerm {
 public:
  CycleEdge2dTerm(const SE2<double>& prefix, const SE2<double>& suffix,
                  int direction)
      : prefix_(prefix), suffix_(suffix), direction_(direction) {
    CHECK(direction == 1 || direction == -1) << direction;
  }

  template <typename T>
  bool operator()(const T* relative_pose, T* residuals) const {
    const SE2<T> t = SE2Manifold::ToGroup(relative_pose);
    const SE2<T> cycle = prefix_.cast<T>() *
                         (direction_ == 1 ? t : t.Inverse()) *
                         suffix_.cast<T>();
    Eigen::Map<Eigen::Matrix<T, 3, 1>> r(residuals);
    r = cycle.Log();
    return true;
  }

  static ceres::CostFunction* Create(const SE2<double>& prefix,
                                     const SE2<double>& suffix, int direction) {
    return new ceres::AutoDiffCostFunction<CycleEdge2dTerm, 3, 3>(
        new CycleEdge2dTerm(prefix, suffix, direction));
  }

 private:
  const SE2<double> prefix_;
  const SE2<double> suffix_;
  const int direction_;
};

// For a cost function with ONE parameter block, living on `manifold`:
// evaluates the residuals at x and the tangent Jacobian
//   J = (d residuals / d x) * PlusJacobian(x)   (num_residuals x tangent),
// i.e. the derivative with respect to delta of residuals(x [+] delta) at 0.
// Returns false if the cost function fails to evaluate.
bool TangentJacobian(const ceres::CostFunction& cost_function,
                     const ceres::Manifold& manifold, const double* x,
                     double* residuals, Eigen::MatrixXd* jacobian);

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_POSE_GRAPH_COST_FUNCTIONS_H_
