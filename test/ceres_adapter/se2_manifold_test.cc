#include "cbpgo/ceres_adapter/se2_manifold.h"

#include <cmath>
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

constexpr double kPi = 3.14159265358979323846;
constexpr double kTolerance = 1e-9;

Vector Ambient(const SE2<double>& g) {
  Vector x(3);
  SE2Manifold::FromGroup(g, x.data());
  return x;
}

TEST(SE2ManifoldTest, InvariantsHold) {
  const SE2Manifold manifold;
  // Identity, 1e-8, near +-pi (away from the wrap by more than the numeric
  // differentiation step), a large translation, and generic points.
  const std::vector<SE2<double>> points = {
      SE2<double>(),
      SE2<double>(1e-8, Eigen::Vector2d(1.0, 2.0)),
      SE2<double>(kPi - 1e-2, Eigen::Vector2d(-1.0, 0.5)),
      SE2<double>(-kPi + 1e-2, Eigen::Vector2d(3.0, 0.0)),
      SE2<double>(0.7, Eigen::Vector2d(1e4, -2e4)),
      SE2<double>(-2.0, Eigen::Vector2d(0.3, 0.1)),
      SE2<double>(2.5, Eigen::Vector2d(-5.0, 4.0))};
  const std::vector<Eigen::Vector3d> deltas = {
      Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0.2, 1e-8),
      Eigen::Vector3d(1.0, -1.0, kPi - 1e-6), Eigen::Vector3d(-1e3, 2e3, 0.5),
      Eigen::Vector3d(0.4, 0.3, -2.0)};
  for (const SE2<double>& point : points) {
    for (size_t k = 0; k < deltas.size(); ++k) {
      const Vector x = Ambient(point);
      const Vector delta = deltas[k];
      const Vector y =
          Ambient(point * SE2<double>::Exp(deltas[(k + 1) % deltas.size()]));
      EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kTolerance);
    }
  }
}

TEST(SE2ManifoldTest, PlusWrapsTheAngle) {
  const SE2Manifold manifold;
  const double x[3] = {1.0, 2.0, 3.0};
  const double delta[3] = {0.0, 0.0, 0.5};
  double result[3];
  ASSERT_TRUE(manifold.Plus(x, delta, result));
  EXPECT_NEAR(result[2], 3.5 - 2 * kPi, 1e-15);
  EXPECT_EQ(result[0], 1.0);
  EXPECT_EQ(result[1], 2.0);
}

TEST(SE2ManifoldTest, PackUnpack) {
  const Pose2d pose{1.0, -2.0, 0.3};
  double x[3];
  SE2Manifold::Pack(pose, x);
  EXPECT_EQ(x[0], 1.0);
  EXPECT_EQ(x[1], -2.0);
  EXPECT_EQ(x[2], 0.3);
  const Pose2d back = SE2Manifold::Unpack(x);
  EXPECT_EQ(back.yaw_radians, 0.3);
}

}  // namespace
}  // namespace cbpgo
