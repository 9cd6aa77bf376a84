// SE2Manifold: SE(2) as a ceres::Manifold, with right perturbations.
//
// Storage (ambient, 3 doubles): [x, y, theta], theta in (-pi, pi].
// Tangent (3 doubles): [rho_x, rho_y, theta] (cbpgo/geometry/se2.h).
//
// Plus and Minus are LieGroupManifold's (lie_group_manifold.h):
//   Plus(x, delta) = x * Exp(delta)   (theta wrapped to (-pi, pi])
//   Minus(y, x)    = Log(x^-1 * y)
//
// PlusJacobian (3x3 at delta = 0) = [R, 0; 0, 1]; MinusJacobian (at y = x) =
// [R^T, 0; 0, 1], both row-major. The ambient theta is not a smooth
// coordinate across +-pi: finite differences there see the wrap.

#ifndef CBPGO_CERES_ADAPTER_SE2_MANIFOLD_H_
#define CBPGO_CERES_ADAPTER_SE2_MANIFOLD_H_

#include "Eigen/Core"
#include "cbpgo/ceres_adapter/lie_group_manifold.h"
#include "cbpgo/geometry/se2.h"
#include "cbpgo/types.h"

namespace cbpgo {

class SE2Manifold
    : public LieGroupManifold<SE2Manifold, SE2<double>, /*kAmbient=*/3,
                              /*kTangent=*/3> {
 public:
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

  // The group element stored at x[0..2] (any scalar, e.g. a Jet).
  template <typename T>
  static SE2<T> ToGroup(const T* x) {
    return SE2<T>(x[2], Eigen::Matrix<T, 2, 1>(x[0], x[1]));
  }
  // Writes g into x[0..2].
  static void FromGroup(const SE2<double>& g, double* x);

  // Pose2d <-> x[0..2] (Pack does not wrap the yaw; Plus does).
  static void Pack(const Pose2d& pose, double* x);
  static Pose2d Unpack(const double* x);
};

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_SE2_MANIFOLD_H_
