// LieGroupManifold: the part of SE3Manifold and SE2Manifold that is the same
// for every Lie group stored in a flat array of doubles — right perturbation
// and its inverse:
//
//   Plus(x, delta) = x * Exp(delta),   Minus(y, x) = Log(x^-1 * y).
//
// Derived (CRTP) provides the storage, `template <typename T> static
// Group<T> ToGroup(const T* x)` and `static void FromGroup(const Group&,
// double* x)`, and the analytic PlusJacobian / MinusJacobian.

#ifndef CBPGO_CERES_ADAPTER_LIE_GROUP_MANIFOLD_H_
#define CBPGO_CERES_ADAPTER_LIE_GROUP_MANIFOLD_H_

#include "Eigen/Core"
#include "ceres/manifold.h"

namespace cbpgo {

template <typename Derived, typename Group, int kAmbient, int kTangent>
class LieGroupManifold : public ceres::Manifold {
 public:
  static constexpr int kAmbientSize = kAmbient;
  static constexpr int kTangentSize = kTangent;

  int AmbientSize() const final { return kAmbientSize; }
  int TangentSize() const final { return kTangentSize; }

  bool Plus(const double* x, const double* delta,
            double* x_plus_delta) const final {
    const Eigen::Map<const Eigen::Matrix<double, kTangent, 1>> d(delta);
    Derived::FromGroup(Derived::ToGroup(x) * Group::Exp(d), x_plus_delta);
    return true;
  }

  bool Minus(const double* y, const double* x, double* y_minus_x) const final {
    Eigen::Map<Eigen::Matrix<double, kTangent, 1>> result(y_minus_x);
    result = (Derived::ToGroup(x).Inverse() * Derived::ToGroup(y)).Log();
    return true;
  }
};

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_LIE_GROUP_MANIFOLD_H_
