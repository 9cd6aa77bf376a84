// SE(2): planar rigid motions T = (theta, t), templated on the scalar
// (ceres::Jet passes through), with the exact exponential and logarithm, the
// adjoint, and the left and right Jacobians.
//
// Conventions (as se3.h):
//  - Tangent vectors are xi = [rho_x, rho_y, theta]: translation first.
//    Exp(xi) = (theta, V(theta) rho) with
//      V(theta) = [s, -c; c, s],  s = sin(theta)/theta,
//      c = (1 - cos(theta))/theta,
//    and Log is its inverse with theta in (-pi, pi]:
//      V(theta)^-1 = [a, b; -b, a],  a = (theta/2) cot(theta/2), b = theta/2.
//  - Perturbations act on the right: T [+] xi = T * Exp(xi).
//  - Adjoint: T Exp(x) T^-1 = Exp(Ad(T) x), Ad(T) = [R, (t_y, -t_x)^T; 0, 1].
//  - Exp(x + dx) ~= Exp(x) Exp(J_r(x) dx),
//    Exp(x + dx) ~= Exp(J_l(x) dx) Exp(x),
//    J_l(x) = J_r(-x) = Ad(Exp(x)) J_r(x).
//
// Storage: the angle, always wrapped to (-pi, pi], its cosine and sine, and
// the translation. Products and inverses compose the cosine and sine instead
// of calling cos/sin again (those calls were a third of a 2D incremental
// replay's samples); only the (theta, t) constructor and Exp evaluate them.

#ifndef CBPGO_GEOMETRY_SE2_H_
#define CBPGO_GEOMETRY_SE2_H_

#include <cmath>

#include "Eigen/Core"

namespace cbpgo {

template <typename T>
using Vector2 = Eigen::Matrix<T, 2, 1>;
template <typename T>
using Matrix2 = Eigen::Matrix<T, 2, 2>;

// theta wrapped to (-pi, pi]. Returns theta itself (derivative 1 for Jets)
// when it is in range; otherwise subtracts a multiple of 2 pi.
template <typename T>
T WrapAngle(const T& theta) {
  using std::ceil;
  constexpr double kPi = 3.14159265358979323846;
  if (theta > T(-kPi) && theta <= T(kPi)) {
    return theta;
  }
  T wrapped = theta - T(2.0 * kPi) * ceil((theta - T(kPi)) / T(2.0 * kPi));
  // Rounding can leave the result at -pi or just above pi.
  if (wrapped <= T(-kPi)) wrapped += T(2.0 * kPi);
  if (wrapped > T(kPi)) wrapped -= T(2.0 * kPi);
  return wrapped;
}

namespace geometry_internal {

// s = sin(t)/t, c = (1 - cos t)/t^2, d = (t - sin t)/t^3, by Taylor series
// below |t| = 1e-2 (truncation < t^6/5000; the closed forms cancel like
// eps/t^2 just above it).
template <typename T>
void SE2Coefficients(const T& theta, T* s, T* c, T* d) {
  using std::cos;
  using std::sin;
  const T theta_sq = theta * theta;
  if (theta_sq < T(1e-4)) {
    const T theta_4 = theta_sq * theta_sq;
    *s = T(1.0) - theta_sq / T(6.0) + theta_4 / T(120.0);
    *c = T(0.5) - theta_sq / T(24.0) + theta_4 / T(720.0);
    *d = T(1.0 / 6.0) - theta_sq / T(120.0) + theta_4 / T(5040.0);
  } else {
    const T sn = sin(theta);
    *s = sn / theta;
    *c = (T(1.0) - cos(theta)) / theta_sq;
    *d = (theta - sn) / (theta_sq * theta);
  }
}

// (t/2) cot(t/2), finite for |t| < 2 pi.
template <typename T>
T HalfAngleCot(const T& theta) {
  using std::tan;
  const T theta_sq = theta * theta;
  if (theta_sq < T(1e-4)) {
    return T(1.0) - theta_sq / T(12.0) - theta_sq * theta_sq / T(720.0);
  }
  const T half = theta / T(2.0);
  return half / tan(half);
}

// J_r(xi) for xi = [rho; theta] (left Jacobian: J_l(xi) = J_r(-xi)).
template <typename T>
Eigen::Matrix<T, 3, 3> SE2RightJacobianImpl(const Eigen::Matrix<T, 3, 1>& xi) {
  T s, c, d;
  SE2Coefficients(xi(2), &s, &c, &d);
  const T theta = xi(2);
  const T tc = theta * c;  // (1 - cos t)/t
  const T td = theta * d;  // (t - sin t)/t^2
  Eigen::Matrix<T, 3, 3> j;
  j << s, tc, xi(0) * td - xi(1) * c,  //
      -tc, s, xi(0) * c + xi(1) * td,  //
      T(0.0), T(0.0), T(1.0);
  return j;
}

// Inverse of a Jacobian of the form [A, w; 0, 1].
template <typename T>
Eigen::Matrix<T, 3, 3> InverseOfUnitBlockTriangular(
    const Eigen::Matrix<T, 3, 3>& j) {
  const T det = j(0, 0) * j(1, 1) - j(0, 1) * j(1, 0);
  Matrix2<T> a_inverse;
  a_inverse << j(1, 1) / det, -j(0, 1) / det, -j(1, 0) / det, j(0, 0) / det;
  Eigen::Matrix<T, 3, 3> inverse = Eigen::Matrix<T, 3, 3>::Identity();
  inverse.template block<2, 2>(0, 0) = a_inverse;
  inverse.template block<2, 1>(0, 2) =
      -a_inverse * j.template block<2, 1>(0, 2);
  return inverse;
}

}  // namespace geometry_internal

template <typename T>
class SE2 {
 public:
  using Tangent = Eigen::Matrix<T, 3, 1>;
  using Jacobian = Eigen::Matrix<T, 3, 3>;

  // The identity.
  SE2()
      : theta_(T(0.0)), cos_(T(1.0)), sin_(T(0.0)), t_(Vector2<T>::Zero()) {}
  // Rotation by theta (wrapped to (-pi, pi]), then translation by t.
  SE2(const T& theta, const Vector2<T>& t) : theta_(WrapAngle(theta)), t_(t) {
    using std::cos;
    using std::sin;
    cos_ = cos(theta_);
    sin_ = sin(theta_);
  }

  // Exp([rho; theta]) = (theta, V(theta) rho).
  static SE2 Exp(const Tangent& xi) {
    T s, c, d;
    geometry_internal::SE2Coefficients(xi(2), &s, &c, &d);
    const T tc = xi(2) * c;
    const Vector2<T> t(s * xi(0) - tc * xi(1), tc * xi(0) + s * xi(1));
    // cos = 1 - theta^2 c and sin = theta s: no second cos/sin call.
    return SE2(WrapAngle(xi(2)), T(1.0) - xi(2) * tc, xi(2) * s, t);
  }

  // Log(T) = [V(theta)^-1 t; theta], theta in (-pi, pi].
  Tangent Log() const {
    const T a = HalfAngleCot();
    const T b = theta_ / T(2.0);
    Tangent xi;
    xi << a * t_(0) + b * t_(1), -b * t_(0) + a * t_(1), theta_;
    return xi;
  }

  // (-theta, -R^T t).
  SE2 Inverse() const {
    return SE2(WrapAngle(-theta_), cos_, -sin_,
               Vector2<T>(-cos_ * t_(0) - sin_ * t_(1),
                          sin_ * t_(0) - cos_ * t_(1)));
  }

  // The angles add, their cosines and sines by the sum formulas.
  SE2 operator*(const SE2& other) const {
    return SE2(WrapAngle(theta_ + other.theta_),
               cos_ * other.cos_ - sin_ * other.sin_,
               sin_ * other.cos_ + cos_ * other.sin_,
               t_ + rotation_matrix() * other.t_);
  }

  // The action on a point: R p + t.
  Vector2<T> operator*(const Vector2<T>& p) const {
    return rotation_matrix() * p + t_;
  }

  // Ad(T) = [R, (t_y, -t_x)^T; 0, 1].
  Jacobian Adjoint() const {
    Jacobian ad = Jacobian::Identity();
    ad.template block<2, 2>(0, 0) = rotation_matrix();
    ad(0, 2) = t_(1);
    ad(1, 2) = -t_(0);
    return ad;
  }

  const T& theta() const { return theta_; }
  Matrix2<T> rotation_matrix() const {
    Matrix2<T> r;
    r << cos_, -sin_, sin_, cos_;
    return r;
  }
  const Vector2<T>& translation() const { return t_; }

  template <typename U>
  SE2<U> cast() const {
    return SE2<U>(U(theta_), t_.template cast<U>());
  }

  static Matrix2<T> RotationMatrix(const T& theta) {
    using std::cos;
    using std::sin;
    const T c = cos(theta);
    const T s = sin(theta);
    Matrix2<T> r;
    r << c, -s, s, c;
    return r;
  }

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW

 private:
  // theta already wrapped, c = cos(theta), s = sin(theta).
  SE2(const T& theta, const T& c, const T& s, const Vector2<T>& t)
      : theta_(theta), cos_(c), sin_(s), t_(t) {}

  // (theta/2) cot(theta/2) of Log: the series below |theta| = 1e-2, else
  // cot(theta/2) = (1 + cos)/sin, or sin/(1 - cos) past pi/2 where both
  // vanish at pi.
  T HalfAngleCot() const {
    constexpr double kHalfPi = 1.57079632679489661923;
    const T theta_sq = theta_ * theta_;
    if (theta_sq < T(1e-4)) {
      return geometry_internal::HalfAngleCot(theta_);
    }
    const T half = theta_ / T(2.0);
    if (theta_ < T(kHalfPi) && theta_ > T(-kHalfPi)) {
      return half * (T(1.0) + cos_) / sin_;
    }
    return half * sin_ / (T(1.0) - cos_);
  }

  T theta_;
  T cos_;
  T sin_;
  Vector2<T> t_;
};

template <typename T>
Eigen::Matrix<T, 3, 3> SE2RightJacobian(const Eigen::Matrix<T, 3, 1>& xi) {
  return geometry_internal::SE2RightJacobianImpl<T>(xi);
}

template <typename T>
Eigen::Matrix<T, 3, 3> SE2LeftJacobian(const Eigen::Matrix<T, 3, 1>& xi) {
  return geometry_internal::SE2RightJacobianImpl<T>(-xi);
}

template <typename T>
Eigen::Matrix<T, 3, 3> SE2RightJacobianInverse(
    const Eigen::Matrix<T, 3, 1>& xi) {
  return geometry_internal::InverseOfUnitBlockTriangular<T>(
      SE2RightJacobian<T>(xi));
}

template <typename T>
Eigen::Matrix<T, 3, 3> SE2LeftJacobianInverse(
    const Eigen::Matrix<T, 3, 1>& xi) {
  return geometry_internal::InverseOfUnitBlockTriangular<T>(
      SE2LeftJacobian<T>(xi));
}

}  // namespace cbpgo

#endif  // CBPGO_GEOMETRY_SE2_H_
