#include "cbpgo/geometry/se3.h"

#include <cmath>
#include <random>
#include <vector>

#include "ceres/jet.h"
#include "gtest/gtest.h"
#include "test/geometry/numeric_jacobian.h"

namespace cbpgo {
namespace {

using testing::NumericJacobian;
using Vector6d = Vector6<double>;
using Matrix6d = Matrix6<double>;

constexpr double kPi = 3.14159265358979323846;

// Tangent vectors at the hard points: zero, rotations of 1e-8, both sides of
// the Taylor thresholds (|phi| = 1e-2 and 0.1), near pi, large translations;
// then random ones.
std::vector<Vector6d> TestTangents(double max_angle, double max_translation) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.5).normalized();
  const Eigen::Vector3d rho(0.7, -0.3, 1.9);
  std::vector<Vector6d> points;
  const auto add = [&](const Eigen::Vector3d& r, const Eigen::Vector3d& p) {
    Vector6d xi;
    xi << r, p;
    points.push_back(xi);
  };
  add(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  add(rho, Eigen::Vector3d::Zero());
  for (double angle : {1e-8, 0.99e-2, 1.01e-2, 0.099, 0.101, 1.0, max_angle}) {
    add(rho, angle * axis);
  }
  add(max_translation * rho.normalized(), 0.4 * axis);
  add(max_translation * rho.normalized(), max_angle * axis);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(0.0, max_angle);
  for (int i = 0; i < 20; ++i) {
    add(3.0 * Eigen::Vector3d::Random(),
        angle(rng) * Eigen::Vector3d::Random().normalized());
  }
  return points;
}

// ||Log(a^-1 b)||: 0 iff a == b.
double Distance(const SE3<double>& a, const SE3<double>& b) {
  return (a.Inverse() * b).Log().norm();
}

TEST(SE3Test, ExpMatchesTheRotationAndTheVMatrix) {
  for (const Vector6d& xi : TestTangents(kPi, 1e4)) {
    const SE3<double> t = SE3<double>::Exp(xi);
    const Eigen::Vector3d phi = xi.tail<3>();
    EXPECT_LT(Distance(SE3<double>(SO3Exp(phi), Eigen::Vector3d::Zero()),
                       SE3<double>(t.rotation(), Eigen::Vector3d::Zero())),
              1e-14);
    // t = V(phi) rho, V = int_0^1 Exp(s phi) ds (midpoint rule, 2000 steps).
    Eigen::Vector3d v_rho = Eigen::Vector3d::Zero();
    constexpr int kSteps = 2000;
    for (int k = 0; k < kSteps; ++k) {
      const double s = (k + 0.5) / kSteps;
      v_rho += SO3Exp(Eigen::Vector3d(s * phi)).toRotationMatrix() *
               xi.head<3>() / kSteps;
    }
    EXPECT_LT((t.translation() - v_rho).norm(),
              1e-6 * (1.0 + xi.head<3>().norm()));
  }
}

TEST(SE3Test, LogOfExpIsIdentity) {
  for (const Vector6d& xi : TestTangents(kPi - 1e-9, 1e4)) {
    const Vector6d log = SE3<double>::Exp(xi).Log();
    EXPECT_LT((log - xi).norm(), 1e-9 * (1.0 + xi.norm())) << xi.transpose();
  }
  for (double angle : {1e-8, 1e-12}) {
    Vector6d xi;
    xi << 1e3, -2e3, 5e2, angle, -angle, 0.3 * angle;
    const Vector6d log = SE3<double>::Exp(xi).Log();
    EXPECT_LT((log.tail<3>() - xi.tail<3>()).norm(), 1e-15 * angle);
    EXPECT_LT((log.head<3>() - xi.head<3>()).norm(), 1e-15 * 1e3);
  }
}

TEST(SE3Test, ExpOfLogIsIdentity) {
  std::mt19937 rng(5);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 50; ++i) {
    const Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng),
                               normal(rng));
    const Eigen::Vector3d t = 1e3 * Eigen::Vector3d::Random();
    const SE3<double> pose(q, t);
    const SE3<double> round_trip = SE3<double>::Exp(pose.Log());
    EXPECT_LT((round_trip.translation() - t).norm(), 1e-12 * 1e3);
    EXPECT_LT(Distance(pose, round_trip), 1e-9);
  }
  // A rotation of exactly pi.
  const Eigen::Vector3d axis = Eigen::Vector3d(0.0, 0.6, 0.8);
  const SE3<double> half_turn(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, axis)),
                              Eigen::Vector3d(1.0, 2.0, 3.0));
  const Vector6d log = half_turn.Log();
  EXPECT_NEAR(log.tail<3>().norm(), kPi, 1e-14);
  const SE3<double> back = SE3<double>::Exp(log);
  EXPECT_LT((back.translation() - half_turn.translation()).norm(), 1e-13);
  EXPECT_LT((back.rotation_matrix() - half_turn.rotation_matrix()).norm(),
            1e-14);
}

TEST(SE3Test, GroupOperations) {
  for (const Vector6d& xi : TestTangents(kPi, 100.0)) {
    const SE3<double> a = SE3<double>::Exp(xi);
    const SE3<double> b = SE3<double>::Exp(Vector6d::Constant(0.3));
    EXPECT_LT((a * a.Inverse()).Log().norm(), 1e-12);
    EXPECT_LT((a.Inverse() * a).Log().norm(), 1e-12);
    const Eigen::Vector3d p(1.0, -4.0, 2.5);
    EXPECT_LT(((a * b) * p - a * (b * p)).norm(), 1e-12);
    EXPECT_LT((a * p - (a.rotation_matrix() * p + a.translation())).norm(),
              1e-12);
    EXPECT_LT((a.Inverse() * (a * p) - p).norm(), 1e-11);
  }
}

TEST(SE3Test, AdjointConjugatesExp) {
  const std::vector<Vector6d> points = TestTangents(kPi, 1e3);
  for (const Vector6d& xi : points) {
    const SE3<double> t = SE3<double>::Exp(xi);
    for (const Vector6d& x : TestTangents(2.0, 5.0)) {
      const SE3<double> lhs = t * SE3<double>::Exp(x) * t.Inverse();
      const SE3<double> rhs = SE3<double>::Exp(t.Adjoint() * x);
      EXPECT_LT((lhs.translation() - rhs.translation()).norm(),
                1e-11 * (1.0 + t.translation().norm()));
      EXPECT_LT((lhs.rotation_matrix() - rhs.rotation_matrix()).norm(), 1e-12);
    }
  }
}

TEST(SE3Test, RightAndLeftJacobiansMatchFiniteDifferences) {
  for (const Vector6d& xi : TestTangents(kPi - 1e-3, 10.0)) {
    const SE3<double> exp = SE3<double>::Exp(xi);
    const SE3<double> exp_inverse = exp.Inverse();
    const auto right = [&](const Vector6d& x) -> Vector6d {
      return (exp_inverse * SE3<double>::Exp(x)).Log();
    };
    const auto left = [&](const Vector6d& x) -> Vector6d {
      return (SE3<double>::Exp(x) * exp_inverse).Log();
    };
    const double scale = 1.0 + xi.norm();
    EXPECT_LT((SE3RightJacobian(xi) - NumericJacobian<6, 6>(right, xi)).norm(),
              1e-8 * scale)
        << xi.transpose();
    EXPECT_LT((SE3LeftJacobian(xi) - NumericJacobian<6, 6>(left, xi)).norm(),
              1e-8 * scale)
        << xi.transpose();
  }
}

TEST(SE3Test, InverseJacobiansAreTheDerivativesOfLog) {
  for (const Vector6d& xi : TestTangents(kPi - 1e-3, 10.0)) {
    const SE3<double> exp = SE3<double>::Exp(xi);
    const auto right = [&](const Vector6d& d) -> Vector6d {
      return (exp * SE3<double>::Exp(d)).Log();
    };
    const auto left = [&](const Vector6d& d) -> Vector6d {
      return (SE3<double>::Exp(d) * exp).Log();
    };
    const Vector6d zero = Vector6d::Zero();
    const double scale = 1.0 + xi.norm();
    EXPECT_LT((SE3RightJacobianInverse(xi) - NumericJacobian<6, 6>(right, zero))
                  .norm(),
              1e-8 * scale)
        << xi.transpose();
    EXPECT_LT(
        (SE3LeftJacobianInverse(xi) - NumericJacobian<6, 6>(left, zero)).norm(),
        1e-8 * scale)
        << xi.transpose();
  }
}

TEST(SE3Test, JacobianIdentities) {
  for (const Vector6d& xi : TestTangents(kPi, 1e3)) {
    const Matrix6d identity = Matrix6d::Identity();
    const double scale = 1.0 + xi.squaredNorm();
    EXPECT_LT(
        (SE3LeftJacobian(xi) * SE3LeftJacobianInverse(xi) - identity).norm(),
        1e-13 * scale);
    EXPECT_LT(
        (SE3RightJacobian(xi) * SE3RightJacobianInverse(xi) - identity).norm(),
        1e-13 * scale);
    // J_l(x) = Ad(Exp(x)) J_r(x), and J_l(x) x = x.
    EXPECT_LT((SE3LeftJacobian(xi) -
               SE3<double>::Exp(xi).Adjoint() * SE3RightJacobian(xi))
                  .norm(),
              1e-12 * scale);
    EXPECT_LT((SE3LeftJacobian(xi) * xi - xi).norm(), 1e-12 * scale);
  }
}

// Jets through Exp and Log at and near the identity: d Log(Exp(x)) / dx = I.
TEST(SE3Test, JetsThroughExpAndLogNearIdentity) {
  using Jet = ceres::Jet<double, 6>;
  for (double angle : {0.0, 1e-8, 1e-3, 0.05, 1.0}) {
    Vector6d value;
    value << 2.0, -1.0, 0.5, angle * Eigen::Vector3d(0.0, 0.6, -0.8);
    Vector6<Jet> xi;
    for (int i = 0; i < 6; ++i) xi(i) = Jet(value(i), i);
    const Vector6<Jet> log = SE3<Jet>::Exp(xi).Log();
    for (int i = 0; i < 6; ++i) {
      EXPECT_NEAR(log(i).a, value(i), 1e-13);
      for (int j = 0; j < 6; ++j) {
        ASSERT_TRUE(std::isfinite(log(i).v(j)));
        EXPECT_NEAR(log(i).v(j), i == j ? 1.0 : 0.0, 1e-12)
            << "angle " << angle << " d" << i << "/d" << j;
      }
    }
  }
}

TEST(SE3Test, CastKeepsTheValue) {
  Vector6d xi;
  xi << 1.0, 2.0, 3.0, 0.1, -0.2, 0.3;
  const SE3<double> t = SE3<double>::Exp(xi);
  const SE3<ceres::Jet<double, 2>> jet = t.cast<ceres::Jet<double, 2>>();
  EXPECT_EQ(jet.translation()(1).a, t.translation()(1));
  EXPECT_DOUBLE_EQ(jet.rotation().w().a, t.rotation().w());
}

}  // namespace
}  // namespace cbpgo
