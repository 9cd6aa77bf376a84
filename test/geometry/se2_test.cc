#include "cbpgo/geometry/se2.h"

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

// Hard points: zero, 1e-8, both sides of the Taylor threshold (1e-2), near
// +-pi, large translations; then random tangents with |theta| < max_angle.
std::vector<Eigen::Vector3d> TestTangents(double max_angle,
                                          double max_translation) {
  std::vector<Eigen::Vector3d> points = {Eigen::Vector3d::Zero(),
                                         Eigen::Vector3d(0.7, -0.3, 0.0)};
  for (double angle : {1e-8, 0.99e-2, 1.01e-2, 1.0, max_angle}) {
    points.emplace_back(0.7, -0.3, angle);
    points.emplace_back(-1.1, 0.4, -angle);
  }
  points.emplace_back(max_translation, -0.5 * max_translation, 0.3);
  points.emplace_back(-max_translation, max_translation, max_angle);
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> angle(-max_angle, max_angle);
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d rho = 3.0 * Eigen::Vector2d::Random();
    points.emplace_back(rho.x(), rho.y(), angle(rng));
  }
  return points;
}

TEST(SE2Test, WrapAngle) {
  EXPECT_EQ(WrapAngle(0.5), 0.5);
  EXPECT_EQ(WrapAngle(kPi), kPi);
  EXPECT_NEAR(WrapAngle(-kPi), kPi, 1e-15);
  EXPECT_NEAR(WrapAngle(3.0 * kPi), kPi, 1e-14);
  EXPECT_NEAR(WrapAngle(kPi + 0.1), -kPi + 0.1, 1e-14);
  EXPECT_NEAR(WrapAngle(-kPi - 0.1), kPi - 0.1, 1e-14);
  EXPECT_NEAR(WrapAngle(100.0), 100.0 - 32.0 * kPi, 1e-12);
  for (double theta = -50.0; theta < 50.0; theta += 0.37) {
    const double wrapped = WrapAngle(theta);
    EXPECT_GT(wrapped, -kPi);
    EXPECT_LE(wrapped, kPi);
    EXPECT_NEAR(std::remainder(theta - wrapped, 2.0 * kPi), 0.0, 1e-12);
  }
  // The derivative passes through.
  const ceres::Jet<double, 1> jet(7.0, 0);
  EXPECT_EQ(WrapAngle(jet).v(0), 1.0);
}

TEST(SE2Test, ExpMatchesTheIntegralOfTheRotation) {
  for (const Eigen::Vector3d& xi : TestTangents(kPi, 1e4)) {
    const SE2<double> t = SE2<double>::Exp(xi);
    EXPECT_NEAR(t.theta(), WrapAngle(xi(2)), 1e-15);
    // t = V(theta) rho, V = int_0^1 R(s theta) ds (midpoint rule).
    Eigen::Vector2d v_rho = Eigen::Vector2d::Zero();
    constexpr int kSteps = 2000;
    for (int k = 0; k < kSteps; ++k) {
      const double s = (k + 0.5) / kSteps;
      v_rho += SE2<double>::RotationMatrix(s * xi(2)) * xi.head<2>() / kSteps;
    }
    EXPECT_LT((t.translation() - v_rho).norm(),
              1e-6 * (1.0 + xi.head<2>().norm()));
  }
}

TEST(SE2Test, LogOfExpAndExpOfLog) {
  for (const Eigen::Vector3d& xi : TestTangents(kPi - 1e-9, 1e4)) {
    const Eigen::Vector3d log = SE2<double>::Exp(xi).Log();
    EXPECT_LT((log - xi).norm(), 1e-9 * (1.0 + xi.norm())) << xi.transpose();
  }
  // theta = pi exactly, and poses with any angle.
  for (double theta : {kPi, -kPi, 1e-8, 2.0, 7.0, -4.0}) {
    const SE2<double> pose(theta, Eigen::Vector2d(1e3, -2.0));
    const SE2<double> back = SE2<double>::Exp(pose.Log());
    EXPECT_NEAR(back.theta(), pose.theta(), 1e-15);
    EXPECT_LT((back.translation() - pose.translation()).norm(), 1e-11);
  }
}

TEST(SE2Test, GroupOperations) {
  for (const Eigen::Vector3d& xi : TestTangents(kPi, 100.0)) {
    const SE2<double> a = SE2<double>::Exp(xi);
    const SE2<double> b(2.5, Eigen::Vector2d(-1.0, 0.2));
    EXPECT_LT((a * a.Inverse()).Log().norm(), 1e-12);
    EXPECT_LT((a.Inverse() * a).Log().norm(), 1e-12);
    const Eigen::Vector2d p(1.0, -4.0);
    EXPECT_LT(((a * b) * p - a * (b * p)).norm(), 1e-12);
    EXPECT_GT((a * b).theta(), -kPi);
    EXPECT_LE((a * b).theta(), kPi);
  }
}

TEST(SE2Test, AdjointConjugatesExp) {
  for (const Eigen::Vector3d& xi : TestTangents(kPi, 1e3)) {
    const SE2<double> t = SE2<double>::Exp(xi);
    for (const Eigen::Vector3d& x : TestTangents(2.0, 5.0)) {
      const SE2<double> lhs = t * SE2<double>::Exp(x) * t.Inverse();
      const SE2<double> rhs = SE2<double>::Exp(t.Adjoint() * x);
      EXPECT_LT((lhs.translation() - rhs.translation()).norm(),
                1e-11 * (1.0 + t.translation().norm()));
      EXPECT_NEAR(std::remainder(lhs.theta() - rhs.theta(), 2 * kPi), 0.0,
                  1e-14);
    }
  }
}

TEST(SE2Test, JacobiansMatchFiniteDifferences) {
  for (const Eigen::Vector3d& xi : TestTangents(kPi - 1e-3, 10.0)) {
    const SE2<double> exp = SE2<double>::Exp(xi);
    const SE2<double> exp_inverse = exp.Inverse();
    const auto right = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return (exp_inverse * SE2<double>::Exp(x)).Log();
    };
    const auto left = [&](const Eigen::Vector3d& x) -> Eigen::Vector3d {
      return (SE2<double>::Exp(x) * exp_inverse).Log();
    };
    const auto log_right = [&](const Eigen::Vector3d& d) -> Eigen::Vector3d {
      return (exp * SE2<double>::Exp(d)).Log();
    };
    const auto log_left = [&](const Eigen::Vector3d& d) -> Eigen::Vector3d {
      return (SE2<double>::Exp(d) * exp).Log();
    };
    const Eigen::Vector3d zero = Eigen::Vector3d::Zero();
    const double tolerance = 1e-8 * (1.0 + xi.norm());
    EXPECT_LT((SE2RightJacobian(xi) - NumericJacobian<3, 3>(right, xi)).norm(),
              tolerance)
        << xi.transpose();
    EXPECT_LT((SE2LeftJacobian(xi) - NumericJacobian<3, 3>(left, xi)).norm(),
              tolerance)
        << xi.transpose();
    EXPECT_LT(
        (SE2RightJacobianInverse(xi) - NumericJacobian<3, 3>(log_right, zero))
            .norm(),
        tolerance)
        << xi.transpose();
    EXPECT_LT(
        (SE2LeftJacobianInverse(xi) - NumericJacobian<3, 3>(log_left, zero))
            .norm(),
        tolerance)
        << xi.transpose();
  }
}

TEST(SE2Test, JacobianIdentities) {
  for (const Eigen::Vector3d& xi : TestTangents(kPi, 1e3)) {
    const Eigen::Matrix3d identity = Eigen::Matrix3d::Identity();
    const double scale = 1.0 + xi.norm();
    EXPECT_LT(
        (SE2LeftJacobian(xi) * SE2LeftJacobianInverse(xi) - identity).norm(),
        1e-13 * scale);
    EXPECT_LT(
        (SE2RightJacobian(xi) * SE2RightJacobianInverse(xi) - identity).norm(),
        1e-13 * scale);
    EXPECT_LT((SE2LeftJacobian(xi) -
               SE2<double>::Exp(xi).Adjoint() * SE2RightJacobian(xi))
                  .norm(),
              1e-12 * scale);
    EXPECT_LT((SE2LeftJacobian(xi) * xi - xi).norm(), 1e-12 * scale);
  }
}

TEST(SE2Test, JetsThroughExpAndLogNearIdentity) {
  using Jet = ceres::Jet<double, 3>;
  for (double angle : {0.0, 1e-8, 1e-3, 1.0, 3.0}) {
    const Eigen::Vector3d value(2.0, -1.0, angle);
    Eigen::Matrix<Jet, 3, 1> xi;
    for (int i = 0; i < 3; ++i) xi(i) = Jet(value(i), i);
    const Eigen::Matrix<Jet, 3, 1> log = SE2<Jet>::Exp(xi).Log();
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(log(i).a, value(i), 1e-13);
      for (int j = 0; j < 3; ++j) {
        EXPECT_NEAR(log(i).v(j), i == j ? 1.0 : 0.0, 1e-12);
      }
    }
  }
}

}  // namespace
}  // namespace cbpgo
