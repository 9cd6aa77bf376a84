#include "cbpgo/ceres_adapter/pose_graph_cost_functions.h"

#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "cbpgo/objective.h"
#include "ceres/gradient_checker.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

constexpr double kPi = 3.14159265358979323846;
// Probes `cost` at `parameters` with ceres::GradientChecker and expects the
// autodiff tangent Jacobians (through the manifolds' PlusJacobian) to match
// numeric differentiation, in norm: |J - J_numeric| <= 1e-7 (1 + |J_numeric|).
// Probe()'s own verdict is entry-wise relative and so fails on entries of
// ~1e-17 against 0 (identity) or ~1e-8 with 1e-14 of noise (1e-8 rotations),
// and on residuals that differ in the last bits with and without Jacobians
// (Eigen's vectorized double path sums in another order than the Jet path);
// those are not errors.
void ExpectGradientsCheck(const ceres::CostFunction& cost,
                          const std::vector<const ceres::Manifold*>& manifolds,
                          double const* const* parameters,
                          ceres::GradientChecker::ProbeResults* results) {
  // GradientChecker differentiates with Ridders' method, whose first step is
  // 2^5 times ridders_relative_initial_step_size (default 1e-2) relative: it
  // would cross the cut of Log at pi from the test points 1e-3 below it.
  ceres::NumericDiffOptions options;
  options.ridders_relative_initial_step_size = 1e-6;
  ceres::GradientChecker checker(&cost, &manifolds, options);
  checker.Probe(parameters, 1e-7, results);
  ASSERT_TRUE(results->return_value);
  ASSERT_EQ(results->local_jacobians.size(), manifolds.size());
  ASSERT_EQ(results->local_numeric_jacobians.size(), manifolds.size());
  for (size_t k = 0; k < manifolds.size(); ++k) {
    const ceres::Matrix& numeric = results->local_numeric_jacobians[k];
    EXPECT_LT((results->local_jacobians[k] - numeric).norm(),
              1e-7 * (1.0 + numeric.norm()))
        << "block " << k << "\n"
        << results->error_log;
  }
}

Vector6d Tangent(const Eigen::Vector3d& rho, const Eigen::Vector3d& phi) {
  Vector6d xi;
  xi << rho, phi;
  return xi;
}

Vector7d Ambient(const SE3<double>& g) {
  Vector7d x;
  SE3Manifold::FromGroup(g, x.data());
  return x;
}

Eigen::Vector3d Ambient(const SE2<double>& g) {
  Eigen::Vector3d x;
  SE2Manifold::FromGroup(g, x.data());
  return x;
}

template <int N>
Eigen::Matrix<double, N, N> RandomInformation(std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N * N; ++i) a.data()[i] = normal(*rng);
  return a * a.transpose() + 0.5 * Eigen::Matrix<double, N, N>::Identity();
}

// Errors e (the argument of Log) at the hard points: identity (a noise-free
// edge), 1e-8, near pi, a large translation, and generic.
std::vector<SE3<double>> HardErrors3d() {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.2, 0.5, -0.8).normalized();
  const Eigen::Vector3d rho(0.3, -0.2, 0.1);
  return {
      SE3<double>(),
      SE3<double>::Exp(Tangent(rho, 1e-8 * axis)),
      SE3<double>::Exp(Tangent(Eigen::Vector3d::Zero(), 1e-5 * axis)),
      SE3<double>::Exp(Tangent(rho, (kPi - 1e-3) * axis)),
      SE3<double>::Exp(Tangent(Eigen::Vector3d(1e3, -2e3, 5e2), 0.2 * axis)),
      SE3<double>::Exp(Tangent(rho, 1.3 * axis))};
}

std::vector<SE2<double>> HardErrors2d() {
  return {SE2<double>(),
          SE2<double>(1e-8, Eigen::Vector2d(0.3, -0.2)),
          SE2<double>(kPi - 1e-3, Eigen::Vector2d(0.3, -0.2)),
          SE2<double>(-kPi + 1e-3, Eigen::Vector2d(-1.0, 0.5)),
          SE2<double>(0.4, Eigen::Vector2d(1e3, -2e3)),
          SE2<double>(-1.3, Eigen::Vector2d(2.0, 1.0))};
}

// ---------------------------------------------------------------------------
// SqrtInformation.

TEST(SqrtInformationTest, WeightedNormEqualsMahalanobisForNonDiagonalOmega) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Matrix6d omega = RandomInformation<6>(&rng);
    ASSERT_GT((omega - Matrix6d(omega.diagonal().asDiagonal())).norm(), 0.1);
    Matrix6d s;
    ASSERT_TRUE(SqrtInformation(omega, &s));
    EXPECT_LT((s.transpose() * s - omega).norm(), 1e-12 * omega.norm());
    const Vector6d r = Vector6d::Random();
    const double mahalanobis = r.dot(omega * r);
    EXPECT_NEAR((s * r).squaredNorm(), mahalanobis, 1e-12 * mahalanobis);
    // The stock examples' L weights a different quadratic form.
    const Matrix6d l = omega.llt().matrixL();
    EXPECT_GT(std::abs((l * r).squaredNorm() - mahalanobis),
              1e-6 * mahalanobis);
  }
  const Eigen::Matrix3d omega2 = RandomInformation<3>(&rng);
  Eigen::Matrix3d s2;
  ASSERT_TRUE(SqrtInformation(omega2, &s2));
  EXPECT_LT((s2.transpose() * s2 - omega2).norm(), 1e-13 * omega2.norm());
}

TEST(SqrtInformationTest, RejectsMatricesThatAreNotSymmetricPositiveDefinite) {
  Eigen::Matrix3d s;
  Eigen::Matrix3d omega = Eigen::Matrix3d::Identity();
  omega(0, 1) = 0.5;  // not symmetric
  EXPECT_FALSE(SqrtInformation(omega, &s));
  omega = Eigen::Vector3d(1.0, -1.0, 2.0).asDiagonal();  // indefinite
  EXPECT_FALSE(SqrtInformation(omega, &s));
  omega = Eigen::Vector3d(1.0, 0.0, 2.0).asDiagonal();  // singular
  EXPECT_FALSE(SqrtInformation(omega, &s));
  EXPECT_FALSE(SqrtInformation(Eigen::Matrix3d::Zero().eval(), &s));
  omega = Eigen::Matrix3d::Identity();
  omega(2, 2) = std::nan("");
  EXPECT_FALSE(SqrtInformation(omega, &s));
  // Asymmetry at rounding level is accepted and symmetrized.
  omega = Eigen::Matrix3d::Identity();
  omega(0, 1) = 1e-14;
  EXPECT_TRUE(SqrtInformation(omega, &s));
}

// ---------------------------------------------------------------------------
// Vertex-based terms.

TEST(PoseGraph3dErrorTermTest, CostIsHalfTheObjectiveAndGradientsCheck) {
  std::mt19937 rng(2);
  const SE3Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold, &manifold};
  for (const SE3<double>& error : HardErrors3d()) {
    SCOPED_TRACE(::testing::Message() << "error " << error.Log().transpose());
    const SE3<double> t_a(Eigen::Quaterniond::UnitRandom(),
                          10.0 * Eigen::Vector3d::Random());
    const SE3<double> z(Eigen::Quaterniond::UnitRandom(),
                        Eigen::Vector3d::Random());
    // T_b such that Z^-1 T_a^-1 T_b = error.
    const SE3<double> t_b = t_a * z * error;
    Constraint3d c;
    c.t_be = ToPose3d(z);
    c.information = RandomInformation<6>(&rng);
    Matrix6d s;
    ASSERT_TRUE(SqrtInformation(c.information, &s));
    std::unique_ptr<ceres::CostFunction> cost(
        PoseGraph3dErrorTerm::Create(c.t_be, s));

    Vector7d a = Ambient(t_a);
    Vector7d b = Ambient(t_b);
    const double* parameters[2] = {a.data(), b.data()};
    Vector6d residual;
    ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
    const MapOfPoses poses = {{0, ToPose3d(t_a)}, {1, ToPose3d(t_b)}};
    c.id_begin = 0;
    c.id_end = 1;
    const double f = Objective(poses, {c});
    EXPECT_NEAR(residual.squaredNorm(), f, 1e-9 * (1.0 + f));

    ceres::GradientChecker::ProbeResults results;
    ExpectGradientsCheck(*cost, manifolds, parameters, &results);
    // The tangent Jacobians in closed form: d r / d xi_b = S J_r^-1(e),
    // d r / d xi_a = -S J_r^-1(e) Ad(T_b^-1 T_a).
    const Vector6d e = error.Log();
    const Matrix6d d_b = s * SE3RightJacobianInverse(e);
    const Matrix6d d_a = -d_b * (t_b.Inverse() * t_a).Adjoint();
    const double scale = 1.0 + d_a.norm();
    EXPECT_LT((results.local_jacobians[0] - d_a).norm(), 1e-8 * scale);
    EXPECT_LT((results.local_jacobians[1] - d_b).norm(), 1e-8 * scale);
  }
}

TEST(PoseGraph2dErrorTermTest, CostIsHalfTheObjectiveAndGradientsCheck) {
  std::mt19937 rng(3);
  const SE2Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold, &manifold};
  for (const SE2<double>& error : HardErrors2d()) {
    SCOPED_TRACE(::testing::Message() << "error " << error.Log().transpose());
    const SE2<double> t_a(2.0, Eigen::Vector2d(5.0, -3.0));
    const SE2<double> z(-0.7, Eigen::Vector2d(1.0, 0.4));
    const SE2<double> t_b = t_a * z * error;
    Constraint2d c;
    c.x = z.translation().x();
    c.y = z.translation().y();
    c.yaw_radians = z.theta();
    c.information = RandomInformation<3>(&rng);
    Eigen::Matrix3d s;
    ASSERT_TRUE(SqrtInformation(c.information, &s));
    std::unique_ptr<ceres::CostFunction> cost(
        PoseGraph2dErrorTerm::Create(Pose2d{c.x, c.y, c.yaw_radians}, s));
    Eigen::Vector3d a = Ambient(t_a);
    Eigen::Vector3d b = Ambient(t_b);
    const double* parameters[2] = {a.data(), b.data()};
    Eigen::Vector3d residual;
    ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
    const MapOfPoses2d poses = {{0, ToPose2d(t_a)}, {1, ToPose2d(t_b)}};
    c.id_begin = 0;
    c.id_end = 1;
    const double f = Objective(poses, {c});
    EXPECT_NEAR(residual.squaredNorm(), f, 1e-9 * (1.0 + f));

    ceres::GradientChecker::ProbeResults results;
    ExpectGradientsCheck(*cost, manifolds, parameters, &results);
    const Eigen::Matrix3d d_b = s * SE2RightJacobianInverse(error.Log());
    const Eigen::Matrix3d d_a = -d_b * (t_b.Inverse() * t_a).Adjoint();
    EXPECT_LT((results.local_jacobians[0] - d_a).norm(),
              1e-8 * (1 + d_a.norm()));
    EXPECT_LT((results.local_jacobians[1] - d_b).norm(),
              1e-8 * (1 + d_a.norm()));
  }
}

// ---------------------------------------------------------------------------
// Cycle-based terms.

TEST(RelativePose3dErrorTermTest, ResidualAndTangentJacobian) {
  std::mt19937 rng(4);
  const SE3Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold};
  const SE3<double> z(Eigen::Quaterniond(0.3, -0.1, 0.9, 0.2),
                      Eigen::Vector3d(1.0, 2.0, -1.0));
  const Matrix6d omega = RandomInformation<6>(&rng);
  Matrix6d s;
  ASSERT_TRUE(SqrtInformation(omega, &s));
  std::unique_ptr<ceres::CostFunction> cost(
      RelativePose3dErrorTerm::Create(z, s));
  for (const SE3<double>& error : HardErrors3d()) {
    SCOPED_TRACE(::testing::Message() << "error " << error.Log().transpose());
    Vector7d x = Ambient(z * error);
    Vector6d residual;
    Eigen::MatrixXd jacobian;
    ASSERT_TRUE(
        TangentJacobian(*cost, manifold, x.data(), residual.data(), &jacobian));
    const Vector6d eta = error.Log();
    EXPECT_LT((residual - s * eta).norm(), 1e-9 * (1.0 + eta.norm()));
    // Appendix A-A: d eta / d xi = J_r^-1(eta).
    const Matrix6d expected = s * SE3RightJacobianInverse(eta);
    EXPECT_LT((jacobian - expected).norm(), 1e-9 * (1.0 + expected.norm()));

    ceres::GradientChecker::ProbeResults results;
    const double* parameters[1] = {x.data()};
    ExpectGradientsCheck(*cost, manifolds, parameters, &results);
  }
}

TEST(RelativePose2dErrorTermTest, ResidualAndTangentJacobian) {
  std::mt19937 rng(5);
  const SE2Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold};
  const SE2<double> z(2.9, Eigen::Vector2d(1.0, 2.0));
  Eigen::Matrix3d s;
  ASSERT_TRUE(SqrtInformation(RandomInformation<3>(&rng), &s));
  std::unique_ptr<ceres::CostFunction> cost(
      RelativePose2dErrorTerm::Create(z, s));
  for (const SE2<double>& error : HardErrors2d()) {
    SCOPED_TRACE(::testing::Message() << "error " << error.Log().transpose());
    Eigen::Vector3d x = Ambient(z * error);
    Eigen::Vector3d residual;
    Eigen::MatrixXd jacobian;
    ASSERT_TRUE(
        TangentJacobian(*cost, manifold, x.data(), residual.data(), &jacobian));
    const Eigen::Vector3d eta = error.Log();
    EXPECT_LT((residual - s * eta).norm(), 1e-9 * (1.0 + eta.norm()));
    const Eigen::Matrix3d expected = s * SE2RightJacobianInverse(eta);
    EXPECT_LT((jacobian - expected).norm(), 1e-9 * (1.0 + expected.norm()));
    ceres::GradientChecker::ProbeResults results;
    const double* parameters[1] = {x.data()};
    ExpectGradientsCheck(*cost, manifolds, parameters, &results);
  }
}

// ---------------------------------------------------------------------------
// Vertex-based priors: S Log(Z^-1 T_i), the residual of objective.h.

TEST(PosePrior3dErrorTermTest, CostIsHalfThePriorTermAndGradientsCheck) {
  std::mt19937 rng(6);
  const SE3Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold};
  PosePrior3d prior;
  prior.id = 7;
  prior.t_w.q = Eigen::Quaterniond(0.2, 0.7, -0.4, 0.5).normalized();
  prior.t_w.p = Eigen::Vector3d(-3.0, 40.0, 2.0);
  prior.information = RandomInformation<6>(&rng);
  Matrix6d s;
  ASSERT_TRUE(SqrtInformation(prior.information, &s));
  std::unique_ptr<ceres::CostFunction> cost(
      PosePrior3dErrorTerm::Create(MeasurementSE3(prior), s));
  for (const SE3<double>& error : HardErrors3d()) {
    SCOPED_TRACE(::testing::Message() << "error " << error.Log().transpose());
    const Pose3d pose = ToPose3d(MeasurementSE3(prior) * error);
    Vector7d x = Ambient(ToSE3(pose));
    const double* parameters[1] = {x.data()};
    Vector6d residual;
    ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
    const Vector6d r = PriorResidual(pose, prior);
    const double term = r.dot(prior.information * r);
    EXPECT_NEAR(residual.squaredNorm(), term, 1e-9 * (1.0 + term));
    ceres::GradientChecker::ProbeResults results;
    ExpectGradientsCheck(*cost, manifolds, parameters, &results);
  }
}

TEST(PosePrior2dErrorTermTest, CostIsHalfThePriorTermAndGradientsCheck) {
  std::mt19937 rng(7);
  const SE2Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold};
  PosePrior2d prior;
  prior.id = 3;
  prior.x = 12.0;
  prior.y = -5.0;
  prior.yaw_radians = -2.8;
  prior.information = RandomInformation<3>(&rng);
  Eigen::Matrix3d s;
  ASSERT_TRUE(SqrtInformation(prior.information, &s));
  std::unique_ptr<ceres::CostFunction> cost(
      PosePrior2dErrorTerm::Create(MeasurementSE2(prior), s));
  for (const SE2<double>& error : HardErrors2d()) {
    SCOPED_TRACE(::testing::Message() << "error " << error.Log().transpose());
    const Pose2d pose = ToPose2d(MeasurementSE2(prior) * error);
    Eigen::Vector3d x = Ambient(ToSE2(pose));
    const double* parameters[1] = {x.data()};
    Eigen::Vector3d residual;
    ASSERT_TRUE(cost->Evaluate(parameters, residual.data(), nullptr));
    const Eigen::Vector3d r = PriorResidual(pose, prior);
    const double term = r.dot(prior.information * r);
    EXPECT_NEAR(residual.squaredNorm(), term, 1e-9 * (1.0 + term));
    ceres::GradientChecker::ProbeResults results;
    ExpectGradientsCheck(*cost, manifolds, parameters, &results);
  }
}

// The block of the linearized cycle (Appendix A-B, Eq. (8)): for
// C = prefix T^s suffix with beta = Log(C), d Log(C) / d xi =
// s J_l^-1(beta) Ad(P), P = prefix T for s = +1 and P = prefix for s = -1.
TEST(CycleEdge3dTermTest, TangentJacobianIsTheLinearizedCycleBlock) {
  const SE3Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold};
  const SE3<double> t(Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2),
                      Eigen::Vector3d(2.0, -1.0, 0.5));
  for (int direction : {1, -1}) {
    for (const SE3<double>& beta_target : HardErrors3d()) {
      SCOPED_TRACE(::testing::Message()
                   << "beta " << beta_target.Log().transpose());
      // Choose prefix and suffix so that the cycle closes to beta_target.
      const SE3<double> prefix(Eigen::Quaterniond(0.5, -0.5, 0.1, 0.7),
                               Eigen::Vector3d(-3.0, 1.0, 4.0));
      const SE3<double> t_s = direction == 1 ? t : t.Inverse();
      const SE3<double> suffix = (prefix * t_s).Inverse() * beta_target;
      std::unique_ptr<ceres::CostFunction> cost(
          CycleEdge3dTerm::Create(prefix, suffix, direction));
      Vector7d x = Ambient(t);
      Vector6d residual;
      Eigen::MatrixXd jacobian;
      ASSERT_TRUE(TangentJacobian(*cost, manifold, x.data(), residual.data(),
                                  &jacobian));
      const Vector6d beta = beta_target.Log();
      EXPECT_LT((residual - beta).norm(), 1e-9 * (1.0 + beta.norm()));
      const SE3<double> p = direction == 1 ? prefix * t : prefix;
      const Matrix6d expected =
          direction * SE3LeftJacobianInverse(beta) * p.Adjoint();
      EXPECT_LT((jacobian - expected).norm(), 1e-9 * (1.0 + expected.norm()))
          << "direction " << direction;

      ceres::GradientChecker::ProbeResults results;
      const double* parameters[1] = {x.data()};
      ExpectGradientsCheck(*cost, manifolds, parameters, &results);
    }
  }
}

TEST(CycleEdge2dTermTest, TangentJacobianIsTheLinearizedCycleBlock) {
  const SE2Manifold manifold;
  const std::vector<const ceres::Manifold*> manifolds = {&manifold};
  const SE2<double> t(1.2, Eigen::Vector2d(2.0, -1.0));
  for (int direction : {1, -1}) {
    for (const SE2<double>& beta_target : HardErrors2d()) {
      SCOPED_TRACE(::testing::Message()
                   << "beta " << beta_target.Log().transpose());
      const SE2<double> prefix(-2.5, Eigen::Vector2d(-3.0, 1.0));
      const SE2<double> t_s = direction == 1 ? t : t.Inverse();
      const SE2<double> suffix = (prefix * t_s).Inverse() * beta_target;
      std::unique_ptr<ceres::CostFunction> cost(
          CycleEdge2dTerm::Create(prefix, suffix, direction));
      Eigen::Vector3d x = Ambient(t);
      Eigen::Vector3d residual;
      Eigen::MatrixXd jacobian;
      ASSERT_TRUE(TangentJacobian(*cost, manifold, x.data(), residual.data(),
                                  &jacobian));
      const Eigen::Vector3d beta = beta_target.Log();
      EXPECT_LT((residual - beta).norm(), 1e-9 * (1.0 + beta.norm()));
      const SE2<double> p = direction == 1 ? prefix * t : prefix;
      const Eigen::Matrix3d expected =
          direction * SE2LeftJacobianInverse(beta) * p.Adjoint();
      EXPECT_LT((jacobian - expected).norm(), 1e-9 * (1.0 + expected.norm()))
          << "direction " << direction;
      ceres::GradientChecker::ProbeResults results;
      const double* parameters[1] = {x.data()};
      ExpectGradientsCheck(*cost, manifolds, parameters, &results);
    }
  }
}

}  // namespace
}  // namespace cbpgo
