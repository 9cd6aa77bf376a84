// cbpgo_incremental: replays a file, writes the batch optimum's poses and a
// summary; bad input names FILE:LINE and leaves no output behind.

#include <stdlib.h>
#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <string>

#include "cbpgo/false_loop_closures.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/io/pose_graph_writer.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"
#include "test/tools/run_command.h"
#include "test/tools/tool_test_directory.h"

namespace cbpgo {
namespace {

const std::string kTool =
    CBPGO_BINARY_DIR "/examples/incremental/cbpgo_incremental";

using ::cbpgo::testing::CommandResult;
using ::cbpgo::testing::RunCommand;

class IncrementalToolTest : public testing::ToolTestDirectory {
 protected:
  CommandResult Tool(const std::string& arguments) {
    return RunCommand(kTool + " --progress=false --output_dir='" +
                      directory_ + "' " + arguments);
  }
};

testing::RandomGraphOptions Graph(unsigned seed) {
  testing::RandomGraphOptions options;
  options.num_poses = 40;
  options.num_loop_closures = 10;
  options.translation_noise = 0.05;
  options.rotation_noise = 0.02;
  options.seed = seed;
  return options;
}

TEST_F(IncrementalToolTest, ReplayEndsAtTheBatchOptimum2dAnd3d) {
  std::string error;
  MapOfPoses2d truth2;
  VectorOfConstraints2d constraints2;
  testing::RandomPoseGraph(Graph(1), &truth2, &constraints2);
  ASSERT_TRUE(WriteG2o(Path("graph2d.g2o"), MapOfPoses2d(), constraints2,
                       &error))
      << error;
  MapOfPoses truth3;
  VectorOfConstraints constraints3;
  testing::RandomPoseGraph(Graph(2), &truth3, &constraints3);
  ASSERT_TRUE(
      WriteG2o(Path("graph3d.g2o"), MapOfPoses(), constraints3, &error))
      << error;

  for (const char* baseline : {"", "--baseline=batch"}) {
    SCOPED_TRACE(baseline);
    CommandResult run = Tool("--input='" + Path("graph2d.g2o") +
                             "' --summary_json='" + Path("s2.json") + "' " +
                             baseline);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    MapOfPoses2d poses2;
    ASSERT_TRUE(ReadPoses(Path("poses_optimized.txt"), &poses2, &error))
        << error;
    MapOfPoses2d optimum2;
    SolverSummary summary;
    ASSERT_TRUE(Solve(SolverOptions(), constraints2, &optimum2, &summary));
    EXPECT_NEAR(Objective(poses2, constraints2), summary.final_cost,
                1e-6 * summary.final_cost);
    const std::string json = Read("s2.json");
    for (const char* key : {"\"steps\":40", "\"median\"", "\"p99\"",
                            "\"max\"", "\"total_seconds\"",
                            "\"final_cost\"", "\"loop_closures\":11"}) {
      // 10 loop closures and the parallel edge (random_pose_graph.h).
      EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
    }

    run = Tool("--input='" + Path("graph3d.g2o") + "' --batch_size=7 " +
               baseline);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    MapOfPoses poses3;
    ASSERT_TRUE(ReadPoses(Path("poses_optimized.txt"), &poses3, &error));
    MapOfPoses optimum3;
    ASSERT_TRUE(Solve(SolverOptions(), constraints3, &optimum3, &summary));
    EXPECT_NEAR(Objective(poses3, constraints3), summary.final_cost,
                1e-6 * summary.final_cost);
  }
}

// A file with FIX and priors (EDGE_SE3_PRIOR): the replay ends at the batch
// optimum of the same terms, the fixed poses where the file holds them, both
// as the incremental solver and as the batch baseline; the checks compare
// with batch prefixes that have their FIX and priors; and with --robust,
// whose gate tests the priors and the constraints on fixed poses as loop
// closures (nothing here to keep out). The gate alone: this graph's random
// information matrices do not describe its noise (variance factor 0.001),
// and the batch pipeline of the final revision rejects one true loop
// closure of it, as cbpgo_pose_graph_3d --robust does.
TEST_F(IncrementalToolTest, FixAndPriorsEndAtTheBatchOptimum) {
  std::string error;
  MapOfPoses truth;
  VectorOfConstraints constraints;
  testing::RandomPoseGraph(Graph(4), &truth, &constraints);
  VectorOfPosePriors priors;
  for (const int id : {3, 21, 38}) {
    PosePrior3d prior;
    prior.id = id;
    prior.t_w = truth.at(id);
    priors.push_back(prior);
  }
  const std::vector<int> fixed = {0, 30};
  ASSERT_TRUE(WriteG2o(Path("grounded.g2o"), truth, constraints, priors,
                       fixed, &error))
      << error;
  SolverOptions options;
  options.fixed_ids = fixed;
  MapOfPoses optimum = truth;
  SolverSummary summary;
  ASSERT_TRUE(Solve(options, constraints, priors, &optimum, &summary))
      << summary.message;
  for (const char* mode : {"--check_steps=4", "--baseline=batch",
                           "--robust --robust_revise_at_end=false"}) {
    SCOPED_TRACE(mode);
    const CommandResult run =
        Tool("--input='" + Path("grounded.g2o") + "' " + mode);
    ASSERT_EQ(run.exit_code, 0) << run.output;
    MapOfPoses poses;
    ASSERT_TRUE(ReadPoses(Path("poses_optimized.txt"), &poses, &error))
        << error;
    ASSERT_EQ(poses.size(), truth.size());
    EXPECT_NEAR(Objective(poses, constraints, priors), summary.final_cost,
                1e-6 * summary.final_cost);
    // Within the tool's step tolerance (1e-3): its Jacobians are reused
    // until an edge moves 3e-3 (relinearization_ratio), 1.6e-4 here.
    EXPECT_LT(testing::MaxTranslationError(poses, optimum), 1e-3);
    for (const int id : fixed) {
      EXPECT_LT((poses.at(id).p - truth.at(id).p).norm(), 1e-12);
    }
  }
}

// --robust: false loop closures added to a simulated graph (the robust
// benchmark's protocol) are listed in the JSON and kept out of the result,
// which is the clean graph's optimum; --robust is for the incremental
// solver only.
TEST_F(IncrementalToolTest, RobustKeepsOutAddedFalseLoopClosures) {
  std::string error;
  SimulationOptions simulation;
  simulation.num_poses = 120;
  simulation.seed = 5;
  SimulatedGraph2d graph;
  ASSERT_TRUE(Simulate(simulation, &graph, &error)) << error;
  VectorOfConstraints2d corrupted = graph.constraints;
  FalseLoopClosureOptions outliers;
  outliers.num_outliers = 8;
  outliers.seed = 5;
  std::vector<int> false_edges;
  ASSERT_TRUE(AddFalseLoopClosures(outliers, &corrupted, &false_edges,
                                   &error))
      << error;
  ASSERT_TRUE(WriteG2o(Path("corrupted.g2o"), MapOfPoses2d(), corrupted,
                       &error));
  const CommandResult run =
      Tool("--input='" + Path("corrupted.g2o") + "' --robust --summary_json='" +
           Path("s.json") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // The JSON's list, in the gate's order.
  const std::string json = Read("s.json");
  const std::string key = "\"rejected_constraints\":[";
  const size_t begin = json.find(key);
  ASSERT_NE(begin, std::string::npos) << json;
  std::istringstream list(json.substr(
      begin + key.size(), json.find(']', begin) - begin - key.size()));
  std::vector<int> rejected;
  for (std::string item; std::getline(list, item, ',');) {
    rejected.push_back(std::stoi(item));
  }
  std::sort(rejected.begin(), rejected.end());
  EXPECT_EQ(rejected, false_edges) << json;
  MapOfPoses2d poses;
  ASSERT_TRUE(ReadPoses(Path("poses_optimized.txt"), &poses, &error));
  MapOfPoses2d optimum;
  SolverSummary summary;
  ASSERT_TRUE(Solve(SolverOptions(), graph.constraints, &optimum, &summary));
  EXPECT_NEAR(Objective(poses, graph.constraints), summary.final_cost,
              1e-6 * summary.final_cost);
  EXPECT_EQ(Tool("--input='" + Path("corrupted.g2o") +
                 "' --robust --baseline=batch").exit_code,
            1);
}

TEST_F(IncrementalToolTest, ChecksCompareWithBatchPrefixes) {
  std::string error;
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  testing::RandomPoseGraph(Graph(3), &truth, &constraints);
  ASSERT_TRUE(WriteG2o(Path("graph.g2o"), MapOfPoses2d(), constraints,
                       &error));
  const CommandResult run = Tool("--input='" + Path("graph.g2o") +
                                 "' --check_steps=5 --summary_json='" +
                                 Path("s.json") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("Checks at 5 updates"), std::string::npos)
      << run.output;
  EXPECT_NE(Read("s.json").find("\"mcb_weight\""), std::string::npos);
}

TEST_F(IncrementalToolTest, BadInputNamesFileAndLineAndWritesNothing) {
  std::ofstream(Path("bad.g2o"))
      << "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0\n";
  CommandResult run = Tool("--input='" + Path("bad.g2o") +
                           "' --summary_json='" + Path("s.json") + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("bad.g2o:3:"), std::string::npos) << run.output;
  EXPECT_FALSE(Exists("poses_optimized.txt"));
  EXPECT_FALSE(Exists("s.json"));

  // Disconnected: an edge that never reaches the first vertex.
  std::ofstream(Path("split.g2o"))
      << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
         "EDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n";
  run = Tool("--input='" + Path("split.g2o") + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("disconnected"), std::string::npos) << run.output;
  EXPECT_FALSE(Exists("poses_optimized.txt"));

  run = Tool("--input='" + Path("split.g2o") + "' --batch_size=0");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  run = Tool("");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("--input"), std::string::npos);
  run = Tool("--input=/nonexistent/graph.g2o");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_FALSE(Exists("poses_optimized.txt"));
}

TEST_F(IncrementalToolTest, CreatesAMissingOutputDirectory) {
  std::ofstream(Path("triangle.g2o"))
      << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n"
         "EDGE_SE2 1 2 1 0 2.0943951 1 0 0 1 0 1\n"
         "EDGE_SE2 2 0 1 0 2.0943951 1 0 0 1 0 1\n";
  CommandResult run = Tool("--input='" + Path("triangle.g2o") +
                           "' --output_dir='" + Path("new/sub") + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Exists("new/sub/poses_optimized.txt"));

  // A path that cannot be a directory fails before the replay, naming it.
  std::ofstream(Path("a_file")) << "x";
  run = Tool("--input='" + Path("triangle.g2o") + "' --output_dir='" +
             Path("a_file") + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find(Path("a_file") + ": exists and is not a directory"),
            std::string::npos)
      << run.output;
  run = Tool("--input='" + Path("triangle.g2o") + "' --output_dir='" +
             Path("a_file/sub") + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("cannot create the directory"), std::string::npos)
      << run.output;
}

}  // namespace
}  // namespace cbpgo
