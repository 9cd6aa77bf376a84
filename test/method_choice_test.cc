#include "cbpgo/method_choice.h"

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "cbpgo/rotation_noise_estimate.h"
#include "cbpgo/simulation.h"
#include "gtest/gtest.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

TEST(ChooseMethod, CycleSpaceSmallerThanThePosesGivesCb) {
  // kitti_00: nu = 137 of 4541 poses.
  const MethodChoice choice =
      ChooseMethod(4541, 4677, Initialization::kDefault, 0.0);
  EXPECT_EQ(choice.method, Method::kCycleBasedMinimumBasis);
  EXPECT_EQ(choice.initialization, Initialization::kDefault);
  EXPECT_NE(choice.reason.find("nu / |V| = 137 / 4541"), std::string::npos)
      << choice.reason;
}

TEST(ChooseMethod, CycleSpaceLargerThanThePosesGivesVbFromChordal) {
  // smallGrid3D: nu = 173 of 125 poses.
  MethodChoice choice = ChooseMethod(125, 297, Initialization::kDefault, 0.0);
  EXPECT_EQ(choice.method, Method::kVertexBased);
  EXPECT_EQ(choice.initialization, Initialization::kChordal);
  EXPECT_EQ(choice.reason.rfind("vb: ", 0), 0u) << choice.reason;
  // 'measurements' is CB's only; an explicit VB initialization is kept.
  EXPECT_EQ(ChooseMethod(125, 297, Initialization::kMeasurements, 0.0)
                .initialization,
            Initialization::kChordal);
  EXPECT_EQ(ChooseMethod(125, 297, Initialization::kOdometry, 0.0).initialization,
            Initialization::kOdometry);
}

TEST(ChooseMethod, BoundaryIsTheDocumentedRatio) {
  // nu = 1.3 |V| exactly stays CB; one more edge is VB.
  EXPECT_EQ(ChooseMethod(100, 229, Initialization::kDefault, 0.0).method,
            Method::kCycleBasedMinimumBasis);
  EXPECT_EQ(ChooseMethod(100, 230, Initialization::kDefault, 0.0).method,
            Method::kVertexBased);
}

TEST(ChooseMethod, NoisyRotationsAddTheChordalStartToCbOnly) {
  const double noisy = 2 * kAutoTwoStartRotationNoise;
  MethodChoice choice =
      ChooseMethod(4541, 4677, Initialization::kDefault, noisy);
  EXPECT_EQ(choice.method, Method::kCycleBasedMinimumBasis);
  EXPECT_EQ(choice.initialization, Initialization::kDefault);
  EXPECT_TRUE(choice.also_from_chordal);
  EXPECT_NE(choice.reason.find("from the chordal relaxation"),
            std::string::npos)
      << choice.reason;
  EXPECT_TRUE(ChooseMethod(4541, 4677, Initialization::kMeasurements, noisy)
                  .also_from_chordal);
  // At the threshold, one start; an explicit other start is kept alone.
  EXPECT_FALSE(ChooseMethod(4541, 4677, Initialization::kDefault,
                            kAutoTwoStartRotationNoise)
                   .also_from_chordal);
  EXPECT_FALSE(ChooseMethod(4541, 4677, Initialization::kChordal, noisy)
                   .also_from_chordal);
  EXPECT_FALSE(ChooseMethod(4541, 4677, Initialization::kOdometry, noisy)
                   .also_from_chordal);
  // VB already starts from the chordal relaxation.
  choice = ChooseMethod(125, 297, Initialization::kDefault, noisy);
  EXPECT_EQ(choice.method, Method::kVertexBased);
  EXPECT_FALSE(choice.also_from_chordal);
}

template <typename Graph>
void ExpectAutoAsChosen(const Graph& graph, Method expected) {
  SolverOptions options;
  options.method = Method::kAuto;
  SolverSummary automatic;
  typename std::decay_t<decltype(graph.poses)> poses;
  ASSERT_TRUE(Solve(options, graph.constraints, &poses, &automatic))
      << automatic.message;
  EXPECT_EQ(automatic.method, expected);
  EXPECT_FALSE(automatic.method_reason.empty());
  // The whole reason on its row (it is longer than any fixed buffer), the
  // next row on a line of its own.
  EXPECT_NE(automatic.FullReport().find("Chosen by --method=auto           " +
                                        automatic.method_reason +
                                        "\nInitialization "),
            std::string::npos)
      << automatic.FullReport();
  // The same run as the chosen method and initialization asked for directly.
  const MethodChoice choice = ChooseMethod(
      automatic.num_vertices, automatic.num_edges, Initialization::kDefault,
      EstimateRotationNoise(graph.constraints).sigma);
  ASSERT_FALSE(choice.also_from_chordal);  // one start: equal to a direct run
  options.method = choice.method;
  options.initialization = choice.initialization;
  SolverSummary direct;
  decltype(poses) direct_poses;
  ASSERT_TRUE(Solve(options, graph.constraints, &direct_poses, &direct));
  EXPECT_TRUE(direct.method_reason.empty());
  EXPECT_EQ(automatic.final_cost, direct.final_cost);
  EXPECT_EQ(automatic.initialization, direct.initialization);
}

TEST(SolveAuto, SparseSimulatedGraphRunsCb) {
  SimulationOptions simulation;
  simulation.num_poses = 300;
  simulation.cycle_ratio = 0.1;
  SimulatedGraph2d simulated;
  std::string error;
  ASSERT_TRUE(Simulate(simulation, &simulated, &error)) << error;
  PoseGraph2d graph;
  graph.constraints = simulated.constraints;
  ExpectAutoAsChosen(graph, Method::kCycleBasedMinimumBasis);
}

TEST(SolveAuto, SmallGrid3DRunsVbAndReachesFStar) {
  CBPGO_REQUIRE_DATASET("smallGrid3D.g2o");
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(ReadPoseGraphFile(testing::DatasetPath("smallGrid3D.g2o"), &file,
                                &error))
      << error;
  ExpectAutoAsChosen(file.graph3d, Method::kVertexBased);
  SolverOptions options;
  options.method = Method::kAuto;
  SolverSummary summary;
  MapOfPoses poses;
  ASSERT_TRUE(Solve(options, file.graph3d.constraints, &poses, &summary));
  // REFERENCE.md's f* of smallGrid3D.
  EXPECT_NEAR(summary.final_cost, 1035.850665, 1e-4 * 1035.850665);
}

// A noisy simulated graph (rotation noise above kAutoTwoStartRotationNoise)
// and the direct CB-MCB solve of it from the measurements.
SimulatedGraph2d NoisyGraph(double rotation_noise, uint64_t seed,
                            SolverSummary* from_measurements) {
  SimulationOptions simulation;
  simulation.num_poses = 300;
  simulation.cycle_ratio = 0.1;
  simulation.rotation_noise = rotation_noise;
  simulation.seed = seed;
  SimulatedGraph2d simulated;
  std::string error;
  EXPECT_TRUE(Simulate(simulation, &simulated, &error)) << error;
  EXPECT_GT(EstimateRotationNoise(simulated.constraints).sigma,
            kAutoTwoStartRotationNoise);
  SolverOptions options;
  options.method = Method::kCycleBasedMinimumBasis;
  MapOfPoses2d poses;
  EXPECT_TRUE(
      Solve(options, simulated.constraints, &poses, from_measurements));
  return simulated;
}

// Method::kAuto on `simulated`; it must solve it with CB-MCB.
SolverSummary SolveWithAuto(const SimulatedGraph2d& simulated,
                            MapOfPoses2d* poses) {
  SolverOptions options;
  options.method = Method::kAuto;
  SolverSummary automatic;
  EXPECT_TRUE(Solve(options, simulated.constraints, poses, &automatic))
      << automatic.message;
  EXPECT_EQ(automatic.method, Method::kCycleBasedMinimumBasis);
  return automatic;
}

// Two starts: when the start from the measurements needs many iterations,
// auto returns the lower f of CB-MCB from the measurements and from the
// chordal relaxation, each equal to the direct run, and the reason names
// both.
TEST(SolveAuto, NoisyRotationsKeepTheLowerOfTwoStarts) {
  SolverSummary direct_measurements;
  const SimulatedGraph2d simulated =
      NoisyGraph(0.20, 1, &direct_measurements);
  ASSERT_GE(direct_measurements.iterations, kAutoChordalStartIterations);
  MapOfPoses2d poses;
  const SolverSummary automatic = SolveWithAuto(simulated, &poses);
  EXPECT_NE(automatic.method_reason.find("from chordal)"), std::string::npos)
      << automatic.method_reason;
  SolverOptions options;
  options.method = Method::kCycleBasedMinimumBasis;
  options.initialization = Initialization::kChordal;
  SolverSummary direct_chordal;
  MapOfPoses2d direct_poses;
  ASSERT_TRUE(
      Solve(options, simulated.constraints, &direct_poses, &direct_chordal));
  const double f_measurements = direct_measurements.final_cost;
  const double f_chordal = direct_chordal.final_cost;
  EXPECT_EQ(automatic.final_cost, std::min(f_measurements, f_chordal));
  EXPECT_EQ(automatic.initialization,
            f_chordal < f_measurements ? Initialization::kChordal
                                       : Initialization::kMeasurements);
  EXPECT_NEAR(Objective(poses, simulated.constraints), automatic.final_cost,
              1e-9 * automatic.final_cost);
}

// A start from the measurements that converges within a few iterations is
// kept alone: the result is the direct run's, and the reason says so.
TEST(SolveAuto, QuickConvergenceSkipsTheChordalStart) {
  SolverSummary direct;
  const SimulatedGraph2d simulated = NoisyGraph(0.15, 0, &direct);
  ASSERT_EQ(direct.termination_type, TerminationType::CONVERGENCE);
  ASSERT_LT(direct.iterations, kAutoChordalStartIterations);
  MapOfPoses2d poses;
  const SolverSummary automatic = SolveWithAuto(simulated, &poses);
  EXPECT_EQ(automatic.initialization, Initialization::kMeasurements);
  EXPECT_EQ(automatic.final_cost, direct.final_cost);
  EXPECT_EQ(automatic.iterations, direct.iterations);
  EXPECT_NE(automatic.method_reason.find(
                "converged in " + std::to_string(direct.iterations) +
                " iterations: one start"),
            std::string::npos)
      << automatic.method_reason;
}

}  // namespace
}  // namespace cbpgo
