#include "cbpgo/solver.h"

#include <cmath>

#include "cbpgo/objective.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

Constraint2d Edge(int i, int j, double x, double y, double yaw) {
  Constraint2d c;
  c.id_begin = i;
  c.id_end = j;
  c.x = x;
  c.y = y;
  c.yaw_radians = yaw;
  c.information = Eigen::Vector3d(100, 100, 1000).asDiagonal();
  return c;
}

// A noisy square with a diagonal, ids not starting at 0 and one edge reversed.
VectorOfConstraints2d Square() {
  return {Edge(10, 11, 1.02, 0.01, M_PI / 2 + 0.01),
          Edge(11, 12, 0.98, -0.02, M_PI / 2 - 0.02),
          Edge(13, 12, -1.0, 0.03, -M_PI / 2 + 0.01),  // reversed
          Edge(13, 10, 1.01, 0.0, M_PI / 2),
          Edge(10, 12, 1.0, 1.02, M_PI - 0.01)};
}

TEST(Solver, EnumsRoundTripThroughStrings) {
  for (const Method method :
       {Method::kVertexBased, Method::kCycleBasedMinimumBasis,
        Method::kCycleBasedFundamentalBasis, Method::kAuto}) {
    Method parsed;
    ASSERT_TRUE(StringToMethod(MethodToString(method), &parsed));
    EXPECT_EQ(parsed, method);
  }
  for (const Initialization init :
       {Initialization::kDefault, Initialization::kMeasurements,
        Initialization::kOdometry, Initialization::kChordal,
        Initialization::kInput}) {
    Initialization parsed;
    ASSERT_TRUE(StringToInitialization(InitializationToString(init), &parsed));
    EXPECT_EQ(parsed, init);
  }
  Method method;
  EXPECT_FALSE(StringToMethod("gauss-newton", &method));
}

TEST(Solver, OptionsValidation) {
  SolverOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  options.step_tolerance = 0;
  EXPECT_FALSE(options.IsValid(&error));
  EXPECT_NE(error.find("step_tolerance"), std::string::npos);
}

TEST(Solver, AllMethodsAgreeAndKeepTheAnchor) {
  const VectorOfConstraints2d constraints = Square();
  double reference = -1;
  for (const Method method :
       {Method::kVertexBased, Method::kCycleBasedMinimumBasis,
        Method::kCycleBasedFundamentalBasis}) {
    for (const Initialization init :
         {Initialization::kDefault, Initialization::kOdometry,
          Initialization::kChordal}) {
      MapOfPoses2d poses;
      poses[10] = Pose2d{5.0, -3.0, 0.3};  // the anchor's pose is kept
      SolverOptions options;
      options.method = method;
      options.initialization = init;
      SolverSummary summary;
      MapOfPoses2d initial;
      ASSERT_TRUE(Solve(options, constraints, &poses, &summary, &initial))
          << summary.message;
      SCOPED_TRACE(summary.BriefReport());
      EXPECT_TRUE(summary.converged());
      EXPECT_EQ(summary.num_vertices, 4);
      EXPECT_EQ(summary.nu, 2);
      ASSERT_EQ(poses.size(), 4u);
      ASSERT_EQ(initial.size(), 4u);
      EXPECT_DOUBLE_EQ(poses[10].x, 5.0);
      EXPECT_DOUBLE_EQ(poses[10].y, -3.0);
      EXPECT_DOUBLE_EQ(poses[10].yaw_radians, 0.3);
      const double f = Objective(poses, constraints);
      EXPECT_NEAR(summary.final_cost, f, 1e-9);
      EXPECT_NEAR(summary.initial_cost, Objective(initial, constraints), 1e-9);
      if (reference < 0) reference = f;
      EXPECT_NEAR(f, reference, 1e-6 * reference);
    }
  }
}

TEST(Solver, RejectsUnsolvableInputWithoutTouchingThePoses) {
  SolverOptions options;
  SolverSummary summary;
  MapOfPoses2d poses;
  poses[0] = Pose2d{1, 2, 3};

  // Fails before anything else: the graph below does not contain vertex 0.
  EXPECT_FALSE(Solve(options, VectorOfConstraints2d{}, &poses, &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::INVALID_INPUT);
  EXPECT_NE(summary.message.find("no constraints"), std::string::npos);

  VectorOfConstraints2d two_parts = {Edge(0, 1, 1, 0, 0), Edge(1, 2, 1, 0, 0),
                                     Edge(7, 8, 1, 0, 0)};
  EXPECT_FALSE(Solve(options, two_parts, &poses, &summary));
  EXPECT_NE(summary.message.find("disconnected"), std::string::npos);
  EXPECT_NE(summary.message.find("3, 2"), std::string::npos) << summary.message;

  // A declared pose that no constraint touches is a component of its own.
  poses[99] = Pose2d{};
  EXPECT_FALSE(Solve(options, Square(), &poses, &summary));
  EXPECT_NE(summary.message.find("disconnected"), std::string::npos);
  poses.erase(99);

  options.method = Method::kVertexBased;
  options.initialization = Initialization::kMeasurements;
  EXPECT_FALSE(Solve(options, Square(), &poses, &summary));
  EXPECT_NE(summary.message.find("measurements"), std::string::npos);

  options.initialization = Initialization::kInput;
  MapOfPoses2d only_anchor;
  only_anchor[10] = Pose2d{};
  EXPECT_FALSE(Solve(options, Square(), &only_anchor, &summary));
  EXPECT_NE(summary.message.find("vertex 11 has none"), std::string::npos)
      << summary.message;

  VectorOfConstraints2d not_spd = Square();
  not_spd[1].information(0, 0) = -1;
  options = SolverOptions();
  for (const Method method :
       {Method::kVertexBased, Method::kCycleBasedMinimumBasis}) {
    options.method = method;
    EXPECT_FALSE(Solve(options, not_spd, &only_anchor, &summary))
        << MethodToString(method);
    EXPECT_EQ(summary.termination_type, TerminationType::INVALID_INPUT);
    EXPECT_NE(summary.message.find("positive definite"), std::string::npos)
        << summary.message;
  }
  EXPECT_EQ(only_anchor.size(), 1u);
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_DOUBLE_EQ(poses[0].x, 1);
}

TEST(Solver, ThreeDimensionalNoiseFreeCycleIsSolvedExactly) {
  VectorOfConstraints constraints;
  MapOfPoses truth;
  for (int i = 0; i < 6; ++i) {
    Pose3d pose;
    const double angle = i * M_PI / 3;
    pose.p = Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.1 * i);
    pose.q = Eigen::Quaterniond(Eigen::AngleAxisd(angle, Eigen::Vector3d(0.1, 0.2, 1).normalized()));
    truth[i] = pose;
  }
  for (int i = 0; i < 6; ++i) {
    const int j = (i + 1) % 6;
    Constraint3d c;
    c.id_begin = i;
    c.id_end = j;
    c.t_be.q = truth[i].q.conjugate() * truth[j].q;
    c.t_be.p = truth[i].q.conjugate() * (truth[j].p - truth[i].p);
    constraints.push_back(c);
  }
  for (const Method method :
       {Method::kVertexBased, Method::kCycleBasedMinimumBasis}) {
    MapOfPoses poses;
    poses[0] = truth[0];
    SolverOptions options;
    options.method = method;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, constraints, &poses, &summary))
        << summary.message;
    EXPECT_LT(summary.final_cost, 1e-12) << summary.BriefReport();
    for (const auto& [id, pose] : truth) {
      EXPECT_LT((poses[id].p - pose.p).norm(), 1e-6);
      EXPECT_LT(poses[id].q.angularDistance(pose.q), 1e-6);
    }
  }
}

}  // namespace
}  // namespace cbpgo
