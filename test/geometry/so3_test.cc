#include "cbpgo/geometry/so3.h"

#include <cmath>
#include <random>
#include <vector>

#include "ceres/jet.h"
#include "gtest/gtest.h"
#include "test/geometry/numeric_jacobian.h"

namespace cbpgo {
namespace {

using testing::NumericJacobian;

constexpr double kPi = 3.14159265358979323846;

// Rotation vectors at the hard points (zero, 1e-8, both sides of the Taylor
// threshold, near pi) and random ones with angle < pi.
std::vector<Eigen::Vector3d> TestRotations(double max_angle) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  std::vector<Eigen::Vector3d> points = {Eigen::Vector3d::Zero(),
                                         1e-8 * axis,
                                         0.99e-2 * axis,
                                         1.01e-2 * axis,
                                         0.3 * axis,
                                         max_angle * axis,
                                         max_angle * Eigen::Vector3d::UnitZ()};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.0, max_angle);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector3d direction = Eigen::Vector3d::Random().normalized();
    points.push_back(angle(rng) * direction);
  }
  return points;
}

// The angle between two rotations.
double RotationDistance(const Eigen::Quaterniond& a,
                        const Eigen::Quaterniond& b) {
  return SO3Log(Eigen::Quaterniond(a.conjugate() * b)).norm();
}

TEST(SO3Test, HatIsTheCrossProduct) {
  const Eigen::Vector3d w(0.3, -1.2, 2.0);
  const Eigen::Vector3d v(-0.7, 0.4, 1.1);
  EXPECT_LT((Hat(w) * v - w.cross(v)).norm(), 1e-15);
  EXPECT_LT((Vee(Hat(w)) - w).norm(), 1e-15);
}

TEST(SO3Test, ExpMatchesAngleAxis) {
  for (const Eigen::Vector3d& phi : TestRotations(kPi)) {
    const Eigen::Quaterniond q = SO3Exp(phi);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_GE(q.w(), -1e-15);
    const double angle = phi.norm();
    const Eigen::Matrix3d expected =
        angle == 0.0 ? Eigen::Matrix3d::Identity()
                     : Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
    EXPECT_LT((q.toRotationMatrix() - expected).norm(), 1e-14)
        << phi.transpose();
  }
}

TEST(SO3Test, LogOfExpIsIdentityBelowPi) {
  for (const Eigen::Vector3d& phi : TestRotations(kPi - 1e-9)) {
    const Eigen::Vector3d log = SO3Log(SO3Exp(phi));
    EXPECT_LT((log - phi).norm(), 1e-12 * (1.0 + phi.norm()))
        << phi.transpose();
  }
  // Relative accuracy at 1e-8 and below.
  for (double angle : {1e-8, 1e-12, 1e-100}) {
    const Eigen::Vector3d phi(angle, -angle, 0.5 * angle);
    EXPECT_LE((SO3Log(SO3Exp(phi)) - phi).norm(), 1e-15 * phi.norm());
  }
}

TEST(SO3Test, LogAtPiHasAnglePiAndIsSignIndependent) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 1.0, -0.4).normalized();
  const Eigen::Quaterniond q(Eigen::AngleAxisd(kPi, axis));
  for (const Eigen::Quaterniond& r : {q, Eigen::Quaterniond(-q.coeffs())}) {
    const Eigen::Vector3d log = SO3Log(r);
    EXPECT_NEAR(log.norm(), kPi, 1e-14);
    // +-pi * axis are the same rotation.
    EXPECT_LT(std::min((log - kPi * axis).norm(), (log + kPi * axis).norm()),
              1e-14);
  }
  // Just below pi, with w < 0 (angle 2 pi - theta in the quaternion's
  // double cover): the result is the short way round.
  const Eigen::Quaterniond near_pi(Eigen::AngleAxisd(kPi + 1e-7, axis));
  ASSERT_LT(near_pi.w(), 0.0);
  EXPECT_LT((SO3Log(near_pi) + (kPi - 1e-7) * axis).norm(), 1e-12);
}

TEST(SO3Test, ExpOfLogIsIdentityOnRandomQuaternions) {
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 100; ++i) {
    Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
    const Eigen::Quaterniond unit = q.normalized();
    const Eigen::Vector3d log = SO3Log(q);  // q unnormalized on purpose
    EXPECT_LE(log.norm(), kPi + 1e-15);
    EXPECT_LT(RotationDistance(SO3Exp(log), unit), 1e-13);
    EXPECT_LT(std::abs(std::abs(SO3Exp(log).coeffs().dot(unit.coeffs())) - 1),
              1e-14);
  }
}

TEST(SO3Test, RightJacobianMatchesFiniteDifferences) {
  for (const Eigen::Vector3d& phi : TestRotations(kPi - 1e-3)) {
    const Eigen::Quaterniond exp_inverse = SO3Exp(phi).conjugate();
    const auto f = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return SO3Log(Eigen::Quaterniond(exp_inverse * SO3Exp(x)));
    };
    const Eigen::Matrix3d numeric = NumericJacobian<3, 3>(f, phi);
    EXPECT_LT((SO3RightJacobian(phi) - numeric).norm(), 1e-8)
        << phi.transpose();
  }
}

TEST(SO3Test, LeftJacobianMatchesFiniteDifferences) {
  for (const Eigen::Vector3d& phi : TestRotations(kPi - 1e-3)) {
    const Eigen::Quaterniond exp_inverse = SO3Exp(phi).conjugate();
    const auto f = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return SO3Log(Eigen::Quaterniond(SO3Exp(x) * exp_inverse));
    };
    const Eigen::Matrix3d numeric = NumericJacobian<3, 3>(f, phi);
    EXPECT_LT((SO3LeftJacobian(phi) - numeric).norm(), 1e-8) << phi.transpose();
  }
}

TEST(SO3Test, InverseJacobiansAreTheDerivativesOfLog) {
  for (const Eigen::Vector3d& phi : TestRotations(kPi - 1e-3)) {
    const Eigen::Quaterniond exp = SO3Exp(phi);
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    const auto right = [&](const Eigen::Vector3d& d) -> Eigen::Vector3d {
      return SO3Log(Eigen::Quaterniond(exp * SO3Exp(d)));
    };
    const auto left = [&](const Eigen::Vector3d& d) -> Eigen::Vector3d {
      return SO3Log(Eigen::Quaterniond(SO3Exp(d) * exp));
    };
    EXPECT_LT(
        (SO3RightJacobianInverse(phi) - NumericJacobian<3, 3>(right, zero))
            .norm(),
        1e-8)
        << phi.transpose();
    EXPECT_LT((SO3LeftJacobianInverse(phi) - NumericJacobian<3, 3>(left, zero))
                  .norm(),
              1e-8)
        << phi.transpose();
  }
}

TEST(SO3Test, JacobianIdentities) {
  for (const Eigen::Vector3d& phi : TestRotations(kPi)) {
    const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
    EXPECT_LT(
        (SO3LeftJacobian(phi) * SO3LeftJacobianInverse(phi) - identity).norm(),
        1e-13);
    EXPECT_LT((SO3RightJacobian(phi) * SO3RightJacobianInverse(phi) - identity)
                  .norm(),
              1e-13);
    // J_l = R J_r.
    EXPECT_LT((SO3LeftJacobian(phi) -
               SO3Exp(phi).toRotationMatrix() * SO3RightJacobian(phi))
                  .norm(),
              1e-14);
    // J_l(phi) phi = phi (the axis is fixed).
    EXPECT_LT((SO3LeftJacobian(phi) * phi - phi).norm(), 1e-14);
  }
}

// Jets: d Log(Exp(phi)) / d phi = I at and near zero, where a naive
// implementation goes through sqrt(0); and the derivative of Log with respect
// to the quaternion at the identity.
TEST(SO3Test, JetsThroughExpAndLogNearZero) {
  using Jet = ceres::Jet<double, 3>;
  for (double angle : {0.0, 1e-8, 1e-3, 0.5, 3.0}) {
    const Eigen::Vector3d value = angle * Eigen::Vector3d(0.6, 0.0, -0.8);
    Vector3<Jet> phi;
    for (int i = 0; i < 3; ++i) phi(i) = Jet(value(i), i);
    const Vector3<Jet> log = SO3Log(SO3Exp(phi));
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(log(i).a, value(i), 1e-14);
      for (int j = 0; j < 3; ++j) {
        ASSERT_TRUE(std::isfinite(log(i).v(j)));
        EXPECT_NEAR(log(i).v(j), i == j ? 1.0 : 0.0, 1e-12)
            << "angle " << angle;
      }
    }
  }
  // q = [v, 1] near v = 0: d Log / d v = 2 I.
  Eigen::Quaternion<Jet> q(Jet(1.0), Jet(0.0, 0), Jet(0.0, 1), Jet(0.0, 2));
  const Vector3<Jet> log = SO3Log(q);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      EXPECT_NEAR(log(i).v(j), i == j ? 2.0 : 0.0, 1e-15);
    }
  }
}

}  // namespace
}  // namespace cbpgo
