// The robust-loss helpers: the scale convention shared by VB and CB, the
// named losses of the tools, and F_rho = sum_k rho(s_k) against a hand sum.

#include "cbpgo/ceres_adapter/robust_loss.h"

#include <algorithm>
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
       {"huber", "cauchy", "soft_l1", "arctan", "tukey", "geman_mcclure"}) {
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

// Geman-McClure: rho(s) = a^2 s / (a^2 + s); its rho' and rho'' against
// central differences, its bound a^2 and the quarter weight at s = a^2.
TEST(RobustLoss, GemanMcClureIsBoundedWithConsistentDerivatives) {
  const double a = 7.0;
  const GemanMcClureLoss loss(a);
  for (const double s : {0.3, 10.0, 49.0, 1e3, 1e7}) {
    double rho[3], plus[3], minus[3];
    const double h = 1e-4 * s;
    loss.Evaluate(s, rho);
    loss.Evaluate(s + h, plus);
    loss.Evaluate(s - h, minus);
    const double width = 2.0 * h;
    EXPECT_NEAR(rho[0], a * a * s / (a * a + s), 1e-12 * (1.0 + s)) << s;
    EXPECT_NEAR(rho[1], (plus[0] - minus[0]) / width, 1e-6) << s;
    EXPECT_NEAR(rho[2], (plus[1] - minus[1]) / width, 1e-6) << s;
    EXPECT_LT(rho[0], a * a) << s;
  }
  double rho[3];
  loss.Evaluate(a * a, rho);
  EXPECT_DOUBLE_EQ(rho[1], 0.25);
}

TEST(RobustLoss, RejectsUnknownNamesAndBadScales) {
  std::shared_ptr<const ceres::LossFunction> loss;
  std::string error;
  EXPECT_FALSE(MakeLossFunction("bisquare", 1.0, &loss, &error));
  EXPECT_THAT(error, HasSubstr("unknown loss 'bisquare'"));
  EXPECT_THAT(error, HasSubstr(LossFunctionNames()));
  EXPECT_FALSE(MakeLossFunction("bisquare", 0.0, &loss, &error));
  for (const double scale :
       {-1.0, -1e-300, std::numeric_limits<double>::quiet_NaN(),
        std::numeric_limits<double>::infinity()}) {
    error.clear();
    EXPECT_FALSE(MakeLossFunction("huber", scale, &loss, &error)) << scale;
    EXPECT_THAT(error, HasSubstr("positive"));
  }
}

// Scale 0 is the loss's default: the loss then acts at s = a^2 of that a
// (rho'(a^2) = 1/4 for Geman-McClure, 1/2 for Cauchy and Tukey's
// (1 - s/a^2)^2 = 0).
TEST(RobustLoss, ScaleZeroIsTheDefaultScale) {
  EXPECT_EQ(DefaultLossScale("geman_mcclure"), 7.0);
  EXPECT_EQ(DefaultLossScale("tukey"), 7.0);
  EXPECT_EQ(DefaultLossScale("cauchy"), 3.0);
  EXPECT_EQ(DefaultLossScale("bisquare"), 0.0);
  std::shared_ptr<const ceres::LossFunction> loss;
  std::string error;
  double derivative = 0.0;
  ASSERT_TRUE(MakeLossFunction("geman_mcclure", 0.0, &loss, &error)) << error;
  EvaluateLoss(loss.get(), 49.0, &derivative);
  EXPECT_DOUBLE_EQ(derivative, 0.25);
  ASSERT_TRUE(MakeLossFunction("cauchy", 0.0, &loss, &error)) << error;
  EvaluateLoss(loss.get(), 9.0, &derivative);
  EXPECT_DOUBLE_EQ(derivative, 0.5);
  ASSERT_TRUE(MakeLossFunction("tukey", 0.0, &loss, &error)) << error;
  EvaluateLoss(loss.get(), 0.999 * 49.0, &derivative);
  EXPECT_GT(derivative, 0.0);
  EvaluateLoss(loss.get(), 1.001 * 49.0, &derivative);
  EXPECT_EQ(derivative, 0.0);
  ASSERT_TRUE(MakeLossFunction("none", 0.0, &loss, &error)) << error;
  EXPECT_EQ(loss, nullptr);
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

// `check(poses, constraints)` on a noisy random 3D and 2D graph at the truth.
template <typename Check>
void OnNoisyRandomGraphs(const Check& check) {
  testing::RandomGraphOptions options;
  options.translation_noise = 0.3;
  options.rotation_noise = 0.2;
  MapOfPoses truth3d;
  VectorOfConstraints constraints3d;
  testing::RandomPoseGraph(options, &truth3d, &constraints3d);
  check(truth3d, constraints3d);
  MapOfPoses2d truth2d;
  VectorOfConstraints2d constraints2d;
  testing::RandomPoseGraph(options, &truth2d, &constraints2d);
  check(truth2d, constraints2d);
}

TEST(RobustLoss, RobustObjectiveIsTheSumOfLosses) {
  OnNoisyRandomGraphs([](const auto& poses, const auto& constraints) {
    ExpectHandSum(poses, constraints);
  });
}

// Geman-McClure's rho'(s) = a^4 / (a^2 + s)^2 falls below 1/4 exactly where
// s > a^2: RejectedEdges() is that threshold on each edge's own term of f.
template <typename Poses, typename Constraints>
void ExpectRejectedBeyondScale(const Poses& poses,
                               const Constraints& constraints) {
  std::vector<double> terms;
  for (const auto& c : constraints) {
    terms.push_back(Objective(poses, Constraints{c}));
  }
  // a^2 between the two middle terms: about half the edges on either side,
  // none at the threshold itself.
  std::vector<double> sorted = terms;
  std::sort(sorted.begin(), sorted.end());
  const size_t half = sorted.size() / 2;
  ASSERT_LT(sorted[half - 1], sorted[half]);
  const double a2 = 0.5 * (sorted[half - 1] + sorted[half]);
  const GemanMcClureLoss loss(std::sqrt(a2));
  std::vector<int> expected;
  for (size_t k = 0; k < terms.size(); ++k) {
    if (terms[k] > a2) expected.push_back(static_cast<int>(k));
  }
  EXPECT_EQ(expected.size(), terms.size() - half);
  EXPECT_EQ(RejectedEdges(poses, constraints, &loss), expected);
  EXPECT_TRUE(RejectedEdges(poses, constraints, nullptr).empty());
}

TEST(RobustLoss, RejectedEdgesAreThoseBeyondTheQuarterWeight) {
  OnNoisyRandomGraphs([](const auto& poses, const auto& constraints) {
    ExpectRejectedBeyondScale(poses, constraints);
  });
}

}  // namespace
}  // namespace cbpgo
