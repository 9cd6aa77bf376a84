// SO(3): the exponential and logarithm maps of unit quaternions and the left
// and right Jacobians of SO(3), templated on the scalar so that ceres::Jet
// passes through (no Ceres include here).
//
// Conventions (shared by se3.h and se2.h):
//  - Hat(w) is the skew-symmetric matrix with Hat(w) v = w x v.
//  - SO3Exp(phi) is the rotation by |phi| about phi / |phi|, returned as a
//    unit quaternion with w >= 0 when |phi| <= pi.
//  - SO3Log(q) is the rotation vector of q with angle in [0, pi]: q and -q
//    give the same result. q need not be normalized (the result depends on
//    the direction of q only).
//  - Right Jacobian:  Exp(phi + d) ~= Exp(phi) Exp(J_r(phi) d).
//    Left Jacobian:   Exp(phi + d) ~= Exp(J_l(phi) d) Exp(phi).
//    J_l(phi) = J_r(-phi) = R(phi) J_r(phi); J_l(phi) is also the matrix V of
//    the SE(3) exponential (se3.h).
//
// Numerics: below a small angle every closed form is replaced by its Taylor
// series in theta^2 = |phi|^2, so that neither the value nor the derivative
// (for Jets) goes through sqrt(0) or 0/0. Comparisons such as
// `theta_sq < T(k)` compare the scalar part of a Jet (ceres/jet.h), so the
// branch does not break automatic differentiation. Near theta = pi the
// logarithm uses atan2 on the quaternion and the inverse Jacobian uses
// cot(theta/2), both of which stay finite there.

#ifndef CBPGO_GEOMETRY_SO3_H_
#define CBPGO_GEOMETRY_SO3_H_

#include <cmath>

#include "Eigen/Core"
#include "Eigen/Geometry"

namespace cbpgo {

template <typename T>
using Vector3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Matrix3 = Eigen::Matrix<T, 3, 3>;

namespace geometry_internal {

// Below this theta^2 the Taylor series (to theta^4) are used. Their truncation
// error is < theta^6 / 5000 ~ 2e-16 relative, while the closed forms lose at
// most ~eps / theta^2 ~ 1e-12 to cancellation just above it.
constexpr double kSmallAngleSquared = 1e-4;

// The coefficients of J_l(phi) = I + A Hat(phi) + B Hat(phi)^2:
//   A = (1 - cos t) / t^2,  B = (t - sin t) / t^3.
template <typename T>
void LeftJacobianCoefficients(const T& theta_sq, T* a, T* b) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (theta_sq < T(kSmallAngleSquared)) {
    *a = T(0.5) - theta_sq / T(24.0) + theta_sq * theta_sq / T(720.0);
    *b = T(1.0 / 6.0) - theta_sq / T(120.0) + theta_sq * theta_sq / T(5040.0);
  } else {
    const T theta = sqrt(theta_sq);
    *a = (T(1.0) - cos(theta)) / theta_sq;
    *b = (theta - sin(theta)) / (theta_sq * theta);
  }
}

// The coefficient C of J_l(phi)^-1 = I - 1/2 Hat(phi) + C Hat(phi)^2:
//   C = 1 / t^2 - (1 + cos t) / (2 t sin t) = 1 / t^2 - cot(t / 2) / (2 t),
// written with cot(t/2), which is finite (0) at t = pi.
template <typename T>
T LeftJacobianInverseCoefficient(const T& theta_sq) {
  using std::sqrt;
  using std::tan;
  if (theta_sq < T(kSmallAngleSquared)) {
    return T(1.0 / 12.0) + theta_sq / T(720.0) +
           theta_sq * theta_sq / T(30240.0);
  }
  const T theta = sqrt(theta_sq);
  const T half = theta / T(2.0);
  return T(1.0) / theta_sq - T(1.0) / (T(2.0) * theta * tan(half));
}

}  // namespace geometry_internal

// The skew-symmetric (cross-product) matrix of w.
template <typename T>
Matrix3<T> Hat(const Vector3<T>& w) {
  Matrix3<T> m;
  m << T(0.0), -w(2), w(1),  //
      w(2), T(0.0), -w(0),   //
      -w(1), w(0), T(0.0);
  return m;
}

// The inverse of Hat: the vector of a skew-symmetric matrix.
template <typename T>
Vector3<T> Vee(const Matrix3<T>& m) {
  return Vector3<T>(m(2, 1), m(0, 2), m(1, 0));
}

// Exp: so(3) -> SO(3) as a unit quaternion
//   q = [sin(t/2) phi / t, cos(t/2)],  t = |phi|.
template <typename T>
Eigen::Quaternion<T> SO3Exp(const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = phi.squaredNorm();
  T w;
  T k;  // sin(t/2) / t
  if (theta_sq < T(geometry_internal::kSmallAngleSquared)) {
    w = T(1.0) - theta_sq / T(8.0) + theta_sq * theta_sq / T(384.0);
    k = T(0.5) - theta_sq / T(48.0) + theta_sq * theta_sq / T(3840.0);
  } else {
    const T theta = sqrt(theta_sq);
    w = cos(theta / T(2.0));
    k = sin(theta / T(2.0)) / theta;
  }
  return Eigen::Quaternion<T>(w, k * phi(0), k * phi(1), k * phi(2));
}

// Log: SO(3) -> so(3), the rotation vector with angle in [0, pi]:
//   phi = 2 atan2(|v|, w) v / |v|  for q = [v, w] with w >= 0 (q is negated
// first if w < 0). Invariant under positive scaling of q.
template <typename T>
Vector3<T> SO3Log(const Eigen::Quaternion<T>& q) {
  using std::atan2;
  using std::sqrt;
  Vector3<T> v = q.vec();
  T w = q.w();
  if (w < T(0.0)) {  // q and -q are the same rotation; take angle <= pi.
    v = -v;
    w = -w;
  }
  const T n_sq = v.squaredNorm();
  const T norm_sq = n_sq + w * w;
  T k;  // theta / |v|
  // atan2(n, w) / n has no cancellation, so the series is needed only to
  // avoid 0/0 (and sqrt'(0) for Jets): x = |v| / w < 1e-4.
  if (n_sq < T(1e-8) * norm_sq) {
    // theta / |v| = 2 atan(x) / (x w), atan(x) / x = 1 - x^2/3 + x^4/5.
    const T x_sq = n_sq / (w * w);
    k = T(2.0) / w * (T(1.0) - x_sq / T(3.0) + x_sq * x_sq / T(5.0));
  } else {
    const T n = sqrt(n_sq);
    k = T(2.0) * atan2(n, w) / n;
  }
  return k * v;
}

// J_l(phi) = I + (1 - cos t)/t^2 Hat(phi) + (t - sin t)/t^3 Hat(phi)^2.
template <typename T>
Matrix3<T> SO3LeftJacobian(const Vector3<T>& phi) {
  T a, b;
  geometry_internal::LeftJacobianCoefficients(phi.squaredNorm(), &a, &b);
  const Matrix3<T> hat = Hat(phi);
  return Matrix3<T>::Identity() + a * hat + b * hat * hat;
}

// J_l(phi)^-1 = I - 1/2 Hat(phi) + (1/t^2 - cot(t/2)/(2t)) Hat(phi)^2;
// singular at t = 2 pi (never reached by Log, whose angle is <= pi).
template <typename T>
Matrix3<T> SO3LeftJacobianInverse(const Vector3<T>& phi) {
  const T c =
      geometry_internal::LeftJacobianInverseCoefficient(phi.squaredNorm());
  const Matrix3<T> hat = Hat(phi);
  return Matrix3<T>::Identity() - T(0.5) * hat + c * hat * hat;
}

// J_r(phi) = J_l(-phi).
template <typename T>
Matrix3<T> SO3RightJacobian(const Vector3<T>& phi) {
  return SO3LeftJacobian<T>(-phi);
}

// J_r(phi)^-1 = J_l(-phi)^-1.
template <typename T>
Matrix3<T> SO3RightJacobianInverse(const Vector3<T>& phi) {
  return SO3LeftJacobianInverse<T>(-phi);
}

}  // namespace cbpgo

#endif  // CBPGO_GEOMETRY_SO3_H_
