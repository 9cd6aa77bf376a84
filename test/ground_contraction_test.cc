#include "cbpgo/ground_contraction.h"

#include <cmath>
#include <random>
#include <string>

#include "cbpgo/geometry/conversions.h"
#include "cbpgo/objective.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"

namespace cbpgo {
namespace {

using testing::RandomInformation;
using testing::RandomVector;

Pose3d RandomPose3d(std::mt19937* rng, double scale) {
  return ToPose3d(SE3<double>::Exp(RandomVector<6>(rng, scale, scale)));
}

Pose2d RandomPose2d(std::mt19937* rng, double scale) {
  return ToPose2d(SE2<double>::Exp(RandomVector<3>(rng, scale, 1.0)));
}

// Every kind of term: free-free, out of and into a fixed vertex, between two
// fixed vertices, a self-loop on a fixed vertex, priors on free and fixed
// vertices. The contracted graph's f (ground at the identity) is the input's
// at any poses, term by term.
TEST(GroundContractionTest, ObjectiveIsUnchangedTermByTerm3d) {
  std::mt19937 rng(3);
  MapOfPoses poses;
  for (int id = 0; id < 6; ++id) poses[id] = RandomPose3d(&rng, 3.0);
  const std::vector<std::pair<int, int>> edges = {
      {0, 1}, {1, 2}, {2, 3}, {4, 1}, {3, 4}, {4, 5}, {2, 4}, {4, 4}, {5, 0}};
  VectorOfConstraints constraints;
  for (const auto& [i, j] : edges) {
    Constraint3d c;
    c.id_begin = i;
    c.id_end = j;
    c.t_be = RandomPose3d(&rng, 1.0);
    c.information = RandomInformation<6>(&rng);
    constraints.push_back(c);
  }
  VectorOfPosePriors priors(3);
  for (int p = 0; p < 3; ++p) {
    priors[p].id = 2 * p + 1;  // 1, 3 free; 5 fixed
    priors[p].t_w = RandomPose3d(&rng, 3.0);
    priors[p].information = RandomInformation<6>(&rng);
  }
  GroundedGraph3d grounded;
  std::string error;
  ASSERT_TRUE(
      ContractToGround(constraints, priors, {4, 2, 5, 4}, poses, &grounded,
                       &error))
      << error;
  EXPECT_EQ(grounded.fixed_ids, (std::vector<int>{2, 4, 5}));
  ASSERT_EQ(grounded.constraints.size(), constraints.size() + priors.size());
  const MapOfPoses contracted = ToGrounded(grounded, poses);
  EXPECT_EQ(contracted.size(), 4u);  // ground, 0, 1, 3
  for (size_t k = 0; k < grounded.constraints.size(); ++k) {
    SCOPED_TRACE(k);
    const double expected =
        k < constraints.size()
            ? Objective(poses, VectorOfConstraints{constraints[k]})
            : Objective(poses, {}, VectorOfPosePriors{
                                       priors[k - constraints.size()]});
    EXPECT_NEAR(
        Objective(contracted, VectorOfConstraints{grounded.constraints[k]}),
        expected, 1e-9 * (1.0 + expected));
  }
  // And at other poses of the free vertices.
  MapOfPoses moved = poses;
  for (const int id : {0, 1, 3}) moved[id] = RandomPose3d(&rng, 3.0);
  const double f = Objective(moved, constraints, priors);
  EXPECT_NEAR(Objective(ToGrounded(grounded, moved), grounded.constraints), f,
              1e-10 * f);
  // Back to the input's ids, fixed vertices at their input poses.
  const MapOfPoses back = FromGrounded(grounded, ToGrounded(grounded, moved),
                                       poses);
  ASSERT_EQ(back.size(), poses.size());
  for (const auto& [id, pose] : back) {
    EXPECT_EQ(pose.p, moved.at(id).p) << id;
  }
}

TEST(GroundContractionTest, ObjectiveIsUnchanged2d) {
  std::mt19937 rng(4);
  MapOfPoses2d poses;
  for (int id = 0; id < 5; ++id) poses[id] = RandomPose2d(&rng, 3.0);
  VectorOfConstraints2d constraints;
  for (const auto& [i, j] :
       std::vector<std::pair<int, int>>{{0, 1}, {2, 1}, {1, 3}, {3, 2}, {2, 4},
                                        {4, 0}, {3, 0}}) {
    Constraint2d c;
    c.id_begin = i;
    c.id_end = j;
    const Pose2d z = RandomPose2d(&rng, 1.0);
    c.x = z.x;
    c.y = z.y;
    c.yaw_radians = z.yaw_radians;
    c.information = RandomInformation<3>(&rng);
    constraints.push_back(c);
  }
  VectorOfPosePriors2d priors(2);
  priors[0].id = 1;
  priors[1].id = 3;
  for (auto& p : priors) {
    const Pose2d z = RandomPose2d(&rng, 3.0);
    p.x = z.x;
    p.y = z.y;
    p.yaw_radians = z.yaw_radians;
    p.information = RandomInformation<3>(&rng);
  }
  GroundedGraph2d grounded;
  std::string error;
  ASSERT_TRUE(
      ContractToGround(constraints, priors, {3, 0}, poses, &grounded, &error));
  const double f = Objective(poses, constraints, priors);
  EXPECT_NEAR(Objective(ToGrounded(grounded, poses), grounded.constraints), f,
              1e-10 * f);
}

TEST(GroundContractionTest, RejectsFixedVertexWithoutPoseAndBadIds) {
  VectorOfConstraints2d constraints(1);
  constraints[0].id_begin = 0;
  constraints[0].id_end = 1;
  MapOfPoses2d poses;
  poses[0] = Pose2d();
  GroundedGraph2d grounded;
  std::string error;
  EXPECT_FALSE(
      ContractToGround(constraints, {}, {1}, poses, &grounded, &error));
  EXPECT_NE(error.find("fixed vertex 1"), std::string::npos) << error;
  constraints[0].id_end = -4;
  EXPECT_FALSE(
      ContractToGround(constraints, {}, {0}, poses, &grounded, &error));
  EXPECT_NE(error.find("-4"), std::string::npos) << error;
}

}  // namespace
}  // namespace cbpgo
