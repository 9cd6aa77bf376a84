// SE3Manifold: SE(3) as a ceres::Manifold, with right perturbations.
//
// Storage (ambient, 7 doubles): [qx, qy, qz, qw, tx, ty, tz] — a unit
// quaternion in Eigen's coeffs() order, then the translation.
// Tangent (6 doubles): [rho; phi], translation first (cbpgo/geometry/se3.h).
//
// Plus and Minus are LieGroupManifold's (lie_group_manifold.h):
//   Plus(x, delta)  = x * Exp(delta)       (quaternion renormalized)
//   Minus(y, x)     = Log(x^-1 * y)        (rotation angle in [0, pi])
//
// Minus(Plus(x, d), x) = d for |phi(d)| < pi. Plus(x, Minus(y, x)) is y as a
// rigid motion; as a 7-vector it is y or (-q_y, t_y): it equals y exactly when
// the quaternion of x^-1 y has w >= 0 (the Log takes the short way round).
//
// PlusJacobian (7x6, at delta = 0) and MinusJacobian (6x7, at y = x) are
// analytic and row-major, as Ceres expects:
//   d q / d phi = 1/2 [w I + Hat(v); -v^T],  d t / d rho = R,
//   d phi / d q = 2 [w I - Hat(v), -v],      d rho / d t = R^T,
// for q = (v, w); the other blocks are zero. Minus is invariant under scaling
// of q_y, so MinusJacobian is also the exact derivative off the unit sphere.

#ifndef CBPGO_CERES_ADAPTER_SE3_MANIFOLD_H_
#define CBPGO_CERES_ADAPTER_SE3_MANIFOLD_H_

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "cbpgo/ceres_adapter/lie_group_manifold.h"
#include "cbpgo/geometry/se3.h"
#include "cbpgo/types.h"

namespace cbpgo {

class SE3Manifold
    : public LieGroupManifold<SE3Manifold, SE3<double>, /*kAmbient=*/7,
                              /*kTangent=*/6> {
 public:
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;

  // The group element stored at x[0..6] (any scalar, e.g. a Jet inside an
  // AutoDiffCostFunction). The quaternion is normalized.
  template <typename T>
  static SE3<T> ToGroup(const T* x) {
    const Eigen::Quaternion<T> q(x[3], x[0], x[1], x[2]);
    return SE3<T>(q, Eigen::Matrix<T, 3, 1>(x[4], x[5], x[6]));
  }
  // Writes g into x[0..6].
  static void FromGroup(const SE3<double>& g, double* x);

  // Pose3d <-> x[0..6].
  static void Pack(const Pose3d& pose, double* x);
  static Pose3d Unpack(const double* x);
};

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_SE3_MANIFOLD_H_
