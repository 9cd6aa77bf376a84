#include "cbpgo/robust/robust_solver.h"

#include <algorithm>

#include "cbpgo/method_choice.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"
#include "test/robust/robust_test_graphs.h"

namespace cbpgo {
namespace {

template <typename Simulated>
Simulated SimulatedGraph(int dimension, unsigned seed, int num_poses = 500,
                         double translation_noise = 0.05) {
  SimulationOptions simulation;
  simulation.dimension = dimension;
  simulation.num_poses = num_poses;
  simulation.cycle_ratio = 0.1;
  simulation.translation_noise = translation_noise;
  simulation.rotation_noise = 0.01;
  simulation.seed = seed;
  Simulated graph;
  std::string error;
  EXPECT_TRUE(Simulate(simulation, &graph, &error)) << error;
  return graph;
}

template <typename Constraints, typename Poses>
double CleanOptimum(const Constraints& clean, Method method) {
  SolverOptions options;
  options.method = method;
  Poses poses;
  SolverSummary summary;
  EXPECT_TRUE(Solve(options, clean, &poses, &summary));
  EXPECT_TRUE(summary.converged()) << summary.FullReport();
  return summary.final_cost;
}

// False loop closures added to a simulated graph are rejected, exactly, and
// the result is the outlier-free optimum; by CB-MCB and by VB.
template <typename Simulated, typename Poses>
void ExpectFalseLoopClosuresRejected(int dimension, Method method) {
  for (unsigned seed : {1u, 2u}) {
    const Simulated clean = SimulatedGraph<Simulated>(dimension, seed);
    auto corrupted = clean.constraints;
    const std::set<int> wrong =
        testing::AppendFalseLoopClosures(20, 500, seed, &corrupted);
    SolverOptions options;
    options.method = method;
    options.robust.enabled = true;
    Poses poses;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, corrupted, &poses, &summary)) << summary.message;
    EXPECT_TRUE(summary.converged()) << summary.FullReport();
    EXPECT_TRUE(summary.robust);
    ASSERT_EQ(summary.edge_decisions.size(), corrupted.size());
    EXPECT_EQ(std::set<int>(summary.rejected_edges.begin(),
                            summary.rejected_edges.end()),
              wrong)
        << "seed " << seed;
    const double f_clean = Objective(poses, clean.constraints);
    const double f_star =
        CleanOptimum<decltype(clean.constraints), Poses>(clean.constraints,
                                                         method);
    EXPECT_NEAR(f_clean / f_star, 1.0, 1e-6) << "seed " << seed;
    for (const int k : wrong) {
      EXPECT_EQ(summary.edge_decisions[k].kind, EdgeDecision::Kind::kRejected);
    }
  }
}

TEST(RobustSolver, RejectsAddedFalseLoopClosures2d) {
  ExpectFalseLoopClosuresRejected<SimulatedGraph2d, MapOfPoses2d>(
      2, Method::kCycleBasedMinimumBasis);
  ExpectFalseLoopClosuresRejected<SimulatedGraph2d, MapOfPoses2d>(
      2, Method::kVertexBased);
}

TEST(RobustSolver, RejectsAddedFalseLoopClosures3d) {
  ExpectFalseLoopClosuresRejected<SimulatedGraph3d, MapOfPoses>(
      3, Method::kCycleBasedMinimumBasis);
  ExpectFalseLoopClosuresRejected<SimulatedGraph3d, MapOfPoses>(
      3, Method::kVertexBased);
}

// Method::kAuto chooses for the graph the robust back end keeps: false loop
// closures push the input's nu / |V| beyond kAutoVertexBasedCycleRatio (VB),
// the kept graph's stays far below it (CB-MCB).
TEST(RobustSolver, AutoChoosesForTheKeptGraph) {
  const auto clean = SimulatedGraph<SimulatedGraph2d>(2, 1);
  auto corrupted = clean.constraints;
  const std::set<int> wrong =
      testing::AppendFalseLoopClosures(700, 500, 1, &corrupted);
  ASSERT_GT(static_cast<double>(corrupted.size() - 500 + 1) / 500,
            kAutoVertexBasedCycleRatio);
  SolverOptions options;
  ASSERT_EQ(options.method, Method::kAuto);
  options.robust.enabled = true;
  MapOfPoses2d poses;
  SolverSummary summary;
  ASSERT_TRUE(Solve(options, corrupted, &poses, &summary)) << summary.message;
  EXPECT_GE(summary.rejected_edges.size(), 0.9 * wrong.size());
  EXPECT_EQ(summary.method, Method::kCycleBasedMinimumBasis)
      << summary.method_reason;
  EXPECT_NE(summary.method_reason.find("<= 1.3"), std::string::npos)
      << summary.method_reason;
}

// Without outliers nothing is rejected, also a true loop closure whose
// stated information is 1e4 times over-confident.
TEST(RobustSolver, KeepsEveryEdgeOfACleanGraph) {
  auto graph = SimulatedGraph<SimulatedGraph2d>(2, 4);
  for (auto& c : graph.constraints) {
    if (std::abs(c.id_end - c.id_begin) != 1) {
      c.information *= 1e4;
      break;
    }
  }
  SolverOptions options;
  options.robust.enabled = true;
  MapOfPoses2d poses;
  SolverSummary summary;
  ASSERT_TRUE(Solve(options, graph.constraints, &poses, &summary));
  EXPECT_TRUE(summary.rejected_edges.empty()) << summary.FullReport();
  const double f_star =
      CleanOptimum<VectorOfConstraints2d, MapOfPoses2d>(
          graph.constraints, Method::kCycleBasedMinimumBasis);
  EXPECT_NEAR(summary.final_cost / f_star, 1.0, 1e-6);
}

// Every information matrix 4 times over-confident (the noise twice its
// stated standard deviation): the tests at the stated information would
// reject true loop closures by the dozen; the pipeline finds the kept
// graph's variance factor beyond kOverconfident, decides again with the
// information divided by it, and keeps every true loop closure, rejecting
// exactly the false ones added. Costs are reported at the stated
// information.
template <typename Simulated, typename Poses>
void ExpectOverConfidentGraphHandled(int dimension) {
  Simulated graph = SimulatedGraph<Simulated>(dimension, 3);
  for (auto& c : graph.constraints) c.information *= 4.0;
  const double f_star = CleanOptimum<decltype(graph.constraints), Poses>(
      graph.constraints, Method::kCycleBasedMinimumBasis);
  for (const int outliers : {0, 20}) {
    auto constraints = graph.constraints;
    const std::set<int> wrong =
        testing::AppendFalseLoopClosures(outliers, 500, 3, &constraints);
    SolverOptions options;
    options.robust.enabled = true;
    Poses poses;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, constraints, &poses, &summary))
        << summary.message;
    EXPECT_EQ(std::set<int>(summary.rejected_edges.begin(),
                            summary.rejected_edges.end()),
              wrong)
        << outliers << " false loop closures\n"
        << summary.FullReport();
    EXPECT_GT(summary.robust_information_scale, 1.5);
    EXPECT_NEAR(summary.final_cost, Objective(poses, constraints),
                1e-9 * summary.final_cost);
    EXPECT_NEAR(Objective(poses, graph.constraints) / f_star, 1.0, 1e-6);
  }
}

TEST(RobustSolver, KeepsTheTrueLoopClosuresOfAnOverConfidentGraph2d) {
  ExpectOverConfidentGraphHandled<SimulatedGraph2d, MapOfPoses2d>(2);
}

TEST(RobustSolver, KeepsTheTrueLoopClosuresOfAnOverConfidentGraph3d) {
  ExpectOverConfidentGraphHandled<SimulatedGraph3d, MapOfPoses>(3);
}

// GPS-like priors (a prior on every 10th pose, rotation information 1e-6)
// are loop closures to the pipeline; their free rotations add nothing to f,
// and the kept graph's variance factor counts them out of its degrees of
// freedom (FreeRotations): counted, the factor was 0.77 for 1.0 and a true
// loop closure was rejected (1.11x f*).
TEST(RobustSolver, KeepsEveryEdgeOfAGraphWithGpsPriors) {
  // cbpgo_simulate's defaults: 1000 poses, noise 0.1 m and 0.01 rad.
  const auto graph = SimulatedGraph<SimulatedGraph3d>(3, 1, 1000, 0.1);
  GpsPriorOptions gps;
  gps.every = 10;
  gps.seed = 2;  // cbpgo_simulate --seed=1 --gps_prior_every=10's
  const VectorOfPosePriors priors = GpsPriors(graph.ground_truth, gps);
  SolverOptions options;
  MapOfPoses optimum;
  SolverSummary plain;
  ASSERT_TRUE(Solve(options, graph.constraints, priors, &optimum, &plain));
  options.robust.enabled = true;
  MapOfPoses poses;
  SolverSummary summary;
  ASSERT_TRUE(Solve(options, graph.constraints, priors, &poses, &summary))
      << summary.message;
  EXPECT_TRUE(summary.rejected_edges.empty()) << summary.FullReport();
  EXPECT_NEAR(summary.final_cost / plain.final_cost, 1.0, 1e-6);
  EXPECT_NEAR(summary.robust_variance_factor, 1.0, 0.15);
}

TEST(RobustSolver, InvalidOptionsAreRejected) {
  const auto graph = SimulatedGraph<SimulatedGraph2d>(2, 1);
  SolverOptions options;
  options.robust.enabled = true;
  options.robust.confidence = 1.0;
  MapOfPoses2d poses;
  SolverSummary summary;
  EXPECT_FALSE(Solve(options, graph.constraints, &poses, &summary));
  EXPECT_NE(summary.message.find("confidence"), std::string::npos);
}

}  // namespace
}  // namespace cbpgo
