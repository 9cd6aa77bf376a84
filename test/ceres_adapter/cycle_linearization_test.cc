#include "cbpgo/ceres_adapter/cycle_linearization.h"

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "Eigen/Dense"
#include "cbpgo/objective.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"

namespace cbpgo {
namespace {

template <typename Traits>
struct Closed;

// The closed forms of Appendix A: A_k = J_r^-1(eta_k) and
// G = J_l^-1(beta) sigma Ad(P(alpha)) (Eq. (8) with its left factor).
template <>
struct Closed<CycleTraits3d> {
  static CycleTraits3d::Jacobian RightJacobianInverse(
      const CycleTraits3d::Tangent& x) {
    return SE3RightJacobianInverse<double>(x);
  }
  static CycleTraits3d::Jacobian LeftJacobianInverse(
      const CycleTraits3d::Tangent& x) {
    return SE3LeftJacobianInverse<double>(x);
  }
  static CycleTraits3d::Tangent Residual(const SE3<double>& t,
                                         const Constraint3d& c) {
    return RelativePoseResidual(t, c);
  }
};

template <>
struct Closed<CycleTraits2d> {
  static CycleTraits2d::Jacobian RightJacobianInverse(
      const CycleTraits2d::Tangent& x) {
    return SE2RightJacobianInverse<double>(x);
  }
  static CycleTraits2d::Jacobian LeftJacobianInverse(
      const CycleTraits2d::Tangent& x) {
    return SE2LeftJacobianInverse<double>(x);
  }
  static CycleTraits2d::Tangent Residual(const SE2<double>& t,
                                         const Constraint2d& c) {
    return RelativePoseResidual(t, c);
  }
};

template <typename Traits>
typename Traits::Group RandomGroup(std::mt19937* rng, double translation,
                                   double rotation) {
  return Traits::Group::Exp(
      testing::RandomVector<Traits::kTangentSize>(rng, translation, rotation));
}

// A ring of `length` edges around vertices 0..length-1 with random edge
// orientations; the relative poses come from random vertex poses (so the
// cycle closes) perturbed by `noise`.
template <typename Traits>
void RandomRing(int length, double noise, std::mt19937* rng,
                mcb::Cycle* cycle,
                std::vector<typename Traits::Group>* relative) {
  using Group = typename Traits::Group;
  std::vector<Group> vertex(length);
  for (int v = 0; v < length; ++v) {
    vertex[v] = RandomGroup<Traits>(rng, 10.0, 3.0);
  }
  std::bernoulli_distribution flip(0.5);
  cycle->clear();
  relative->clear();
  for (int v = 0; v < length; ++v) {
    const int next = (v + 1) % length;
    const bool forward = flip(*rng);
    // Edge v goes v -> next if forward, next -> v otherwise.
    const Group t = forward ? vertex[v].Inverse() * vertex[next]
                            : vertex[next].Inverse() * vertex[v];
    relative->push_back(t * RandomGroup<Traits>(rng, noise, noise));
    cycle->push_back(mcb::OrientedEdge{v, forward ? 1 : -1});
  }
}

// Log of the cycle product with edge `edge` perturbed on the right.
template <typename Traits>
typename Traits::Tangent PerturbedCycleLog(
    const mcb::Cycle& cycle, std::vector<typename Traits::Group> relative,
    int edge, const typename Traits::Tangent& delta) {
  relative[edge] = relative[edge] * Traits::Group::Exp(delta);
  return CycleProduct(cycle, relative).Log();
}

template <typename Traits>
void CheckCycle(const mcb::Cycle& cycle,
                const std::vector<typename Traits::Group>& relative,
                double tolerance) {
  constexpr int kDim = Traits::kTangentSize;
  using Group = typename Traits::Group;
  using Tangent = typename Traits::Tangent;
  using Jacobian = typename Traits::Jacobian;
  Tangent beta;
  std::vector<Jacobian, Eigen::aligned_allocator<Jacobian>> blocks;
  ASSERT_TRUE(LinearizeCycle<Traits>(cycle, relative, &beta, &blocks));
  ASSERT_EQ(blocks.size(), cycle.size());
  const Tangent expected_beta = CycleProduct(cycle, relative).Log();
  EXPECT_LT((beta - expected_beta).norm(), 1e-9 * (1 + expected_beta.norm()));

  Group prefix;
  const double h = 1e-6;
  for (size_t e = 0; e < cycle.size(); ++e) {
    const Group& t = relative[cycle[e].edge];
    const int sigma = cycle[e].direction;
    const Group p_alpha = sigma > 0 ? prefix * t : prefix;
    const Jacobian closed = Closed<Traits>::LeftJacobianInverse(beta) *
                            (static_cast<double>(sigma) * p_alpha.Adjoint());
    EXPECT_LT((blocks[e] - closed).norm(), tolerance * (1 + closed.norm()))
        << "entry " << e << "\n"
        << blocks[e] << "\nclosed form\n"
        << closed;
    Jacobian numeric;
    for (int c = 0; c < kDim; ++c) {
      const Tangent d = h * Tangent::Unit(c);
      numeric.col(c) = (PerturbedCycleLog<Traits>(cycle, relative,
                                                   cycle[e].edge, d) -
                        PerturbedCycleLog<Traits>(cycle, relative,
                                                   cycle[e].edge, -d)) /
                       (2 * h);
    }
    EXPECT_LT((blocks[e] - numeric).norm(), 1e-5 * (1 + numeric.norm()))
        << "entry " << e;
    prefix = prefix * Oriented(t, sigma);
  }
}

template <typename Traits>
void CheckRings(int length, double noise, int repetitions) {
  std::mt19937 rng(length * 1000 + repetitions);
  for (int r = 0; r < repetitions; ++r) {
    mcb::Cycle cycle;
    std::vector<typename Traits::Group> relative;
    RandomRing<Traits>(length, noise, &rng, &cycle, &relative);
    SCOPED_TRACE("ring " + std::to_string(r));
    CheckCycle<Traits>(cycle, relative, 1e-7);
  }
}

TEST(LinearizeCycle, ShortCycles3d) { CheckRings<CycleTraits3d>(3, 0.3, 20); }
TEST(LinearizeCycle, ShortCycles2d) { CheckRings<CycleTraits2d>(3, 0.3, 20); }
TEST(LinearizeCycle, NearlyClosedCycles3d) {
  CheckRings<CycleTraits3d>(12, 1e-8, 5);
}
TEST(LinearizeCycle, NearlyClosedCycles2d) {
  CheckRings<CycleTraits2d>(12, 1e-8, 5);
}
TEST(LinearizeCycle, LongCycle3d) { CheckRings<CycleTraits3d>(200, 0.003, 1); }
TEST(LinearizeCycle, LongCycle2d) { CheckRings<CycleTraits2d>(200, 0.003, 1); }

TEST(LinearizeCycle, ExactlyClosedCycleHasZeroResidual) {
  std::mt19937 rng(3);
  mcb::Cycle cycle;
  std::vector<SE3<double>> relative;
  RandomRing<CycleTraits3d>(6, 0.0, &rng, &cycle, &relative);
  CheckCycle<CycleTraits3d>(cycle, relative, 1e-7);
  CycleTraits3d::Tangent beta;
  std::vector<CycleTraits3d::Jacobian,
              Eigen::aligned_allocator<CycleTraits3d::Jacobian>>
      blocks;
  ASSERT_TRUE(LinearizeCycle<CycleTraits3d>(cycle, relative, &beta, &blocks));
  EXPECT_LT(beta.norm(), 1e-9);
}

// Hard points: edges rotating by nearly pi, and very large translations.
TEST(LinearizeCycle, NearPiRotationsAndLargeTranslations) {
  const double near_pi = M_PI - 1e-6;
  for (const double translation : {1.0, 1e3}) {
    CycleTraits3d::Tangent a, b;
    a << translation, -2 * translation, 0.5 * translation,
        near_pi * Eigen::Vector3d(1, 2, 3).normalized();
    b << -translation, 0.0, 3 * translation,
        near_pi * Eigen::Vector3d(-2, 0, 1).normalized();
    const SE3<double> ta = SE3<double>::Exp(a);
    const SE3<double> tb = SE3<double>::Exp(b);
    std::mt19937 rng(17);
    const SE3<double> noise = RandomGroup<CycleTraits3d>(&rng, 1e-3, 1e-3);
    // C = A B (A B E)^-1 = E^-1.
    const std::vector<SE3<double>> relative = {ta, tb, ta * tb * noise};
    SCOPED_TRACE("translation " + std::to_string(translation));
    CheckCycle<CycleTraits3d>({{0, 1}, {1, 1}, {2, -1}}, relative, 1e-7);

    CycleTraits2d::Tangent a2(translation, -translation, near_pi);
    CycleTraits2d::Tangent b2(2 * translation, 0.0, -near_pi);
    const SE2<double> sa = SE2<double>::Exp(a2);
    const SE2<double> sb = SE2<double>::Exp(b2);
    const std::vector<SE2<double>> relative2 = {
        sa, sb, sa * sb * RandomGroup<CycleTraits2d>(&rng, 1e-3, 1e-3)};
    CheckCycle<CycleTraits2d>({{0, 1}, {1, 1}, {2, -1}}, relative2, 1e-7);
  }
}

TEST(LinearizeCycle, ParallelEdgesAndSelfLoop) {
  // Two parallel edges 0 -> 1 (a 2-cycle walked forward then backward) and
  // a self-loop (a 1-cycle).
  std::mt19937 rng(5);
  std::vector<SE2<double>> relative = {
      RandomGroup<CycleTraits2d>(&rng, 1.0, 0.5),
      RandomGroup<CycleTraits2d>(&rng, 1.0, 0.5),
      RandomGroup<CycleTraits2d>(&rng, 0.1, 0.1)};
  CheckCycle<CycleTraits2d>({{0, 1}, {1, -1}}, relative, 1e-7);
  CheckCycle<CycleTraits2d>({{2, 1}}, relative, 1e-7);
}

template <typename Traits, typename Constraint>
void CheckEdge(const Constraint& constraint,
               const typename Traits::Group& relative_pose) {
  using Tangent = typename Traits::Tangent;
  using Jacobian = typename Traits::Jacobian;
  std::string error;
  const auto edge = EdgeLinearization<Traits>::Create(
      Traits::Measurement(constraint), constraint.information, &error);
  ASSERT_NE(edge, nullptr) << error;
  Tangent r;
  Jacobian j;
  ASSERT_TRUE(edge->Linearize(relative_pose, &r, &j));
  // Residual() is the cost function's r without Ceres.
  Tangent plain;
  ASSERT_TRUE(edge->Residual(relative_pose, &plain));
  EXPECT_LT((plain - r).norm(), 1e-12 * (1 + r.norm()));
  // ||r||^2 is the edge's term of Eq. (4), with the full information matrix.
  const Tangent eta = Closed<Traits>::Residual(relative_pose, constraint);
  EXPECT_NEAR(r.squaredNorm(), eta.dot(constraint.information * eta),
              1e-9 * (1 + r.squaredNorm()));
  // J = S J_r^-1(eta): then J^T J = A^T Omega A.
  const Jacobian a = Closed<Traits>::RightJacobianInverse(eta);
  const Jacobian expected = a.transpose() * constraint.information * a;
  EXPECT_LT((j.transpose() * j - expected).norm(), 1e-8 * expected.norm());
  // And J against central differences of r(T Exp(d)).
  const double h = 1e-6;
  Jacobian numeric;
  for (int c = 0; c < Traits::kTangentSize; ++c) {
    const Tangent d = h * Tangent::Unit(c);
    Tangent plus, minus;
    Jacobian unused;
    ASSERT_TRUE(edge->Linearize(relative_pose * Traits::Group::Exp(d), &plus,
                                &unused));
    ASSERT_TRUE(edge->Linearize(relative_pose * Traits::Group::Exp(-d),
                                &minus, &unused));
    numeric.col(c) = (plus - minus) / (2 * h);
  }
  EXPECT_LT((j - numeric).norm(), 1e-6 * (1 + j.norm()));
}

TEST(EdgeLinearization, MatchesClosedFormAndDifferences) {
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    Constraint3d c3;
    c3.t_be = ToPose3d(RandomGroup<CycleTraits3d>(&rng, 5.0, 1.0));
    c3.information = testing::RandomInformation<6>(&rng);
    // Residuals from tiny (1e-8) to large.
    const double scale = trial == 0 ? 1e-8 : 0.3 * trial;
    CheckEdge<CycleTraits3d>(c3, MeasurementSE3(c3) *
                                     RandomGroup<CycleTraits3d>(&rng, scale,
                                                                scale));
    Constraint2d c2;
    const Pose2d z = ToPose2d(RandomGroup<CycleTraits2d>(&rng, 5.0, 1.0));
    c2.x = z.x;
    c2.y = z.y;
    c2.yaw_radians = z.yaw_radians;
    c2.information = testing::RandomInformation<3>(&rng);
    CheckEdge<CycleTraits2d>(c2, MeasurementSE2(c2) *
                                     RandomGroup<CycleTraits2d>(&rng, scale,
                                                                scale));
  }
}

TEST(EdgeLinearization, RejectsIndefiniteInformation) {
  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  information(2, 2) = -1.0;
  std::string error;
  EXPECT_EQ(EdgeLinearization<CycleTraits2d>::Create(SE2<double>(),
                                                     information, &error),
            nullptr);
  EXPECT_NE(error.find("positive definite"), std::string::npos);
}

}  // namespace
}  // namespace cbpgo
