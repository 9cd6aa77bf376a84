// Ceres cost functions of pose graph optimization, as templated functors for
// ceres::AutoDiffCostFunction. Parameters use the ambient layouts of
// SE3Manifold ([qx, qy, qz, qw, tx, ty, tz]) and SE2Manifold ([x, y, theta]);
// residuals are tangent vectors, translation first (cbpgo/geometry/se3.h).
//
// Weighting: every weighted residual is S r with S^T S = Omega
// (SqrtInformation), so that Ceres' cost 1/2 sum |S r|^2 is exactly half of
// the objective f = sum r^T Omega r of cbpgo/objective.h.
//
// Each is a class template on the group (SE3<double> / SE2<double>) with 3D
// and 2D aliases:
//  - PoseGraph3dErrorTerm / 2d: vertex-based edge, params (T_a, T_b):
//        S Log(Z^-1 T_a^-1 T_b)                               (Eq. (2))
//  - RelativePose3dErrorTerm / 2d: cycle-based edge, param T_k:
//        S Log(Z_k^-1 T_k)                                    (Eq. (4))
//  - PosePrior3dErrorTerm / 2d: vertex-based unary prior, param T_i:
//        S Log(Z^-1 T_i)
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

// What the 2D and 3D terms differ in: the group (SE2<T> / SE3<T>), its
// manifold and the pose type of cbpgo/types.h.
template <typename Group>
struct PoseGraphTraits;

template <>
struct PoseGraphTraits<SE3<double>> {
  using Manifold = SE3Manifold;
  using Pose = Pose3d;
  static SE3<double> FromPose(const Pose3d& pose) { return ToSE3(pose); }
};

template <>
struct PoseGraphTraits<SE2<double>> {
  using Manifold = SE2Manifold;
  using Pose = Pose2d;
  static SE2<double> FromPose(const Pose2d& pose) { return ToSE2(pose); }
};

template <typename Group>
using SqrtInformationMatrix =
    Eigen::Matrix<double, PoseGraphTraits<Group>::Manifold::kTangentSize,
                  PoseGraphTraits<Group>::Manifold::kTangentSize>;

// ---------------------------------------------------------------------------
// Vertex-based edge term: S Log(Z^-1 T_a^-1 T_b), params (T_a, T_b).

template <typename Group>
class PoseGraphErrorTerm {
 public:
  using Traits = PoseGraphTraits<Group>;
  using Manifold = typename Traits::Manifold;
  using Weight = SqrtInformationMatrix<Group>;
  static constexpr int kAmbient = Manifold::kAmbientSize;
  static constexpr int kTangent = Manifold::kTangentSize;

  PoseGraphErrorTerm(const typename Traits::Pose& t_ab,
                     const Weight& sqrt_information)
      : t_ab_inverse_(Traits::FromPose(t_ab).Inverse()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* pose_a, const T* pose_b, T* residuals) const {
    const auto error = t_ab_inverse_.template cast<T>() *
                       Manifold::ToGroup(pose_a).Inverse() *
                       Manifold::ToGroup(pose_b);
    Eigen::Map<Eigen::Matrix<T, kTangent, 1>> r(residuals);
    r = sqrt_information_.template cast<T>() * error.Log();
    return true;
  }

  static ceres::CostFunction* Create(const typename Traits::Pose& t_ab,
                                     const Weight& sqrt_information) {
    return new ceres::AutoDiffCostFunction<PoseGraphErrorTerm, kTangent,
                                           kAmbient, kAmbient>(
        new PoseGraphErrorTerm(t_ab, sqrt_information));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Group t_ab_inverse_;
  const Weight sqrt_information_;
};

using PoseGraph3dErrorTerm = PoseGraphErrorTerm<SE3<double>>;
using PoseGraph2dErrorTerm = PoseGraphErrorTerm<SE2<double>>;

// ---------------------------------------------------------------------------
// Cycle-based edge term: S Log(Z_k^-1 T_k), one param T_k.

template <typename Group>
class RelativePoseErrorTerm {
 public:
  using Manifold = typename PoseGraphTraits<Group>::Manifold;
  using Weight = SqrtInformationMatrix<Group>;
  static constexpr int kAmbient = Manifold::kAmbientSize;
  static constexpr int kTangent = Manifold::kTangentSize;

  RelativePoseErrorTerm(const Group& measurement,
                        const Weight& sqrt_information)
      : measurement_inverse_(measurement.Inverse()),
        sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* relative_pose, T* residuals) const {
    const auto error = measurement_inverse_.template cast<T>() *
                       Manifold::ToGroup(relative_pose);
    Eigen::Map<Eigen::Matrix<T, kTangent, 1>> r(residuals);
    r = sqrt_information_.template cast<T>() * error.Log();
    return true;
  }

  static ceres::CostFunction* Create(const Group& measurement,
                                     const Weight& sqrt_information) {
    return new ceres::AutoDiffCostFunction<RelativePoseErrorTerm, kTangent,
                                           kAmbient>(
        new RelativePoseErrorTerm(measurement, sqrt_information));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Group measurement_inverse_;
  const Weight sqrt_information_;
};

using RelativePose3dErrorTerm = RelativePoseErrorTerm<SE3<double>>;
using RelativePose2dErrorTerm = RelativePoseErrorTerm<SE2<double>>;

// Vertex-based unary prior: S Log(Z^-1 T_i), param T_i — the same function
// of its one parameter as the cycle-based edge term (types.h).
using PosePrior3dErrorTerm = RelativePoseErrorTerm<SE3<double>>;
using PosePrior2dErrorTerm = RelativePoseErrorTerm<SE2<double>>;

// ---------------------------------------------------------------------------
// One (cycle, edge) block: Log(prefix * T_k^direction * suffix), one param
// T_k, unweighted.

template <typename Group>
class CycleEdgeTerm {
 public:
  using Manifold = typename PoseGraphTraits<Group>::Manifold;
  static constexpr int kAmbient = Manifold::kAmbientSize;
  static constexpr int kTangent = Manifold::kTangentSize;

  // direction: +1 if the cycle traverses the edge from id_begin to id_end,
  // -1 otherwise.
  CycleEdgeTerm(const Group& prefix, const Group& suffix, int direction)
      : prefix_(prefix), suffix_(suffix), direction_(direction) {
    CHECK(direction == 1 || direction == -1) << direction;
  }

  template <typename T>
  bool operator()(const T* relative_pose, T* residuals) const {
    const auto t = Manifold::ToGroup(relative_pose);
    const auto cycle = prefix_.template cast<T>() *
                       (direction_ == 1 ? t : t.Inverse()) *
                       suffix_.template cast<T>();
    Eigen::Map<Eigen::Matrix<T, kTangent, 1>> r(residuals);
    r = cycle.Log();
    return true;
  }

  static ceres::CostFunction* Create(const Group& prefix, const Group& suffix,
                                     int direction) {
    return new ceres::AutoDiffCostFunction<CycleEdgeTerm, kTangent, kAmbient>(
        new CycleEdgeTerm(prefix, suffix, direction));
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  const Group prefix_;
  const Group suffix_;
  const int direction_;
};

using CycleEdge3dTerm = CycleEdgeTerm<SE3<double>>;
using CycleEdge2dTerm = CycleEdgeTerm<SE2<double>>;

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
