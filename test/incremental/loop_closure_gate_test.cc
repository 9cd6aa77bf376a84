#include "cbpgo/incremental/loop_closure_gate.h"

#include <cmath>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "cbpgo/incremental/arrival_order.h"
#include "cbpgo/incremental/incremental_solver.h"
#include "cbpgo/robust/innovation.h"
#include "cbpgo/robust/relative_pose_covariance.h"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"

namespace cbpgo {
namespace {

testing::RandomGraphOptions Graph(unsigned seed) {
  testing::RandomGraphOptions options;
  options.num_poses = 40;
  options.num_loop_closures = 15;
  options.translation_noise = 0.03;
  options.rotation_noise = 0.01;
  options.seed = seed;
  return options;
}

// At the optimum of a graph, the cycle-space chi2 of a candidate loop
// closure (its cycle conditioned on the basis, loop_closure_gate.h) is the
// vertex-based innovation test of the robust pipeline (the relative pose's
// posterior covariance from H, robust/innovation.h) to first order: equal
// for candidates near their prediction, whatever their information. Without
// the conditioning (no system) it is the looser test of the path's edges
// alone.
template <typename Traits>
void ExpectGateEqualsVertexBasedTest(unsigned seed) {
  constexpr int kDimension = Traits::kDimension;
  using Poses = typename Traits::Poses;
  using Constraints = typename Traits::Constraints;
  using Matrix = typename Traits::Jacobian;
  Poses truth;
  Constraints constraints;
  testing::RandomPoseGraph(Graph(seed), &truth, &constraints);
  IncrementalSolverOptions options;
  options.step_tolerance = options.constraint_tolerance = 1e-9;
  options.relinearization_ratio = 0.0;
  options.predicted_convergence = false;
  IncrementalSolver<kDimension> solver(options);
  std::string error;
  ASSERT_TRUE(solver.AddPose(0, typename Poses::mapped_type(), &error));
  IncrementalSolverSummary summary;
  ASSERT_TRUE(solver.Update(constraints, Poses(), &summary)) << summary.message;
  ASSERT_TRUE(summary.converged()) << summary.FullReport();
  // A last update refactorizes at the optimum: the gate then conditions on
  // N there, as the vertex-based test does on H there.
  ASSERT_TRUE(solver.RebuildCycleBasis(&error)) << error;
  ASSERT_TRUE(solver.Optimize(&summary));

  RelativePoseCovariance<Traits> covariance;
  ASSERT_TRUE(covariance.Compute(solver.constraints(), solver.poses(), 0,
                                 &error))
      << error;
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vertex(0, Graph(seed).num_poses - 1);
  int tested = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int a = vertex(rng);
    const int b = vertex(rng);
    if (a == b) continue;
    // The estimate's relative pose, perturbed by about its own noise.
    const auto estimate = Traits::ToGroup(solver.poses().at(a)).Inverse() *
                          Traits::ToGroup(solver.poses().at(b));
    const auto z = estimate * Traits::Group::Exp(testing::RandomVector<
                                                 Traits::kTangentSize>(
                                  &rng, 0.02, 0.01));
    typename Traits::Constraint c;
    c.id_begin = a;
    c.id_end = b;
    Traits::SetMeasurement(z, &c);
    c.information =
        (trial % 2 == 0 ? 100.0 : 1e4) * Matrix::Identity();
    double chi2 = 0.0;
    ASSERT_TRUE(solver.LoopClosureChiSquare(c, &chi2, &error)) << error;
    const double reference = InnovationChiSquare(
        z, Matrix(c.information.inverse()), estimate,
        covariance.Covariance(a, b));
    SCOPED_TRACE("candidate " + std::to_string(a) + " -> " +
                 std::to_string(b));
    EXPECT_NEAR(chi2, reference, 1e-3 * reference);
    ++tested;
  }
  EXPECT_GE(tested, 8);
}

TEST(LoopClosureGate, EqualsTheVertexBasedInnovationTest2d) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectGateEqualsVertexBasedTest<CycleTraits2d>(seed);
  }
}

TEST(LoopClosureGate, EqualsTheVertexBasedInnovationTest3d) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    ExpectGateEqualsVertexBasedTest<CycleTraits3d>(seed);
  }
}

}  // namespace
}  // namespace cbpgo
