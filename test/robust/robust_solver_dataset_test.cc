// The robust back end on the benchmark protocol (issue #11): false loop
// closures added to a dataset by AddFalseLoopClosures, solved with
// SolverOptions::robust, judged on the original graph against the
// outlier-free CB-MCB optimum. Only the cases the pipeline meets today are
// asserted (README, Robust back end, lists those it does not).

#include <set>
#include <string>

#include "cbpgo/false_loop_closures.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

// Not a file: the simulated 2000-pose graph of the robust benchmark.
constexpr char kSimulated[] = "sim2d";

struct Case {
  const char* dataset;
  FalseLoopClosureOptions::Mode mode;
  int num_outliers;  // 0: the clean graph
  uint64_t seed;
};

std::string Name(const ::testing::TestParamInfo<Case>& info) {
  std::string name = info.param.dataset;
  name = name.substr(0, name.find('.'));
  if (info.param.num_outliers == 0) return name + "_clean";
  return name + "_" + FalseLoopClosureModeToString(info.param.mode) +
         std::to_string(info.param.num_outliers) + "_seed" +
         std::to_string(info.param.seed);
}

class RobustSolverDataset : public ::testing::TestWithParam<Case> {};

TEST_P(RobustSolverDataset, EndsAtTheCleanOptimum) {
  const Case& test = GetParam();
  PoseGraph2d graph;
  std::string error;
  if (std::string(test.dataset) == kSimulated) {
    // The robust benchmark's sim2d (run_robust_benchmark.py).
    SimulationOptions simulation;
    simulation.num_poses = 2000;
    simulation.cycle_ratio = 0.1;
    simulation.seed = 11;
    SimulatedGraph2d simulated;
    ASSERT_TRUE(Simulate(simulation, &simulated, &error)) << error;
    graph.constraints = simulated.constraints;
  } else {
    CBPGO_REQUIRE_DATASET(test.dataset);
    ASSERT_TRUE(ReadPoseGraph2d(testing::DatasetPath(test.dataset), &graph,
                                &error))
        << error;
  }
  SolverOptions options;
  MapOfPoses2d clean_poses;
  SolverSummary clean;
  ASSERT_TRUE(Solve(options, graph.constraints, &clean_poses, &clean));
  ASSERT_TRUE(clean.converged());

  VectorOfConstraints2d corrupted = graph.constraints;
  std::vector<int> false_edges;
  if (test.num_outliers > 0) {
    FalseLoopClosureOptions corruption;
    corruption.mode = test.mode;
    corruption.num_outliers = test.num_outliers;
    corruption.seed = test.seed;
    ASSERT_TRUE(
        AddFalseLoopClosures(corruption, &corrupted, &false_edges, &error))
        << error;
  }
  options.robust.enabled = true;
  MapOfPoses2d poses;
  SolverSummary summary;
  ASSERT_TRUE(Solve(options, corrupted, &poses, &summary)) << summary.message;
  EXPECT_TRUE(summary.converged()) << summary.FullReport();

  const double ratio = Objective(poses, graph.constraints) / clean.final_cost;
  const std::set<int> rejected(summary.rejected_edges.begin(),
                               summary.rejected_edges.end());
  const std::set<int> wrong(false_edges.begin(), false_edges.end());
  int caught = 0;
  for (const int k : rejected) caught += wrong.count(k);
  if (test.num_outliers == 0) {
    EXPECT_TRUE(rejected.empty()) << rejected.size() << " true edges rejected";
    EXPECT_NEAR(ratio, 1.0, 1e-4);
    return;
  }
  EXPECT_LE(ratio, 1.01);
  EXPECT_GE(caught, 0.99 * wrong.size()) << "recall";
  EXPECT_GE(caught, 0.99 * rejected.size()) << "precision";
}

using Mode = FalseLoopClosureOptions::Mode;
INSTANTIATE_TEST_SUITE_P(
    Datasets, RobustSolverDataset,
    ::testing::Values(Case{"manhattan.g2o", Mode::kRandom, 0, 0},
                      Case{"kitti_00.g2o", Mode::kRandom, 0, 0},
                      Case{"intel.g2o", Mode::kRandom, 0, 0},
                      Case{"MIT.g2o", Mode::kRandom, 0, 0},
                      Case{"manhattan.g2o", Mode::kRandom, 100, 1},
                      Case{"manhattan.g2o", Mode::kGroup, 100, 1},
                      Case{"kitti_00.g2o", Mode::kRandom, 100, 1},
                      Case{"kitti_00.g2o", Mode::kLocal, 100, 1},
                      Case{"kitti_00.g2o", Mode::kGroup, 100, 1},
                      Case{"intel.g2o", Mode::kRandom, 100, 1},
                      Case{"intel.g2o", Mode::kLocal, 100, 1},
                      Case{"intel.g2o", Mode::kGroup, 100, 1},
                      // Met since the rounds reach by spread and undo a
                      // round that makes the variance factor jump (before:
                      // 8072 and 6456 times f*).
                      Case{"intel.g2o", Mode::kRandom, 1000, 1},
                      Case{"MIT.g2o", Mode::kGroup, 100, 1},
                      // Met since the last tests' band cannot widen and
                      // tops at the stated threshold, at confidence 0.999
                      // (before: 23.9 and 1.6e4 times f*).
                      Case{"manhattan.g2o", Mode::kRandom, 1000, 1},
                      Case{"intel.g2o", Mode::kRandom, 1000, 2},
                      // Met since a loop closure beyond the corroboration
                      // threshold needs a corroborating neighbor (before:
                      // 7.4 and 6.1 times f*).
                      Case{"MIT.g2o", Mode::kLocal, 100, 1},
                      Case{"MIT.g2o", Mode::kLocal, 100, 2},
                      // Met since the odometry cycles' variance factor is
                      // their 10% quantile's, kept until 10 loop closures
                      // are accepted (before: 3.8 and 3.6 times f*).
                      Case{"intel.g2o", Mode::kLocal, 1000, 0},
                      Case{"intel.g2o", Mode::kLocal, 1000, 2},
                      // Met since a loop closure the last tests dropped
                      // stays out (before: 1.061 and 1.037 times f*).
                      Case{"intel.g2o", Mode::kRandom, 1000, 0},
                      Case{kSimulated, Mode::kGroup, 100, 2},
                      // Met since siblings are also left out together
                      // (before: 1.083 and 6.03 times f*).
                      Case{kSimulated, Mode::kGroup, 100, 1},
                      Case{kSimulated, Mode::kGroup, 1000, 1},
                      // Met since an accepted loop closure beyond the
                      // threshold stays only if corroborated (before: 1.082
                      // and 1.100 times f*).
                      Case{"kitti_00.g2o", Mode::kLocal, 1000, 1},
                      Case{kSimulated, Mode::kLocal, 1000, 0},
                      // Met since a batch that fails the guard loses its
                      // culprits before it is halved (before: 1.093).
                      Case{kSimulated, Mode::kGroup, 1000, 0},
                      // Rounds of thousands of loop closures, judged by
                      // their Gauss-Newton model from the second iterate
                      // (kLateModelBatch in robust_solver.cc): clean, every
                      // one kept; with 1000 random false ones, those
                      // rejected and no true one.
                      Case{"city10000.g2o", Mode::kRandom, 0, 0},
                      Case{"city10000.g2o", Mode::kRandom, 1000, 0}),
    Name);

// The 3D grids, clean: nothing rejected, f*. On tinyGrid3D (3 loop
// closures) a true one's leave-one-out chi2 at the estimate with it (22.5,
// first order) is twice its cost to the rest (10.8); it must join again.
TEST(RobustSolverDataset3d, CleanGridsKeepEveryLoopClosure) {
  for (const char* dataset : {"tinyGrid3D.g2o", "smallGrid3D.g2o"}) {
    CBPGO_REQUIRE_DATASET(dataset);
    PoseGraph3d graph;
    std::string error;
    ASSERT_TRUE(
        ReadPoseGraph3d(testing::DatasetPath(dataset), &graph, &error))
        << error;
    SolverOptions options;
    MapOfPoses clean_poses;
    SolverSummary clean;
    ASSERT_TRUE(Solve(options, graph.constraints, &clean_poses, &clean));
    options.robust.enabled = true;
    MapOfPoses poses;
    SolverSummary summary;
    ASSERT_TRUE(Solve(options, graph.constraints, &poses, &summary))
        << summary.message;
    EXPECT_TRUE(summary.rejected_edges.empty())
        << dataset << ": " << summary.rejected_edges.size() << " rejected";
    EXPECT_NEAR(Objective(poses, graph.constraints) / clean.final_cost, 1.0,
                1e-4)
        << dataset;
  }
}

// smallGrid3D (173 true loop closures) + 100 groups of 10 false ones:
// rejected, f*. Met since a batch that fails the guard loses its culprits
// before it is halved (before: two kept, 1.037x f*).
TEST(RobustSolverDataset3d, SmallGridWithAThousandGroupedFalseLoopClosures) {
  CBPGO_REQUIRE_DATASET("smallGrid3D.g2o");
  PoseGraph3d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph3d(testing::DatasetPath("smallGrid3D.g2o"), &graph,
                              &error))
      << error;
  SolverOptions options;
  MapOfPoses clean_poses;
  SolverSummary clean;
  ASSERT_TRUE(Solve(options, graph.constraints, &clean_poses, &clean));
  VectorOfConstraints corrupted = graph.constraints;
  std::vector<int> false_edges;
  FalseLoopClosureOptions corruption;
  corruption.mode = Mode::kGroup;
  corruption.num_outliers = 1000;
  corruption.seed = 0;
  ASSERT_TRUE(AddFalseLoopClosures(corruption, &corrupted, &false_edges, &error))
      << error;
  options.robust.enabled = true;
  MapOfPoses poses;
  SolverSummary summary;
  ASSERT_TRUE(Solve(options, corrupted, &poses, &summary)) << summary.message;
  EXPECT_EQ(std::set<int>(summary.rejected_edges.begin(),
                          summary.rejected_edges.end()),
            std::set<int>(false_edges.begin(), false_edges.end()));
  EXPECT_LE(Objective(poses, graph.constraints) / clean.final_cost, 1.01);
}

}  // namespace
}  // namespace cbpgo
