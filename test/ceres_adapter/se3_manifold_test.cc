#include "cbpgo/ceres_adapter/se3_manifold.h"

#include <cmath>
#include <random>
#include <vector>

#include "ceres/manifold_test_utils.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

// The matchers EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD expands to.
using ceres::HasCorrectMinusJacobianAt;
using ceres::HasCorrectPlusJacobianAt;
using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
using ceres::MinusPlusIsIdentityAt;
using ceres::MinusPlusJacobianIsIdentityAt;
using ceres::PlusMinusIsIdentityAt;
using ceres::Vector;
using ceres::XMinusXIsZeroAt;
using ceres::XPlusZeroIsXAt;
using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kPi = 3.14159265358979323846;
constexpr double kTolerance = 1e-9;

Vector Ambient(const SE3<double>& g) {
  Vector x(7);
  SE3Manifold::FromGroup(g, x.data());
  return x;
}

Vector6d Tangent(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
  Vector6d xi;
  xi << rho, phi;
  return xi;
}

// Points x at the hard places (identity, 1e-8, near pi, large translation)
// and at random; deltas likewise.
std::vector<SE3<double>> TestPoints() {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.9, 0.2).normalized();
  std::vector<SE3<double>> points = {
      SE3<double>(),
      SE3<double>::Exp(Tangent(Eigen::Vector3d(1, 2, 3), 1e-8 * axis)),
      SE3<double>::Exp(Tangent(Eigen::Vector3d(-1, 0, 2), (kPi - 1e-6) * axis)),
      SE3<double>(Eigen::Quaterniond(Eigen::AngleAxisd(kPi, axis)),
                  Eigen::Vector3d(5, 6, 7)),
      SE3<double>(Eigen::Quaterniond(0.1, 0.7, -0.5, 0.2),
                  Eigen::Vector3d(1e4, -3e4, 2e3))};
  std::mt19937 rng(23);
  for (int i = 0; i < 10; ++i) {
    points.emplace_back(Eigen::Quaterniond::UnitRandom(),
                        10.0 * Eigen::Vector3d::Random());
  }
  return points;
}

std::vector<Vector6d> TestDeltas() {
  const Eigen::Vector3d axis = Eigen::Vector3d(-0.5, 0.1, 0.8).normalized();
  std::vector<Vector6d> deltas = {
      Vector6d::Zero(), Tangent(Eigen::Vector3d(0.1, 0.2, 0.3), 1e-8 * axis),
      Tangent(Eigen::Vector3d(1.0, -1.0, 0.5), (kPi - 1e-6) * axis),
      Tangent(Eigen::Vector3d(1e3, 0.0, -2e3), 0.5 * axis)};
  for (int i = 0; i < 5; ++i) {
    deltas.push_back(Tangent(Eigen::Vector3d::Random(),
                             2.0 * Eigen::Vector3d::Random().normalized()));
  }
  return deltas;
}

TEST(SE3ManifoldTest, InvariantsHold) {
  const SE3Manifold manifold;
  const std::vector<Vector6d> deltas = TestDeltas();
  for (const SE3<double>& point : TestPoints()) {
    for (size_t k = 0; k < deltas.size(); ++k) {
      const Vector x = Ambient(point);
      const Vector delta = deltas[k];
      // y = x Exp(d') with |phi(d')| < pi, so that the quaternion of x^-1 y
      // has w >= 0 and Plus(x, Minus(y, x)) == y as 7-vectors.
      const Vector y =
          Ambient(point * SE3<double>::Exp(deltas[(k + 1) % deltas.size()]));
      EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kTolerance);
    }
  }
}

TEST(SE3ManifoldTest, PlusIsRightMultiplicationByExp) {
  const SE3Manifold manifold;
  const SE3<double> x = TestPoints()[6];
  const Vector6d delta = TestDeltas()[5];
  Vector ambient = Ambient(x);
  Vector result(7);
  ASSERT_TRUE(manifold.Plus(ambient.data(), delta.data(), result.data()));
  const SE3<double> expected = x * SE3<double>::Exp(delta);
  const SE3<double> actual = SE3Manifold::ToGroup(result.data());
  EXPECT_LT((expected.Inverse() * actual).Log().norm(), 1e-14);
  EXPECT_NEAR(result.head<4>().norm(), 1.0, 1e-15);
}

TEST(SE3ManifoldTest, PlusMinusGivesTheSameMotionEvenTheLongWayRound) {
  // x^-1 y is a rotation of 3 rad stored with w < 0: Minus takes the short
  // way (angle 3 < pi), and Plus returns -q_y, the same rotation.
  const SE3Manifold manifold;
  const Vector x = Ambient(SE3<double>());
  Vector y(7);
  const Eigen::Quaterniond q(
      Eigen::AngleAxisd(2 * kPi - 3.0, Eigen::Vector3d::UnitX()));
  y << q.coeffs(), 1.0, 2.0, 3.0;
  ASSERT_LT(y(3), 0.0);  // w
  Vector6d y_minus_x;
  ASSERT_TRUE(manifold.Minus(y.data(), x.data(), y_minus_x.data()));
  EXPECT_NEAR(y_minus_x.tail<3>().norm(), 3.0, 1e-14);
  Vector back(7);
  ASSERT_TRUE(manifold.Plus(x.data(), y_minus_x.data(), back.data()));
  EXPECT_LT((back.head<4>() + y.head<4>()).norm(), 1e-14);
  EXPECT_LT((back.tail<3>() - y.tail<3>()).norm(), 1e-14);
}

TEST(SE3ManifoldTest, PackUnpack) {
  Pose3d pose;
  pose.p = Eigen::Vector3d(1, 2, 3);
  pose.q = Eigen::Quaterniond(0.1, 0.2, 0.3, 0.4);  // (w, x, y, z)
  double x[7];
  SE3Manifold::Pack(pose, x);
  EXPECT_EQ(x[0], 0.2);  // qx
  EXPECT_EQ(x[1], 0.3);  // qy
  EXPECT_EQ(x[2], 0.4);  // qz
  EXPECT_EQ(x[3], 0.1);  // qw
  EXPECT_EQ(x[4], 1.0);  // tx
  EXPECT_EQ(x[6], 3.0);  // tz
  const Pose3d back = SE3Manifold::Unpack(x);
  EXPECT_EQ(back.p, pose.p);
  EXPECT_EQ(back.q.coeffs(), pose.q.coeffs());
}

}  // namespace
}  // namespace cbpgo
