// End-to-end tests of cbpgo_simulate: the files it writes are valid pose
// graphs of the requested size and sparsity, and bad options write nothing.

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/spanning_tree.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/tools/run_command.h"
#include "test/tools/tool_test_directory.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;
using testing::RunCommand;

const std::string kTool = CBPGO_BINARY_DIR "/examples/simulate/cbpgo_simulate";

class SimulateToolTest : public testing::ToolTestDirectory {
 protected:
  void SetUp() override {
    ASSERT_EQ(access(kTool.c_str(), X_OK), 0)
        << kTool << " is not built (cmake --build BUILD --target "
        << "cbpgo_simulate)";
    ToolTestDirectory::SetUp();
  }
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

// --gps_prior_every / --gps_sigma: priors on every K-th pose, near the
// truth in position, with the stated information (simulation.h).
TEST_F(SimulateToolTest, WritesGpsPriors2dAnd3d) {
  for (const int dimension : {2, 3}) {
    SCOPED_TRACE(dimension);
    const auto run = RunCommand(
        kTool + " --dimension=" + std::to_string(dimension) +
        " --poses=200 --cycle_ratio=0.1 --gps_prior_every=10 --gps_sigma=0.5 "
        "--output='" + Path("gps.g2o") + "' --ground_truth='" +
        Path("truth.g2o") + "'");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_THAT(run.output, HasSubstr("20 GPS priors (every 10 poses"));
    PoseGraphFile noisy, truth;
    std::string error;
    ASSERT_TRUE(ReadPoseGraphFile(Path("gps.g2o"), &noisy, &error)) << error;
    ASSERT_TRUE(ReadPoseGraphFile(Path("truth.g2o"), &truth, &error)) << error;
    if (dimension == 2) {
      const auto& priors = noisy.graph2d.priors;
      ASSERT_EQ(priors.size(), 20u);
      double squared = 0.0;
      for (size_t p = 0; p < priors.size(); ++p) {
        EXPECT_EQ(priors[p].id, static_cast<int>(10 * p));
        const Pose2d& t = truth.graph2d.poses.at(priors[p].id);
        squared += std::pow(priors[p].x - t.x, 2) + std::pow(priors[p].y - t.y, 2);
        EXPECT_EQ(priors[p].yaw_radians, t.yaw_radians);
        EXPECT_EQ(priors[p].information(0, 0), 4.0);
        EXPECT_EQ(priors[p].information(2, 2), 1e-6);
      }
      // 40 squared N(0, 0.25) draws: their mean is 0.25 within a factor 2.
      EXPECT_GT(squared / 40, 0.125);
      EXPECT_LT(squared / 40, 0.5);
      EXPECT_EQ(truth.graph2d.priors.size(), 20u);
    } else {
      const auto& priors = noisy.graph3d.priors;
      ASSERT_EQ(priors.size(), 20u);
      for (const auto& prior : priors) {
        const Pose3d& t = truth.graph3d.poses.at(prior.id);
        EXPECT_LT((prior.t_w.p - t.p).norm(), 5 * 0.5 * std::sqrt(3.0));
        EXPECT_LT(prior.t_w.q.angularDistance(t.q), 1e-12);
        EXPECT_EQ(prior.information(3, 3), 1e-6);
      }
      EXPECT_THAT(Read("gps.g2o"),
                  HasSubstr("PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1\n"));
    }
  }
  const auto run = RunCommand(kTool + " --gps_prior_every=5 --gps_sigma=0 "
                                      "--output='" + Path("x.g2o") + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_FALSE(Exists("x.g2o"));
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

// The lines of OUT.false.txt after its header: (edge_index, id_begin, id_end).
struct FalseEdge {
  int index, id_begin, id_end;
};
std::vector<FalseEdge> ParseFalseList(const std::string& contents) {
  std::istringstream in(contents);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "# edge_index id_begin id_end");
  std::vector<FalseEdge> edges;
  FalseEdge edge;
  while (in >> edge.index >> edge.id_begin >> edge.id_end) {
    edges.push_back(edge);
  }
  return edges;
}

TEST_F(SimulateToolTest, CorruptAppendsListedFalseLoopClosures2d) {
  ASSERT_EQ(RunCommand(kTool + " --poses=200 --cycle_ratio=0.1 --seed=2 "
                               "--output='" +
                       Path("sim.g2o") + "'")
                .exit_code,
            0);
  const std::string corrupt = kTool + " --corrupt='" + Path("sim.g2o") +
                              "' --outliers=20 --outlier_mode=group "
                              "--group_size=5 --seed=3 --output=";
  const auto run = RunCommand(corrupt + "'" + Path("out.g2o") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("Added 20 group false loop closures"));

  PoseGraph2d input, output;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph2d(Path("sim.g2o"), &input, &error)) << error;
  ASSERT_TRUE(ReadPoseGraph2d(Path("out.g2o"), &output, &error)) << error;
  const size_t e = input.constraints.size();
  ASSERT_EQ(output.constraints.size(), e + 20);
  // The input's edges first, in order, with the same values (%.17g round
  // trips doubles exactly); the input's VERTEX poses kept.
  for (size_t k = 0; k < e; ++k) {
    const Constraint2d& a = input.constraints[k];
    const Constraint2d& b = output.constraints[k];
    EXPECT_TRUE(a.id_begin == b.id_begin && a.id_end == b.id_end &&
                a.x == b.x && a.y == b.y && a.yaw_radians == b.yaw_radians &&
                a.information == b.information)
        << k;
  }
  ASSERT_EQ(output.poses.size(), input.poses.size());
  for (const auto& [id, pose] : input.poses) {
    EXPECT_EQ(output.poses.at(id).x, pose.x);
    EXPECT_EQ(output.poses.at(id).yaw_radians, pose.yaw_radians);
  }
  // The list names exactly the last 20 edges.
  const auto listed = ParseFalseList(Read("out.g2o.false.txt"));
  ASSERT_EQ(listed.size(), 20u);
  for (size_t f = 0; f < listed.size(); ++f) {
    EXPECT_EQ(listed[f].index, static_cast<int>(e + f));
    EXPECT_EQ(listed[f].id_begin, output.constraints[e + f].id_begin);
    EXPECT_EQ(listed[f].id_end, output.constraints[e + f].id_end);
  }
  // A seed gives the same files.
  ASSERT_EQ(RunCommand(corrupt + "'" + Path("again.g2o") + "'").exit_code, 0);
  EXPECT_EQ(Read("again.g2o"), Read("out.g2o"));
  EXPECT_EQ(Read("again.g2o.false.txt"), Read("out.g2o.false.txt"));
}

TEST_F(SimulateToolTest, CorruptComposesPosesForAnEdgesOnlyInput3d) {
  // A chain of 6 poses, one meter apart, without VERTEX lines.
  std::string edges;
  for (int i = 0; i < 5; ++i) {
    edges += "EDGE_SE3:QUAT " + std::to_string(i) + " " +
             std::to_string(i + 1) +
             " 1 0 0 0 0 0 1 1 0 0 0 0 0 1 0 0 0 0 1 0 0 0 1 0 0 1 0 1\n";
  }
  std::ofstream(Path("chain.g2o")) << edges;
  const auto run = RunCommand(kTool + " --corrupt='" + Path("chain.g2o") +
                              "' --outliers=7 --outlier_mode=local --output='" +
                              Path("out3.g2o") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  PoseGraph3d output;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph3d(Path("out3.g2o"), &output, &error)) << error;
  ASSERT_TRUE(output.has_vertices);
  ASSERT_EQ(output.poses.size(), 6u);
  EXPECT_NEAR(output.poses.at(5).p.x(), 5.0, 1e-12);
  ASSERT_EQ(output.constraints.size(), 12u);
  const auto listed = ParseFalseList(Read("out3.g2o.false.txt"));
  ASSERT_EQ(listed.size(), 7u);
  for (size_t f = 0; f < listed.size(); ++f) {
    EXPECT_EQ(listed[f].index, static_cast<int>(5 + f));
    EXPECT_EQ(listed[f].id_begin, output.constraints[5 + f].id_begin);
    EXPECT_EQ(listed[f].id_end, output.constraints[5 + f].id_end);
  }
}

TEST_F(SimulateToolTest, CorruptScalesEveryInformationMatrix) {
  ASSERT_EQ(RunCommand(kTool + " --dimension=3 --poses=60 --cycle_ratio=0.1 "
                               "--seed=4 --gps_prior_every=10 --output='" +
                       Path("sim3.g2o") + "'")
                .exit_code,
            0);
  const auto run = RunCommand(kTool + " --corrupt='" + Path("sim3.g2o") +
                              "' --outliers=5 --information_scale=4 "
                              "--output='" + Path("scaled.g2o") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  PoseGraph3d input, output;
  std::string error;
  ASSERT_TRUE(ReadPoseGraph3d(Path("sim3.g2o"), &input, &error)) << error;
  ASSERT_TRUE(ReadPoseGraph3d(Path("scaled.g2o"), &output, &error)) << error;
  const size_t e = input.constraints.size();
  ASSERT_EQ(output.constraints.size(), e + 5);
  for (size_t k = 0; k < e; ++k) {
    const Constraint3d& a = input.constraints[k];
    const Constraint3d& b = output.constraints[k];
    EXPECT_TRUE(a.id_begin == b.id_begin && a.id_end == b.id_end &&
                a.t_be.p == b.t_be.p)
        << k;
    EXPECT_LE((b.information - 4.0 * a.information).norm(),
              1e-12 * a.information.norm())
        << k;
  }
  // The false edges copy the first loop closure's information, scaled too.
  size_t first_loop_closure = 0;
  while (IsOdometry(input.constraints[first_loop_closure].id_begin,
                    input.constraints[first_loop_closure].id_end)) {
    ++first_loop_closure;
  }
  const auto& stated = input.constraints[first_loop_closure].information;
  for (size_t k = e; k < output.constraints.size(); ++k) {
    EXPECT_LE((output.constraints[k].information - 4.0 * stated).norm(),
              1e-12 * stated.norm())
        << k;
  }
  ASSERT_FALSE(input.priors.empty());
  ASSERT_EQ(output.priors.size(), input.priors.size());
  for (size_t k = 0; k < input.priors.size(); ++k) {
    EXPECT_LE((output.priors[k].information - 4.0 * input.priors[k].information)
                  .norm(),
              1e-12 * input.priors[k].information.norm())
        << k;
  }
}

TEST_F(SimulateToolTest, CorruptBadOptionsFailAndWriteNothing) {
  std::ofstream(Path("in.g2o"))
      << "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n"
         "EDGE_SE2 2 3 1 0 0 1 0 0 1 0 1\n";
  const std::string in = " --corrupt='" + Path("in.g2o") + "'";
  for (const std::string& options :
       {in + " --outlier_mode=grouped", in + " --outlier_mode=group",
        in + " --outliers=-1", in + " --outliers=3 --outlier_mode=group "
        "--group_size=2", in + " --dimension=3",
        in + " --ground_truth=t.txt",
        in + " --information_scale=0", in + " --information_scale=-2",
        in + " --information_scale=nan", in + " --information_scale=inf",
        std::string(" --information_scale=2"),
        std::string(" --corrupt=/nonexistent/in.g2o")}) {
    SCOPED_TRACE(options);
    const auto run =
        RunCommand(kTool + options + " --output='" + Path("x.g2o") + "'");
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_THAT(run.output, HasSubstr("ERROR: "));
    EXPECT_FALSE(Exists("x.g2o"));
    EXPECT_FALSE(Exists("x.g2o.false.txt"));
  }
}

}  // namespace
}  // namespace cbpgo
