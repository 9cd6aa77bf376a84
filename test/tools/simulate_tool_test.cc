// End-to-end tests of cbpgo_simulate: the files it writes are valid pose
// graphs of the requested size and sparsity, and bad options write nothing.

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <string>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/spanning_tree.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/tools/run_command.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;
using testing::RunCommand;

const std::string kTool = CBPGO_BINARY_DIR "/examples/simulate/cbpgo_simulate";

class SimulateToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_EQ(access(kTool.c_str(), X_OK), 0)
        << kTool << " is not built (cmake --build BUILD --target "
        << "cbpgo_simulate)";
    char pattern[] = "/tmp/cbpgo_simulate_test_XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    directory_ = pattern;
  }
  void TearDown() override { RunCommand("rm -rf '" + directory_ + "'"); }

  std::string Path(const std::string& name) const {
    return directory_ + "/" + name;
  }
  bool Exists(const std::string& name) const {
    struct stat info;
    return stat(Path(name).c_str(), &info) == 0;
  }

  std::string directory_;
};

TEST_F(SimulateToolTest, Writes2dGraphWithOdometryVerticesAndGroundTruth) {
  const auto run = RunCommand(kTool +
                              " --dimension=2 --poses=500 "
                              "--cycle_ratio=0.2 --seed=4 --output='" +
                              Path("sim.g2o") + "' --ground_truth='" +
                              Path("truth.txt") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("500 poses"));
  PoseGraph2d graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(Path("sim.g2o"), &graph, &error)) << error;
  ASSERT_TRUE(graph.has_vertices);
  EXPECT_EQ(graph.poses.size(), 500u);
  const double e = graph.constraints.size();
  EXPECT_NEAR((e - 500 + 1) / e, 0.2, 0.01);
  // The VERTEX lines are the noisy odometry composed from pose 0.
  MapOfPoses2d odometry;
  ComposeAlongTree(BuildSpanningTree(graph.constraints),
                   Measurements(graph.constraints), Pose2d(), &odometry);
  for (const auto& [id, pose] : graph.poses) {
    EXPECT_NEAR(pose.x, odometry.at(id).x, 1e-9);
    EXPECT_NEAR(pose.yaw_radians, odometry.at(id).yaw_radians, 1e-9);
  }
  // Ceres poses format: "id x y yaw" per line, ids 0..499, on the grid.
  FILE* truth = fopen(Path("truth.txt").c_str(), "r");
  ASSERT_NE(truth, nullptr);
  int id, lines = 0;
  double x, y, yaw;
  while (fscanf(truth, "%d %lf %lf %lf", &id, &x, &y, &yaw) == 4) {
    EXPECT_EQ(id, lines++);
    EXPECT_EQ(x, std::round(x));
  }
  fclose(truth);
  EXPECT_EQ(lines, 500);
}

TEST_F(SimulateToolTest, Writes3dGraphAndG2oGroundTruth) {
  const auto run = RunCommand(
      kTool +
      " --dimension=3 --poses=300 --cycle_ratio=0.3 "
      "--translation_noise=0 --rotation_noise=0 --output='" +
      Path("sim3.g2o") + "' --ground_truth='" + Path("truth3.g2o") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  PoseGraph3d noisy, truth;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph3d(Path("sim3.g2o"), &noisy, &error)) << error;
  ASSERT_TRUE(ReadPoseGraph3d(Path("truth3.g2o"), &truth, &error)) << error;
  EXPECT_EQ(truth.poses.size(), 300u);
  ASSERT_EQ(truth.constraints.size(), noisy.constraints.size());
  // Without noise the odometry vertices are the truth.
  for (const auto& [id, pose] : truth.poses) {
    EXPECT_LT((noisy.poses.at(id).p - pose.p).norm(), 1e-9) << id;
  }
}

TEST_F(SimulateToolTest, BadOptionsFailAndWriteNothing) {
  for (const std::string options :
       {"--cycle_ratio=1", "--dimension=4", "--poses=1",
        "--cycle_ratio=0.9 "
        "--poses=6",
        "--rotation_noise=-1", "extra_argument"}) {
    SCOPED_TRACE(options);
    const auto run =
        RunCommand(kTool + " " + options + " --output='" + Path("x.g2o") + "'");
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_THAT(run.output, HasSubstr("ERROR: "));
    EXPECT_FALSE(Exists("x.g2o"));
  }
  const auto run = RunCommand(kTool);
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_THAT(run.output, HasSubstr("--output"));
  const auto unwritable =
      RunCommand(kTool + " --output=/nonexistent/directory/x.g2o");
  EXPECT_EQ(unwritable.exit_code, 1);
  EXPECT_THAT(unwritable.output, HasSubstr("/nonexistent/directory/x.g2o"));
}

}  // namespace
}  // namespace cbpgo
