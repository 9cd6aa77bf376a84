// The robust-loss helpers: the scale convention shared by VB and CB, the
// named losses of the tools, and F_rho = sum_k rho(s_k) against a hand sum.

#include "cbpgo/ceres_adapter/robust_loss.h"

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "cbpgo/objective.h"
#include "ceres/loss_function.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;

TEST(RobustLoss, NullIsTheSquaredLoss) {
  double derivative = 0.0;
  EXPECT_EQ(EvaluateLoss(nullptr, 2.5, &derivative), 2.5);
  EXPECT_EQ(derivative, 1.0);
}

TEST(RobustLoss, EveryNamedLossIsQuadraticAtZero) {
  for (const std::string name :
       {"huber", "cauchy", "soft_l1", "arctan", "tukey"}) {
    std::shared_ptr<const ceres::LossFunction> loss;
    std::string error;
    ASSERT_TRUE(MakeLossFunction(name, 2.0, &loss, &error)) << error;
    ASSERT_NE(loss, nullptr) << name;
    double derivative = 0.0;
    EXPECT_NEAR(EvaluateLoss(loss.get(), 1e-12, &derivative), 1e-12, 1e-15)
        << name;
    EXPECT_NEAR(derivative, 1.0, 1e-6) << name;
    // Robust: far out, it grows slower than s.
    EXPECT_LT(EvaluateLoss(loss.get(), 1e4, &derivative), 1e4) << name;
    EXPECT_LT(derivative, 0.1) << name;
  }
  std::shared_ptr<const ceres::LossFunction> loss =
      std::make_shared<ceres::HuberLoss>(1.0);
  std::string error;
  ASSERT_TRUE(MakeLossFunction("none", 1.0, &loss, &error));
  EXPECT_EQ(loss, nullptr);
}

// The scale is a Mahalanobis distance for every loss, also for arctan, whose
// Ceres parameter is in units of s: Cauchy and arctan both halve the weight
// at s = a^2; Huber is exactly quadratic up to s = a^2.
TEST(RobustLoss, ScaleIsAMahalanobisDistance) {
  const double a = 3.0;
  std::string error;
  for (const std::string name : {"cauchy", "arctan"}) {
    std::shared_ptr<const ceres::LossFunction> loss;
    ASSERT_TRUE(MakeLossFunction(name, a, &loss, &error)) << error;
    double derivative = 0.0;
    EvaluateLoss(loss.get(), a * a, &derivative);
    EXPECT_NEAR(derivative, 0.5, 1e-12) << name;
  }
  std::shared_ptr<const ceres::LossFunction> huber;
  ASSERT_TRUE(MakeLossFunction("huber", a, &huber, &error)) << error;
  EXPECT_DOUBLE_EQ(EvaluateLoss(huber.get(), 0.99 * a * a), 0.99 * a * a);
  EXPECT_LT(EvaluateLoss(huber.get(), 1.5 * a * a), 1.5 * a * a);
}

TEST(RobustLoss, RejectsUnknownNamesAndBadScales) {
  std::shared_ptr<const ceres::LossFunction> loss;
  std::string error;
  EXPECT_FALSE(MakeLossFunction("bisquare", 1.0, &loss, &error));
  EXPECT_THAT(error, HasSubstr("unknown loss 'bisquare'"));
  EXPECT_THAT(error, HasSubstr(LossFunctionNames()));
  for (const double scale :
       {0.0, -1.0, std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::infinity()}) {
    error.clear();
    EXPECT_FALSE(MakeLossFunction("huber", scale, &loss, &error)) << scale;
    EXPECT_THAT(error, HasSubstr("positive"));
  }
}

// F_rho by hand: Cauchy rho(s) = a^2 log(1 + s / a^2) of s = r^T Omega r.
template <typename Poses, typename Constraints>
void ExpectHandSum(const Poses& poses, const Constraints& constraints) {
  const double a = 0.7;
  const ceres::CauchyLoss cauchy(a);
  double expected = 0.0;
  for (const auto& c : constraints) {
    const auto r = EdgeResidual(poses.at(c.id_begin), poses.at(c.id_end), c);
    expected += a * a * std::log1p(r.dot(c.information * r) / (a * a));
  }
  EXPECT_GT(expected, 0.0);
  EXPECT_NEAR(RobustObjective(poses, constraints, &cauchy), expected,
              1e-12 * expected);
  EXPECT_DOUBLE_EQ(RobustObjective(poses, constraints, nullptr),
                   Objective(poses, constraints));
}

TEST(RobustLoss, RobustObjectiveIsTheSumOfLosses) {
  testing::RandomGraphOptions options;
  options.translation_noise = 0.3;
  options.rotation_noise = 0.2;
  MapOfPoses truth3d;
  VectorOfConstraints constraints3d;
  testing::RandomPoseGraph(options, &truth3d, &constraints3d);
  ExpectHandSum(truth3d, constraints3d);
  MapOfPoses2d truth2d;
  VectorOfConstraints2d constraints2d;
  testing::RandomPoseGraph(options, &truth2d, &constraints2d);
  ExpectHandSum(truth2d, constraints2d);
}

}  // namespace
}  // namespace cbpgo
