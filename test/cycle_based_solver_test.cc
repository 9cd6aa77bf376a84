#include "cbpgo/cycle_based_solver.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/ceres_adapter/vertex_based_solver.h"
#include "cbpgo/chordal_initialization.h"
#include "cbpgo/geometry/conversions.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

using testing::MaxRotationError;
using testing::MaxTranslationError;
using testing::RandomGraphOptions;
using testing::RandomPoseGraph;

template <typename Constraints>
struct TraitsOf;
template <>
struct TraitsOf<VectorOfConstraints> {
  using type = CycleTraits3d;
};
template <>
struct TraitsOf<VectorOfConstraints2d> {
  using type = CycleTraits2d;
};

// One CB solve as the facade runs it: spanning tree, poses composed from the
// measurements (unless `poses` already holds an initial guess), then the
// solver. Returns the final relative poses too.
template <typename Constraints, typename Poses>
SolverSummary RunCycleBased(
    const SolverOptions& options, const Constraints& constraints,
    bool start_from_measurements, Poses* poses,
    std::vector<typename Poses::mapped_type>* relative) {
  const SpanningTree tree = BuildSpanningTree(constraints);
  if (poses->empty()) {
    ComposeAlongTree(tree, Measurements(constraints),
                     typename Poses::mapped_type(), poses);
  }
  SolverSummary summary;
  EXPECT_TRUE(SolveCycleBased(options, constraints, tree,
                              start_from_measurements, poses, &summary,
                              relative))
      << summary.message;
  return summary;
}

// The solution is consistent: for EVERY constraint (tree edge or not) the
// returned poses reproduce the returned relative pose, and every cycle of a
// fundamental basis (a different basis from the solver's MCB, with longer
// cycles) closes.
template <typename Constraints, typename Poses>
void CheckConsistent(const Constraints& constraints, const Poses& poses,
                     const std::vector<typename Poses::mapped_type>& relative,
                     double tolerance) {
  using Traits = typename TraitsOf<Constraints>::type;
  ASSERT_EQ(relative.size(), constraints.size());
  std::vector<typename Traits::Group> groups;
  double max_edge_error = 0.0;
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto t = Traits::ToGroup(relative[k]);
    groups.push_back(t);
    const auto from_poses =
        Traits::ToGroup(poses.at(constraints[k].id_begin)).Inverse() *
        Traits::ToGroup(poses.at(constraints[k].id_end));
    max_edge_error =
        std::max(max_edge_error, (t.Inverse() * from_poses).Log().norm());
  }
  EXPECT_LT(max_edge_error, tolerance);

  const SpanningTree tree = BuildSpanningTree(constraints);
  mcb::Graph graph(static_cast<int>(tree.vertex_ids.size()));
  auto index = [&](int id) {
    return static_cast<int>(std::lower_bound(tree.vertex_ids.begin(),
                                             tree.vertex_ids.end(), id) -
                            tree.vertex_ids.begin());
  };
  for (const auto& c : constraints) {
    graph.AddEdge(index(c.id_begin), index(c.id_end));
  }
  mcb::MinimumCycleBasisSummary summary;
  double max_closure = 0.0;
  for (const mcb::Cycle& cycle :
       mcb::FundamentalCycleBasis(graph, mcb::MinimumCycleBasisOptions(),
                                  &summary)) {
    max_closure =
        std::max(max_closure, CycleProduct(cycle, groups).Log().norm());
  }
  EXPECT_LT(max_closure, tolerance);
}

TEST(CycleBasedSolver, NoiseFreeFromPerturbedPoses3d) {
  RandomGraphOptions options;
  options.turn = 0.8;
  MapOfPoses truth;
  VectorOfConstraints constraints;
  RandomPoseGraph(options, &truth, &constraints);
  // Start from the truth perturbed: T_k = T_i^-1 T_j of the perturbed poses.
  MapOfPoses poses = truth;
  std::mt19937 rng(2);
  for (auto& [id, pose] : poses) {
    if (id != 0) {
      const auto noise = testing::RandomVector<6>(&rng, 0.1, 0.1);
      pose = ToPose3d(ToSE3(pose) * SE3<double>::Exp(noise));
    }
  }
  std::vector<Pose3d> relative;
  const SolverSummary summary =
      RunCycleBased(SolverOptions(), constraints, false, &poses, &relative);
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE)
      << summary.message;
  EXPECT_LT(summary.final_cost, 1e-12);
  EXPECT_LT(MaxRotationError(poses, truth), 1e-7);
  EXPECT_LT(MaxTranslationError(poses, truth), 1e-6);
  CheckConsistent(constraints, poses, relative, 1e-9);
}

TEST(CycleBasedSolver, NoiseFreeFromPerturbedPoses2d) {
  RandomGraphOptions options;
  options.turn = 0.8;
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  RandomPoseGraph(options, &truth, &constraints);
  MapOfPoses2d poses = truth;
  std::mt19937 rng(2);
  for (auto& [id, pose] : poses) {
    if (id != 0) {
      const auto noise = testing::RandomVector<3>(&rng, 0.1, 0.1);
      pose = ToPose2d(ToSE2(pose) * SE2<double>::Exp(noise));
    }
  }
  std::vector<Pose2d> relative;
  const SolverSummary summary =
      RunCycleBased(SolverOptions(), constraints, false, &poses, &relative);
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE)
      << summary.message;
  EXPECT_LT(summary.final_cost, 1e-12);
  EXPECT_LT(MaxRotationError(poses, truth), 1e-7);
  EXPECT_LT(MaxTranslationError(poses, truth), 1e-6);
  CheckConsistent(constraints, poses, relative, 1e-9);
}

// Noisy graphs, every basis and globalization setting: converged, cycles
// closed by the polish, the poses reproduce the relative poses, and all
// settings agree on the optimum.
template <typename Poses, typename Constraints>
void CheckNoisy(const Constraints& constraints) {
  double reference = -1.0;
  for (const Method method : {Method::kCycleBasedMinimumBasis,
                              Method::kCycleBasedFundamentalBasis}) {
    for (const bool globalization : {true, false}) {
      SolverOptions options;
      options.method = method;
      options.globalization = globalization;
      options.step_tolerance = 1e-8;
      options.constraint_tolerance = 1e-8;
      int callbacks = 0;
      options.iteration_callback = [&callbacks](const IterationSummary& s) {
        EXPECT_EQ(s.iteration, callbacks);
        ++callbacks;
      };
      Poses poses;
      std::vector<typename Poses::mapped_type> relative;
      const SolverSummary summary =
          RunCycleBased(options, constraints, true, &poses, &relative);
      SCOPED_TRACE(std::string(MethodToString(method)) +
                   (globalization ? " globalized" : " pure SQP"));
      EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE)
          << summary.message;
      EXPECT_EQ(callbacks, summary.iterations + 1);
      ASSERT_EQ(static_cast<int>(summary.iterations_log.size()),
                summary.iterations + 1);
      EXPECT_LT(summary.max_constraint_residual, 1e-6);
      EXPECT_NEAR(summary.final_cost, Objective(poses, constraints),
                  1e-9 * summary.final_cost);
      CheckConsistent(constraints, poses, relative, 1e-6);
      if (reference < 0) reference = summary.final_cost;
      EXPECT_NEAR(summary.final_cost, reference, 1e-6 * reference);
    }
  }
}

TEST(CycleBasedSolver, Noisy3dAllSettingsAgree) {
  RandomGraphOptions options;
  options.num_poses = 50;
  options.num_loop_closures = 20;
  options.translation_noise = 0.05;
  options.rotation_noise = 0.02;
  MapOfPoses truth;
  VectorOfConstraints constraints;
  RandomPoseGraph(options, &truth, &constraints);
  CheckNoisy<MapOfPoses>(constraints);
}

TEST(CycleBasedSolver, Noisy2dAllSettingsAgree) {
  RandomGraphOptions options;
  options.num_poses = 50;
  options.num_loop_closures = 20;
  options.translation_noise = 0.05;
  options.rotation_noise = 0.02;
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  RandomPoseGraph(options, &truth, &constraints);
  CheckNoisy<MapOfPoses2d>(constraints);
}

// Very noisy measurements (1 rad): far from the solution full SQP steps can
// overshoot; the merit line search shortens some of them and still converges,
// to an objective no higher than the pure SQP iteration reaches.
// 1-rad noise on 40-pose random graphs, seeds 1..6: full SQP steps overshoot
// on some instances. Which instances depends on the cycle basis (any MCB is
// valid), so this checks counts over the seeds, not one instance. Measured
// (100 iterations; MCB of the index-led perturbed order): globalized
// converges 6/6 and shortens steps on seeds 2 and 6; pure SQP stops
// unconverged on seed 2 (f = 156.98; globalized 136.83). With the pure-hash
// order of an earlier branch, globalized failed 2/6 and pure 1/6 at 100
// iterations and seed 2 ended at 156.03 globalized vs 136.08 pure: the line
// search is no guarantee of a better local minimum.
TEST(CycleBasedSolver, LineSearchShortensStepsOnHardGraphs) {
  int globalized_failures = 0;
  int pure_failures = 0;
  int seeds_with_short_steps = 0;
  for (int seed = 1; seed <= 6; ++seed) {
    RandomGraphOptions graph_options;
    graph_options.num_poses = 40;
    graph_options.num_loop_closures = 20;
    graph_options.translation_noise = 1.0;
    graph_options.rotation_noise = 1.0;
    graph_options.turn = 1.0;
    graph_options.seed = seed;
    MapOfPoses truth;
    VectorOfConstraints constraints;
    RandomPoseGraph(graph_options, &truth, &constraints);
    SolverOptions options;
    options.max_num_iterations = 100;
    MapOfPoses globalized_poses, pure_poses;
    std::vector<Pose3d> relative;
    const SolverSummary globalized =
        RunCycleBased(options, constraints, true, &globalized_poses, &relative);
    options.globalization = false;
    const SolverSummary pure =
        RunCycleBased(options, constraints, true, &pure_poses, &relative);
    globalized_failures +=
        globalized.termination_type != TerminationType::CONVERGENCE;
    pure_failures += pure.termination_type != TerminationType::CONVERGENCE;
    double shortest = 1.0;
    for (const IterationSummary& line : globalized.iterations_log) {
      EXPECT_GT(line.step_size, 0.0) << seed;
      shortest = std::min(shortest, line.step_size);
    }
    seeds_with_short_steps += shortest < 1.0;
    for (const IterationSummary& line : pure.iterations_log) {
      EXPECT_EQ(line.step_size, 1.0) << seed;
    }
    EXPECT_TRUE(std::isfinite(globalized.final_cost)) << seed;
  }
  EXPECT_EQ(globalized_failures, 0);
  EXPECT_GE(pure_failures, 1);
  EXPECT_GE(seeds_with_short_steps, 1);
}

TEST(CycleBasedSolver, ResultDoesNotDependOnTheThreadCount) {
  RandomGraphOptions graph_options;
  graph_options.num_poses = 60;
  graph_options.num_loop_closures = 30;
  graph_options.translation_noise = 0.1;
  graph_options.rotation_noise = 0.05;
  MapOfPoses truth;
  VectorOfConstraints constraints;
  RandomPoseGraph(graph_options, &truth, &constraints);
  std::vector<MapOfPoses> results;
  for (const int threads : {1, 2, 3}) {
    SolverOptions options;
    options.num_threads = threads;
    MapOfPoses poses;
    std::vector<Pose3d> relative;
    RunCycleBased(options, constraints, true, &poses, &relative);
    results.push_back(poses);
  }
  for (size_t r = 1; r < results.size(); ++r) {
    for (const auto& [id, pose] : results[0]) {
      EXPECT_EQ(pose.p, results[r].at(id).p) << id;
      EXPECT_EQ(pose.q.coeffs(), results[r].at(id).q.coeffs()) << id;
    }
  }
}

TEST(CycleBasedSolver, TreeGraphHasNoCycles) {
  // nu = 0: the optimum puts every relative pose on its measurement.
  RandomGraphOptions options;
  options.num_loop_closures = 0;
  options.num_poses = 10;
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  RandomPoseGraph(options, &truth, &constraints);
  constraints.pop_back();  // the parallel edge
  MapOfPoses2d poses;
  std::vector<Pose2d> relative;
  const SolverSummary summary =
      RunCycleBased(SolverOptions(), constraints, true, &poses, &relative);
  EXPECT_EQ(summary.nu, 0);
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE);
  EXPECT_LT(summary.final_cost, 1e-20);
}

TEST(CycleBasedSolver, RejectsIndefiniteInformation) {
  RandomGraphOptions options;
  MapOfPoses truth;
  VectorOfConstraints constraints;
  RandomPoseGraph(options, &truth, &constraints);
  constraints[3].information(4, 4) = -1.0;
  const SpanningTree tree = BuildSpanningTree(constraints);
  MapOfPoses poses = truth;
  SolverSummary summary;
  EXPECT_FALSE(SolveCycleBased(SolverOptions(), constraints, tree, true, &poses,
                               &summary));
  EXPECT_NE(summary.message.find("constraint 3"), std::string::npos)
      << summary.message;
  EXPECT_EQ(poses.at(5).p, truth.at(5).p);  // unchanged
}

TEST(CycleBasedSolver, NonFiniteValuesAreAFailureWithAMessage) {
  RandomGraphOptions options;
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  RandomPoseGraph(options, &truth, &constraints);
  constraints[2].x = 1e200;  // its square overflows in the objective
  MapOfPoses2d poses;
  std::vector<Pose2d> relative;
  const SolverSummary summary =
      RunCycleBased(SolverOptions(), constraints, true, &poses, &relative);
  EXPECT_EQ(summary.termination_type, TerminationType::FAILURE);
  EXPECT_NE(summary.message.find("non-finite"), std::string::npos)
      << summary.message;
  EXPECT_EQ(poses.size(), truth.size());
}

// Fuzzer finding (fuzz/solver_fuzzer.cc, seed fuzz/seeds/solver/
// regression_tiny_information_2d.bin): one edge of information 1e-300 I made
// CB fail in 2D ("non-finite linearization") while VB and CB in 3D solved it.
// Its edge Jacobian J = S A has det ~ (1e-150)^3, which underflows, and the
// closed-form 3x3 inverse divides by it; the 6x6 inverse of 3D goes through
// an LU with pivots ~1e-150 and is fine. The edge is then free: the optimum is
// that of the graph without it, which VB finds as well.
template <typename Constraints, typename Poses>
void CheckTinyInformationEdgeIsSolved() {
  RandomGraphOptions options;
  Poses truth;
  Constraints constraints;
  options.translation_noise = 0.01;
  options.rotation_noise = 0.01;
  RandomPoseGraph(options, &truth, &constraints);
  constraints[constraints.size() - 3].information *= 1e-300;
  for (const Method method :
       {Method::kCycleBasedMinimumBasis, Method::kCycleBasedFundamentalBasis,
        Method::kVertexBased}) {
    SolverOptions solver_options;
    solver_options.method = method;
    Poses poses;
    SolverSummary summary;
    ASSERT_TRUE(Solve(solver_options, constraints, &poses, &summary))
        << summary.message;
    EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE)
        << MethodToString(method) << ": " << summary.message;
    EXPECT_TRUE(std::isfinite(summary.final_cost));
    EXPECT_LT(summary.final_cost, summary.initial_cost);
  }
}

TEST(CycleBasedSolver, EdgeOfTinyInformationIsSolved2d) {
  CheckTinyInformationEdgeIsSolved<VectorOfConstraints2d, MapOfPoses2d>();
}

TEST(CycleBasedSolver, EdgeOfTinyInformationIsSolved3d) {
  CheckTinyInformationEdgeIsSolved<VectorOfConstraints, MapOfPoses>();
}

TEST(CycleBasedSolver, MemoryCapOfTheBasisIsReported) {
  RandomGraphOptions options;
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  RandomPoseGraph(options, &truth, &constraints);
  SolverOptions solver_options;
  solver_options.max_memory_bytes = 1;
  const SpanningTree tree = BuildSpanningTree(constraints);
  MapOfPoses2d poses = truth;
  SolverSummary summary;
  EXPECT_FALSE(SolveCycleBased(solver_options, constraints, tree, true, &poses,
                               &summary));
  EXPECT_NE(summary.message.find("cycle basis"), std::string::npos)
      << summary.message;
}

// Simulated graphs with small noise (simulation.h): CB-MCB from the
// measurements and VB (Ceres, Levenberg-Marquardt from the odometry) reach
// the same objective.
template <typename Graph>
void CheckAgreesWithVertexBased(int dimension, int num_poses,
                                double cycle_ratio, uint64_t seed) {
  SimulationOptions simulation;
  simulation.dimension = dimension;
  simulation.num_poses = num_poses;
  simulation.cycle_ratio = cycle_ratio;
  simulation.translation_noise = 0.02;
  simulation.rotation_noise = 0.005;
  simulation.seed = seed;
  Graph graph;
  std::string error;
  ASSERT_TRUE(Simulate(simulation, &graph, &error)) << error;

  SolverOptions options;
  options.step_tolerance = 1e-9;
  options.constraint_tolerance = 1e-9;
  options.max_num_iterations = 100;
  decltype(graph.ground_truth) cb_poses;
  std::vector<typename decltype(graph.ground_truth)::mapped_type> relative;
  const SolverSummary cb =
      RunCycleBased(options, graph.constraints, true, &cb_poses, &relative);
  EXPECT_EQ(cb.termination_type, TerminationType::CONVERGENCE) << cb.message;

  const SpanningTree tree = BuildSpanningTree(graph.constraints);
  decltype(graph.ground_truth) vb_poses;
  ComposeAlongTree(tree, Measurements(graph.constraints),
                   typename decltype(graph.ground_truth)::mapped_type(),
                   &vb_poses);
  SolverOptions vb_options = options;
  vb_options.method = Method::kVertexBased;
  SolverSummary vb;
  ASSERT_TRUE(SolveVertexBased(vb_options, graph.constraints, tree.root_id,
                               &vb_poses, &vb))
      << vb.message;
  const double f_vb = Objective(vb_poses, graph.constraints);
  std::printf("simulated %dD, %d poses, nu %d: CB-MCB f %.12g (%d it), VB f "
              "%.12g (%d it)\n",
              dimension, num_poses, cb.nu, cb.final_cost, cb.iterations, f_vb,
              vb.iterations);
  EXPECT_NEAR(cb.final_cost, f_vb, 1e-6 * f_vb);
  EXPECT_LT(MaxRotationError(cb_poses, vb_poses), 1e-4);
}

TEST(CycleBasedSolver, AgreesWithVertexBasedOnSimulatedGraphs2d) {
  CheckAgreesWithVertexBased<SimulatedGraph2d>(2, 400, 0.2, 1);
  CheckAgreesWithVertexBased<SimulatedGraph2d>(2, 300, 0.05, 2);
}

TEST(CycleBasedSolver, AgreesWithVertexBasedOnSimulatedGraphs3d) {
  CheckAgreesWithVertexBased<SimulatedGraph3d>(3, 300, 0.2, 3);
  CheckAgreesWithVertexBased<SimulatedGraph3d>(3, 200, 0.05, 4);
}

// ---------------------------------------------------------------------------
// The benchmark datasets: CB-MCB from the measurements reaches f* of
// REFERENCE.md within 0.01% in at most 50 iterations, on every file —
// including MIT and torus3D, where VB from odometry stops in a local minimum.

struct Dataset {
  const char* name;
  const char* file;
  int dimension;
  double f_star;
};

// Names the parameter in test listings (else gtest prints its bytes).
void PrintTo(const Dataset& dataset, std::ostream* os) { *os << dataset.file; }

class CycleBasedDatasetTest : public ::testing::TestWithParam<Dataset> {};

template <typename Graph>
Graph ReadDataset(const Dataset& dataset) {
  Graph graph;
  std::string error;
  bool ok;
  if constexpr (std::is_same_v<Graph, PoseGraph3d>) {
    ok = ReadPoseGraph3d(testing::DatasetPath(dataset.file), &graph, &error);
  } else {
    ok = ReadPoseGraph2d(testing::DatasetPath(dataset.file), &graph, &error);
  }
  EXPECT_TRUE(ok) << error;
  return graph;
}

// CB-MCB from the measurements, or (`chordal`) from the chordal poses with
// T_k = T_i^-1 T_j (CB-MCB-Chord).
template <typename Graph>
void SolveDataset(const Dataset& dataset, bool chordal,
                  Method method = Method::kCycleBasedMinimumBasis) {
  const Graph graph = ReadDataset<Graph>(dataset);
  ASSERT_FALSE(graph.constraints.empty());
  decltype(graph.poses) poses;
  if (chordal) {
    std::string error;
    ASSERT_TRUE(ChordalInitialization(
        graph.constraints, BuildSpanningTree(graph.constraints),
        typename decltype(graph.poses)::mapped_type(), &poses, &error))
        << error;
  }
  std::vector<typename decltype(graph.poses)::mapped_type> relative;
  SolverOptions options;
  options.method = method;
  const SolverSummary summary = RunCycleBased(options, graph.constraints,
                                              !chordal, &poses, &relative);
  std::printf("%s: %s%s %d iterations, f %.10g (f* %.10g), max |beta| "
              "%.2g\n",
              dataset.name, MethodToString(method), chordal ? "-chord" : "",
              summary.iterations,
              summary.final_cost, dataset.f_star,
              summary.max_constraint_residual);
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE)
      << summary.message;
  EXPECT_LE(summary.iterations, 50);
  EXPECT_NEAR(summary.final_cost, dataset.f_star, 1e-4 * dataset.f_star);
  EXPECT_LT(summary.max_constraint_residual, 1e-6);
  CheckConsistent(graph.constraints, poses, relative, 1e-6);
}

TEST_P(CycleBasedDatasetTest, MinimumBasisFromMeasurementsReachesFStar) {
  const Dataset& dataset = GetParam();
  CBPGO_REQUIRE_DATASET(dataset.file);
  if (dataset.dimension == 2) {
    SolveDataset<PoseGraph2d>(dataset, false);
  } else {
    SolveDataset<PoseGraph3d>(dataset, false);
  }
}

// CB-MCB-Chord on the two smallest files of each dimension (the larger ones
// cost mostly the cycle basis, already covered above).
TEST(CycleBasedSolverChordal, MITReachesFStar) {
  const Dataset dataset{"MIT", "MIT.g2o", 2, 41.20694705};
  CBPGO_REQUIRE_DATASET(dataset.file);
  SolveDataset<PoseGraph2d>(dataset, true);
}

// CB-FCB (the fundamental basis of a BFS tree) on three small files; on the
// larger ones it is slow by design (Sec. IX) and is benchmarked, not tested.
TEST(CycleBasedSolverFundamental, IntelKittiSmallGridReachFStar) {
  for (const Dataset& dataset :
       {Dataset{"intel", "intel.g2o", 2, 45.00423309},
        Dataset{"kitti_00", "kitti_00.g2o", 2, 98.32213823},
        Dataset{"smallGrid3D", "smallGrid3D.g2o", 3, 1035.850665}}) {
    CBPGO_REQUIRE_DATASET(dataset.file);
    SCOPED_TRACE(dataset.name);
    if (dataset.dimension == 2) {
      SolveDataset<PoseGraph2d>(dataset, false,
                                Method::kCycleBasedFundamentalBasis);
    } else {
      SolveDataset<PoseGraph3d>(dataset, false,
                                Method::kCycleBasedFundamentalBasis);
    }
  }
}

TEST(CycleBasedSolverChordal, SmallGrid3DReachesFStar) {
  const Dataset dataset{"smallGrid3D", "smallGrid3D.g2o", 3, 1035.850665};
  CBPGO_REQUIRE_DATASET(dataset.file);
  SolveDataset<PoseGraph3d>(dataset, true);
}

INSTANTIATE_TEST_SUITE_P(
    Datasets, CycleBasedDatasetTest,
    ::testing::Values(Dataset{"MIT", "MIT.g2o", 2, 41.20694705},
                      Dataset{"intel", "intel.g2o", 2, 45.00423309},
                      Dataset{"kitti_00", "kitti_00.g2o", 2, 98.32213823},
                      Dataset{"manhattan", "manhattan.g2o", 2, 3549.041070},
                      Dataset{"city10000", "city10000.g2o", 2, 511.98750},
                      Dataset{"tinyGrid3D", "tinyGrid3D.g2o", 3, 18.62781893},
                      Dataset{"smallGrid3D", "smallGrid3D.g2o", 3, 1035.850665},
                      Dataset{"sphere2500", "sphere2500.g2o", 3, 1351.401926},
                      Dataset{"torus3D", "torus3D.g2o", 3, 24235.27376}),
    [](const ::testing::TestParamInfo<Dataset>& info) {
      return std::string(info.param.name);
    });

}  // namespace
}  // namespace cbpgo
