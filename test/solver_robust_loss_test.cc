// SolverOptions::loss_function in both methods: a loss that never acts
// changes nothing, the reported robust cost is sum_k rho(s_k) of the returned
// poses, and the seeding options are validated. The outlier acceptance test
// is outlier_rejection_test.cc.

#include <cmath>
#include <memory>
#include <string>

#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/objective.h"
#include "cbpgo/solver.h"
#include "ceres/loss_function.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"

namespace cbpgo {
namespace {

constexpr Method kMethods[] = {Method::kVertexBased,
                               Method::kCycleBasedMinimumBasis,
                               Method::kCycleBasedFundamentalBasis};

testing::RandomGraphOptions NoisyGraph() {
  testing::RandomGraphOptions options;
  options.num_poses = 40;
  options.num_loop_closures = 20;
  options.translation_noise = 0.1;
  options.rotation_noise = 0.05;
  options.seed = 3;
  return options;
}

// Huber with a scale far beyond every residual is the squared loss on every
// iterate: the same iterations, costs and poses as without a loss.
template <typename Poses, typename Constraints>
void ExpectInactiveLossChangesNothing() {
  Poses truth;
  Constraints constraints;
  testing::RandomPoseGraph(NoisyGraph(), &truth, &constraints);
  for (const Method method : kMethods) {
    SolverOptions options;
    options.method = method;
    Poses plain;
    SolverSummary plain_summary;
    ASSERT_TRUE(Solve(options, constraints, &plain, &plain_summary));
    ASSERT_TRUE(plain_summary.converged()) << plain_summary.FullReport();
    EXPECT_FALSE(plain_summary.has_loss_function);
    EXPECT_EQ(plain_summary.final_robust_cost, plain_summary.final_cost);

    options.loss_function = std::make_shared<ceres::HuberLoss>(1e6);
    options.robust_seed_confidence = 0.0;  // the iterates, not the start
    Poses robust;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, constraints, &robust, &summary));
    EXPECT_TRUE(summary.has_loss_function);
    EXPECT_EQ(summary.iterations, plain_summary.iterations)
        << MethodToString(method);
    ASSERT_EQ(summary.iterations_log.size(),
              plain_summary.iterations_log.size());
    for (size_t i = 0; i < summary.iterations_log.size(); ++i) {
      const double cost = plain_summary.iterations_log[i].cost;
      EXPECT_NEAR(summary.iterations_log[i].cost, cost, 1e-9 * cost);
      EXPECT_NEAR(summary.iterations_log[i].robust_cost, cost, 1e-9 * cost);
    }
    EXPECT_NEAR(summary.final_cost, plain_summary.final_cost,
                1e-9 * plain_summary.final_cost);
    EXPECT_NEAR(summary.final_robust_cost, summary.final_cost,
                1e-9 * summary.final_cost);
  }
}

TEST(SolverRobustLoss, InactiveLossChangesNothing3d) {
  ExpectInactiveLossChangesNothing<MapOfPoses, VectorOfConstraints>();
}

TEST(SolverRobustLoss, InactiveLossChangesNothing2d) {
  ExpectInactiveLossChangesNothing<MapOfPoses2d, VectorOfConstraints2d>();
}

// A Huber loss that is quadratic at the optimum (every s_k < a^2 there) has
// the non-robust optimum; it may act on the way (with seeding on).
template <typename Poses, typename Constraints>
void ExpectSameOptimumWhenQuadraticThere() {
  Poses truth;
  Constraints constraints;
  testing::RandomPoseGraph(NoisyGraph(), &truth, &constraints);
  SolverOptions options;
  options.step_tolerance = 1e-8;
  Poses plain;
  SolverSummary plain_summary;
  ASSERT_TRUE(Solve(options, constraints, &plain, &plain_summary));
  double max_s = 0.0;
  for (const auto& c : constraints) {
    const auto r = EdgeResidual(plain.at(c.id_begin), plain.at(c.id_end), c);
    max_s = std::max(max_s, r.dot(c.information * r));
  }
  for (const Method method : kMethods) {
    options.method = method;
    options.loss_function =
        std::make_shared<ceres::HuberLoss>(1.01 * std::sqrt(max_s));
    Poses robust;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, constraints, &robust, &summary));
    EXPECT_TRUE(summary.converged()) << summary.FullReport();
    EXPECT_NEAR(summary.final_cost, plain_summary.final_cost,
                1e-6 * plain_summary.final_cost)
        << MethodToString(method);
  }
}

TEST(SolverRobustLoss, SameOptimumWhenQuadraticThere3d) {
  ExpectSameOptimumWhenQuadraticThere<MapOfPoses, VectorOfConstraints>();
}

TEST(SolverRobustLoss, SameOptimumWhenQuadraticThere2d) {
  ExpectSameOptimumWhenQuadraticThere<MapOfPoses2d, VectorOfConstraints2d>();
}

// The reported robust costs are sum_k a^2 log(1 + s_k / a^2) of the start
// and of the returned poses, f stays the shared objective, and the log's
// last line is the result.
template <typename Poses, typename Constraints>
void ExpectRobustCostByHand() {
  Poses truth;
  Constraints constraints;
  testing::RandomPoseGraph(NoisyGraph(), &truth, &constraints);
  const double a = 0.5;
  for (const Method method : kMethods) {
    SolverOptions options;
    options.method = method;
    options.loss_function = std::make_shared<ceres::CauchyLoss>(a);
    Poses poses;
    Poses initial;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, constraints, &poses, &summary, &initial));
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
    auto by_hand = [&](const Poses& at) {
      double sum = 0.0;
      for (const auto& c : constraints) {
        const auto r = EdgeResidual(at.at(c.id_begin), at.at(c.id_end), c);
        sum += a * a * std::log1p(r.dot(c.information * r) / (a * a));
      }
      return sum;
    };
    const double expected = by_hand(poses);
    EXPECT_NEAR(summary.final_robust_cost, expected, 1e-9 * expected)
        << MethodToString(method);
    EXPECT_NEAR(summary.final_cost, Objective(poses, constraints),
                1e-9 * summary.final_cost);
    EXPECT_LT(summary.final_robust_cost, summary.final_cost);
    EXPECT_LE(summary.final_robust_cost, summary.initial_robust_cost);
    ASSERT_FALSE(summary.iterations_log.empty());
    if (method == Method::kVertexBased) {
      const double initial_expected = by_hand(initial);
      EXPECT_NEAR(summary.initial_robust_cost, initial_expected,
                  1e-9 * initial_expected);
      EXPECT_NEAR(summary.iterations_log.back().robust_cost, expected,
                  1e-9 * expected);
      EXPECT_NEAR(summary.iterations_log.back().cost, summary.final_cost,
                  1e-9 * summary.final_cost);
    }
  }
}

TEST(SolverRobustLoss, RobustCostIsTheSumOfLosses3d) {
  ExpectRobustCostByHand<MapOfPoses, VectorOfConstraints>();
}

TEST(SolverRobustLoss, RobustCostIsTheSumOfLosses2d) {
  ExpectRobustCostByHand<MapOfPoses2d, VectorOfConstraints2d>();
}

TEST(SolverRobustLoss, OptionsValidation) {
  SolverOptions options;
  std::string error;
  EXPECT_TRUE(options.IsValid(&error));
  for (const double confidence : {-0.1, 1.0, std::nan("")}) {
    options.robust_seed_confidence = confidence;
    EXPECT_FALSE(options.IsValid(&error)) << confidence;
    EXPECT_NE(error.find("robust_seed_confidence"), std::string::npos);
  }
  options.robust_seed_confidence = 0.0;
  EXPECT_TRUE(options.IsValid(&error));
}

// SolverOptions copies share the loss: nothing is owned twice or freed early.
TEST(SolverRobustLoss, OptionsCopyShareTheLoss) {
  SolverOptions options;
  std::string error;
  ASSERT_TRUE(MakeLossFunction("cauchy", 1.0, &options.loss_function, &error));
  const SolverOptions copy = options;
  options.loss_function.reset();
  ASSERT_NE(copy.loss_function, nullptr);
  EXPECT_NEAR(EvaluateLoss(copy.loss_function.get(), 1.0), std::log(2.0),
              1e-15);
}

}  // namespace
}  // namespace cbpgo
