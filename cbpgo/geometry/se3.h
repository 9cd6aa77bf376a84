// SE(3): rigid motions T = (R, t), templated on the scalar (ceres::Jet
// passes through), with the exact exponential and logarithm maps, the
// adjoint, and the left and right Jacobians.
//
// Conventions (the library's, see cbpgo/types.h):
//  - Tangent vectors are xi = [rho; phi]: translation part first, rotation
//    second. Exp(xi) = (Exp_SO3(phi), J_l(phi) rho), where J_l is the SO(3)
//    left Jacobian (often called V). Log is its inverse with |phi| <= pi.
//  - Perturbations act on the right: T [+] xi = T * Exp(xi).
//  - Adjoint: T Exp(x) T^-1 = Exp(Ad(T) x), Ad(T) = [R, Hat(t) R; 0, R].
//  - Jacobians (6x6, [rho; phi] order):
//      Exp(x + dx) ~= Exp(x) Exp(J_r(x) dx)       (right Jacobian)
//      Exp(x + dx) ~= Exp(J_l(x) dx) Exp(x)       (left Jacobian)
//      J_l(x) = J_r(-x) = Ad(Exp(x)) J_r(x);
//    and the inverses give the derivative of Log:
//      Log(Exp(x) Exp(dx)) ~= x + J_r(x)^-1 dx,
//      Log(Exp(dx) Exp(x)) ~= x + J_l(x)^-1 dx.
//
// Storage: a unit quaternion (Eigen, coefficients stored x, y, z, w) and a
// translation vector. The constructor normalizes the quaternion, so rotation()
// is always unit (up to rounding) and products do not drift off the group.

#ifndef CBPGO_GEOMETRY_SE3_H_
#define CBPGO_GEOMETRY_SE3_H_

#include <cmath>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "cbpgo/geometry/so3.h"

namespace cbpgo {

template <typename T>
using Vector6 = Eigen::Matrix<T, 6, 1>;
template <typename T>
using Matrix6 = Eigen::Matrix<T, 6, 6>;

template <typename T>
class SE3 {
 public:
  // The identity.
  SE3() : q_(Eigen::Quaternion<T>::Identity()), t_(Vector3<T>::Zero()) {}
  // The motion x -> R(q) x + t; q is normalized here (it must be non-zero).
  SE3(const Eigen::Quaternion<T>& q, const Vector3<T>& t)
      : q_(q.normalized()), t_(t) {}

  // Exp(xi), xi = [rho; phi].
  static SE3 Exp(const Vector6<T>& xi) {
    const Vector3<T> rho = xi.template head<3>();
    const Vector3<T> phi = xi.template tail<3>();
    return SE3(SO3Exp(phi), SO3LeftJacobian(phi) * rho, Unit());
  }

  // Log(T) = [J_l(phi)^-1 t; phi], phi = Log_SO3(R) with |phi| in [0, pi].
  // J_l^-1 t = t - 1/2 phi x t + C phi x (phi x t) by cross products, not a
  // 3x3 matrix: this runs in every cost function, on Jets.
  Vector6<T> Log() const {
    const Vector3<T> phi = SO3Log(q_);
    const T c =
        geometry_internal::LeftJacobianInverseCoefficient(phi.squaredNorm());
    const Vector3<T> phi_t = phi.cross(t_);
    Vector6<T> xi;
    xi.template head<3>() = t_ - T(0.5) * phi_t + c * phi.cross(phi_t);
    xi.template tail<3>() = phi;
    return xi;
  }

  // Inverse, products and casts of unit quaternions are unit: no
  // renormalization (on Jets it would cost a square root and four divisions
  // in every product of a cost function, for a radial derivative that the
  // manifold's PlusJacobian projects out anyway).
  SE3 Inverse() const {
    const Eigen::Quaternion<T> q_inverse = q_.conjugate();
    return SE3(q_inverse, -(q_inverse * t_), Unit());
  }

  // Composition: (this * other)(x) = this(other(x)).
  SE3 operator*(const SE3& other) const {
    return SE3(q_ * other.q_, t_ + q_ * other.t_, Unit());
  }

  // The action on a point: R p + t.
  Vector3<T> operator*(const Vector3<T>& p) const { return q_ * p + t_; }

  // Ad(T) = [R, Hat(t) R; 0, R], so that T Exp(x) T^-1 = Exp(Ad(T) x).
  Matrix6<T> Adjoint() const {
    const Matrix3<T> r = q_.toRotationMatrix();
    Matrix6<T> ad = Matrix6<T>::Zero();
    ad.template block<3, 3>(0, 0) = r;
    ad.template block<3, 3>(0, 3) = Hat(t_) * r;
    ad.template block<3, 3>(3, 3) = r;
    return ad;
  }

  const Eigen::Quaternion<T>& rotation() const { return q_; }
  Matrix3<T> rotation_matrix() const { return q_.toRotationMatrix(); }
  const Vector3<T>& translation() const { return t_; }

  template <typename U>
  SE3<U> cast() const {
    return SE3<U>(q_.template cast<U>(), t_.template cast<U>(),
                  typename SE3<U>::Unit());
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  template <typename>
  friend class SE3;
  // Marks a q that is already unit (up to rounding).
  struct Unit {};
  SE3(const Eigen::Quaternion<T>& q, const Vector3<T>& t, Unit)
      : q_(q), t_(t) {}

  Eigen::Quaternion<T> q_;
  Vector3<T> t_;
};

namespace geometry_internal {

// Below this theta^2 the Q-matrix coefficients use their Taylor series: the
// closed forms cancel like eps / theta^4 (1e-12 relative at theta^2 = 1e-2),
// the series (to theta^4) are truncated at ~theta^6 / 1e6 ~ 1e-12.
constexpr double kSmallAngleSquaredQ = 1e-2;

// The upper-right block of the SE(3) left Jacobian (Barfoot & Furgale 2014,
// Eq. (102)), for xi = [rho; phi], t = |phi|, P = Hat(phi), Rh = Hat(rho):
//   Q = 1/2 Rh + c1 (P Rh + Rh P + P Rh P)
//       + c2 (P P Rh + Rh P P - 3 P Rh P) + c3 (P Rh P P + P P Rh P),
//   c1 = (t - sin t) / t^3,
//   c2 = (t^2 + 2 cos t - 2) / (2 t^4),
//   c3 = (2 t - 3 sin t + t cos t) / (2 t^5).
template <typename T>
Matrix3<T> SE3QMatrix(const Vector3<T>& rho, const Vector3<T>& phi) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  const T theta_sq = phi.squaredNorm();
  T c1, c2, c3;
  if (theta_sq < T(kSmallAngleSquaredQ)) {
    const T theta_4 = theta_sq * theta_sq;
    c1 = T(1.0 / 6.0) - theta_sq / T(120.0) + theta_4 / T(5040.0);
    c2 = T(1.0 / 24.0) - theta_sq / T(720.0) + theta_4 / T(40320.0);
    c3 = T(1.0 / 120.0) - theta_sq / T(2520.0) + theta_4 / T(120960.0);
  } else {
    const T theta = sqrt(theta_sq);
    const T s = sin(theta);
    const T c = cos(theta);
    const T theta_4 = theta_sq * theta_sq;
    c1 = (theta - s) / (theta_sq * theta);
    c2 = (theta_sq + T(2.0) * c - T(2.0)) / (T(2.0) * theta_4);
    c3 = (T(2.0) * theta - T(3.0) * s + theta * c) / (T(2.0) * theta_4 * theta);
  }
  const Matrix3<T> p = Hat(phi);
  const Matrix3<T> r = Hat(rho);
  const Matrix3<T> pr = p * r;
  const Matrix3<T> rp = r * p;
  const Matrix3<T> prp = pr * p;
  return T(0.5) * r + c1 * (pr + rp + prp) +
         c2 * (p * pr + rp * p - T(3.0) * prp) + c3 * (prp * p + p * prp);
}

}  // namespace geometry_internal

// J_l(xi) = [J_l(phi), Q(rho, phi); 0, J_l(phi)].
template <typename T>
Matrix6<T> SE3LeftJacobian(const Vector6<T>& xi) {
  const Vector3<T> rho = xi.template head<3>();
  const Vector3<T> phi = xi.template tail<3>();
  const Matrix3<T> jl = SO3LeftJacobian(phi);
  Matrix6<T> j = Matrix6<T>::Zero();
  j.template block<3, 3>(0, 0) = jl;
  j.template block<3, 3>(0, 3) = geometry_internal::SE3QMatrix(rho, phi);
  j.template block<3, 3>(3, 3) = jl;
  return j;
}

// J_l(xi)^-1 = [J_l^-1, -J_l^-1 Q J_l^-1; 0, J_l^-1] (J_l = J_l(phi)).
template <typename T>
Matrix6<T> SE3LeftJacobianInverse(const Vector6<T>& xi) {
  const Vector3<T> rho = xi.template head<3>();
  const Vector3<T> phi = xi.template tail<3>();
  const Matrix3<T> jl_inverse = SO3LeftJacobianInverse(phi);
  Matrix6<T> j = Matrix6<T>::Zero();
  j.template block<3, 3>(0, 0) = jl_inverse;
  j.template block<3, 3>(0, 3) =
      -jl_inverse * geometry_internal::SE3QMatrix(rho, phi) * jl_inverse;
  j.template block<3, 3>(3, 3) = jl_inverse;
  return j;
}

// J_r(xi) = J_l(-xi).
template <typename T>
Matrix6<T> SE3RightJacobian(const Vector6<T>& xi) {
  return SE3LeftJacobian<T>(-xi);
}

// J_r(xi)^-1 = J_l(-xi)^-1.
template <typename T>
Matrix6<T> SE3RightJacobianInverse(const Vector6<T>& xi) {
  return SE3LeftJacobianInverse<T>(-xi);
}

}  // namespace cbpgo

#endif  // CBPGO_GEOMETRY_SE3_H_
