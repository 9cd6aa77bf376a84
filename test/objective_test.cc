#include "cbpgo/objective.h"

#include <cmath>
#include <random>

#include "cbpgo/geometry/conversions.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

Pose3d MakePose3d(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  Pose3d pose;
  pose.p = p;
  pose.q = q;
  return pose;
}

// Random 3D poses and a graph over them (odometry chain plus loop closures)
// whose measurements are the exact relative poses.
void NoiseFreeGraph3d(int n, MapOfPoses* poses,
                      VectorOfConstraints* constraints) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> vertex(0, n - 1);
  for (int i = 0; i < n; ++i) {
    (*poses)[i] = MakePose3d(10.0 * Eigen::Vector3d::Random(),
                             Eigen::Quaterniond::UnitRandom());
  }
  const auto add = [&](int i, int j) {
    Constraint3d c;
    c.id_begin = i;
    c.id_end = j;
    c.t_be = ToPose3d(ToSE3(poses->at(i)).Inverse() * ToSE3(poses->at(j)));
    Eigen::Matrix<double, 6, 6> a = Eigen::Matrix<double, 6, 6>::Random();
    c.information = a * a.transpose() + Eigen::Matrix<double, 6, 6>::Identity();
    constraints->push_back(c);
  };
  for (int i = 0; i + 1 < n; ++i) add(i, i + 1);
  for (int k = 0; k < n; ++k) {
    const int i = vertex(rng);
    const int j = vertex(rng);
    if (i != j) add(i, j);
  }
}

TEST(ObjectiveTest, HandComputed2d) {
  MapOfPoses2d poses = {{0, Pose2d{0.0, 0.0, 0.0}}, {1, Pose2d{2.0, 1.0, 0.0}}};
  // Translation error only: Z = (1, 0, 0), T = (2, 1, 0): r = (1, 1, 0).
  Constraint2d c;
  c.id_begin = 0;
  c.id_end = 1;
  c.x = 1.0;
  c.information << 2.0, 0.5, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0, 1.0;
  EXPECT_LT(
      (EdgeResidual(poses[0], poses[1], c) - Eigen::Vector3d(1, 1, 0)).norm(),
      1e-15);
  // r^T Omega r = 2 + 1 + 2 * 0.5.
  EXPECT_NEAR(Objective(poses, {c}), 4.0, 1e-14);

  // Rotation error only: Z = (2, 1, 0.1), T = (2, 1, 0): Z^-1 T = (0, 0, -0.1).
  c.x = 2.0;
  c.y = 1.0;
  c.yaw_radians = 0.1;
  c.information = Eigen::Vector3d(1.0, 2.0, 3.0).asDiagonal();
  EXPECT_LT((EdgeResidual(poses[0], poses[1], c) - Eigen::Vector3d(0, 0, -0.1))
                .norm(),
            1e-15);
  EXPECT_NEAR(Objective(poses, {c}), 3.0 * 0.01, 1e-15);
}

TEST(ObjectiveTest, HandComputed3d) {
  MapOfPoses poses;
  poses[0] =
      MakePose3d(Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  poses[1] = MakePose3d(Eigen::Vector3d(1.0, 2.0, 3.0),
                        Eigen::Quaterniond::Identity());
  Constraint3d c;
  c.id_begin = 0;
  c.id_end = 1;
  c.t_be.p = Eigen::Vector3d(1.0, 2.0, 2.0);  // r = (0, 0, 1, 0, 0, 0)
  c.information(2, 2) = 5.0;
  c.information(2, 5) = c.information(5, 2) = 1.0;
  EXPECT_NEAR(Objective(poses, {c}), 5.0, 1e-14);

  // A rotation about z by 0.3 against an identity measurement, Omega = 4 I:
  // r = (0, 0, 0, 0, 0, 0.3).
  poses[1] = MakePose3d(
      Eigen::Vector3d::Zero(),
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ())));
  c.t_be = Pose3d();
  c.information = 4.0 * Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Matrix<double, 6, 1> expected = Eigen::Matrix<double, 6, 1>::Zero();
  expected(5) = 0.3;
  EXPECT_LT((EdgeResidual(poses[0], poses[1], c) - expected).norm(), 1e-15);
  EXPECT_NEAR(Objective(poses, {c}), 4.0 * 0.09, 1e-14);
}

TEST(ObjectiveTest, NoiseFreeGraphHasZeroObjective) {
  MapOfPoses poses;
  VectorOfConstraints constraints;
  NoiseFreeGraph3d(30, &poses, &constraints);
  EXPECT_LT(Objective(poses, constraints), 1e-20);

  // Perturbing one pose makes it positive.
  poses[3].p.x() += 0.1;
  EXPECT_GT(Objective(poses, constraints), 1e-4);
}

TEST(ObjectiveTest, InvariantUnderAGlobalMotion) {
  MapOfPoses poses;
  VectorOfConstraints constraints;
  NoiseFreeGraph3d(20, &poses, &constraints);
  for (auto& [id, pose] : poses) {
    pose.q = Eigen::Quaterniond(
                 Eigen::AngleAxisd(0.01 * id, Eigen::Vector3d::UnitX())) *
             pose.q;
  }
  const double f = Objective(poses, constraints);
  const SE3<double> motion(Eigen::Quaterniond(0.2, 0.9, -0.3, 0.1),
                           Eigen::Vector3d(100.0, -50.0, 3.0));
  MapOfPoses moved;
  for (const auto& [id, pose] : poses) {
    moved[id] = ToPose3d(motion * ToSE3(pose));
  }
  EXPECT_GT(f, 1e-3);
  EXPECT_NEAR(Objective(moved, constraints), f, 1e-9 * f);
}

TEST(ObjectiveTest, RelativePoseObjectiveEqualsObjectiveOfTheComposedPoses) {
  MapOfPoses poses;
  VectorOfConstraints constraints;
  NoiseFreeGraph3d(20, &poses, &constraints);
  for (auto& [id, pose] : poses) pose.p.y() += 0.05 * id * id;
  std::vector<SE3<double>> relative;
  for (const Constraint3d& c : constraints) {
    relative.push_back(ToSE3(poses[c.id_begin]).Inverse() *
                       ToSE3(poses[c.id_end]));
  }
  const double f = Objective(poses, constraints);
  EXPECT_GT(f, 1.0);
  EXPECT_NEAR(RelativePoseObjective(constraints, relative), f, 1e-12 * f);

  // 2D.
  MapOfPoses2d poses2 = {{0, Pose2d{0, 0, 0}},
                         {1, Pose2d{1.0, 0.5, 3.0}},
                         {2, Pose2d{-2.0, 1.0, -2.5}}};
  VectorOfConstraints2d constraints2(3);
  const int ends[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  for (int k = 0; k < 3; ++k) {
    constraints2[k].id_begin = ends[k][0];
    constraints2[k].id_end = ends[k][1];
    constraints2[k].x = 0.3 * k;
    constraints2[k].yaw_radians = 1.0;
  }
  std::vector<SE2<double>> relative2;
  for (const Constraint2d& c : constraints2) {
    relative2.push_back(ToSE2(poses2[c.id_begin]).Inverse() *
                        ToSE2(poses2[c.id_end]));
  }
  const double f2 = Objective(poses2, constraints2);
  EXPECT_GT(f2, 1.0);
  EXPECT_NEAR(RelativePoseObjective(constraints2, relative2), f2, 1e-12 * f2);
}

TEST(ObjectiveDeathTest, MissingVertexIsAProgrammerError) {
  MapOfPoses2d poses = {{0, Pose2d{}}};
  Constraint2d c;
  c.id_begin = 0;
  c.id_end = 7;
  EXPECT_DEATH(Objective(poses, {c}), "no pose for vertex 7");
}

}  // namespace
}  // namespace cbpgo
