#include "cbpgo/geometry/conversions.h"

#include <cmath>

#include "gtest/gtest.h"

namespace cbpgo {
namespace {

TEST(ConversionsTest, Pose3dRoundTripAndNormalization) {
  Pose3d pose;
  pose.p = Eigen::Vector3d(1e4, -2.0, 0.5);
  pose.q = Eigen::Quaterniond(0.3, -0.5, 0.7, 0.1).normalized();
  const Pose3d back = ToPose3d(ToSE3(pose));
  EXPECT_LT((back.p - pose.p).norm(), 1e-15);
  EXPECT_LT((back.q.coeffs() - pose.q.coeffs()).norm(), 1e-15);
  // A non-unit quaternion is normalized.
  pose.q.coeffs() *= 3.0;
  EXPECT_NEAR(ToSE3(pose).rotation().norm(), 1.0, 1e-15);
}

TEST(ConversionsTest, Pose2dRoundTripWrapsTheAngle) {
  const Pose2d pose{3.0, -4.0, 0.25};
  const Pose2d back = ToPose2d(ToSE2(pose));
  EXPECT_EQ(back.x, 3.0);
  EXPECT_EQ(back.y, -4.0);
  EXPECT_EQ(back.yaw_radians, 0.25);
  const Pose2d wound{0.0, 0.0, 0.25 + 4.0 * M_PI};
  EXPECT_NEAR(ToPose2d(ToSE2(wound)).yaw_radians, 0.25, 1e-14);
}

// The measurement of a constraint between two poses is T_i^-1 T_j.
TEST(ConversionsTest, MeasurementIsTheRelativePose) {
  Constraint3d c;
  c.t_be.p = Eigen::Vector3d(1.0, 2.0, 3.0);
  c.t_be.q =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()));
  const SE3<double> z = MeasurementSE3(c);
  EXPECT_LT((z.translation() - c.t_be.p).norm(), 1e-15);
  const Eigen::Vector3d point(0.5, -1.0, 2.0);
  EXPECT_LT((z * point - (c.t_be.q * point + c.t_be.p)).norm(), 1e-14);

  Constraint2d c2;
  c2.x = 1.0;
  c2.y = -1.0;
  c2.yaw_radians = M_PI / 2;
  const SE2<double> z2 = MeasurementSE2(c2);
  EXPECT_LT((z2 * Eigen::Vector2d(1.0, 0.0) - Eigen::Vector2d(1.0, 0.0)).norm(),
            1e-15);
}

}  // namespace
}  // namespace cbpgo
