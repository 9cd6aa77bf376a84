// End-to-end tests of cbpgo_pose_graph_2d / _3d: the drop-in contract with
// Ceres' examples (flag, output files, formats) and the bad-input contract
// (one clear line naming the file and line, non-zero exit, nothing written).

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "test/tools/run_command.h"

namespace cbpgo {
namespace {

const std::string kTool2d =
    CBPGO_BINARY_DIR "/examples/pose_graph/cbpgo_pose_graph_2d";
const std::string kTool3d =
    CBPGO_BINARY_DIR "/examples/pose_graph/cbpgo_pose_graph_3d";
const std::string kObjective =
    CBPGO_BINARY_DIR "/examples/objective/cbpgo_objective";

using ::cbpgo::testing::CommandResult;
using ::cbpgo::testing::RunCommand;

class PoseGraphToolTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/cbpgo_tool_test_XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    directory_ = pattern;
  }
  void TearDown() override {
    RunCommand("rm -rf '" + directory_ + "'");
  }

  std::string Write(const std::string& name, const std::string& contents) {
    const std::string path = directory_ + "/" + name;
    std::ofstream(path) << contents;
    return path;
  }

  bool Exists(const std::string& name) const {
    struct stat info;
    return stat((directory_ + "/" + name).c_str(), &info) == 0;
  }

  std::string Read(const std::string& name) const {
    std::ifstream in(directory_ + "/" + name);
    std::stringstream contents;
    contents << in.rdbuf();
    return contents.str();
  }

  // The line of vertex `id` in poses_optimized.txt ("" if none).
  std::string OptimizedPoseLine(int id) const {
    std::istringstream optimized(Read("poses_optimized.txt"));
    const std::string prefix = std::to_string(id) + " ";
    std::string line;
    while (std::getline(optimized, line)) {
      if (line.rfind(prefix, 0) == 0) return line;
    }
    return "";
  }

  CommandResult Tool(const std::string& tool, const std::string& arguments) {
    return RunCommand(tool + " --progress=false --output_dir='" + directory_ +
                      "' " + arguments);
  }

  std::string directory_;
};

// A square with one diagonal: 4 poses, 5 edges, nu = 2.
const char kSquare2d[] =
    "VERTEX_SE2 0 0 0 0\n"
    "VERTEX_SE2 1 1 0 1.5707963\n"
    "VERTEX_SE2 2 1 1 3.1415926\n"
    "VERTEX_SE2 3 0 1 -1.5707963\n"
    "EDGE_SE2 0 1 1.01 0 1.57 100 0 0 100 0 1000\n"
    "EDGE_SE2 1 2 1 0.02 1.58 100 0 0 100 0 1000\n"
    "EDGE_SE2 2 3 0.99 0 1.56 100 0 0 100 0 1000\n"
    "EDGE_SE2 3 0 1 0 1.57 100 0 0 100 0 1000\n"
    "EDGE_SE2 0 2 1.41 1.42 3.14 100 0 0 100 0 1000\n";

TEST_F(PoseGraphToolTest, SolvesAndWritesTheCeresExampleOutputs) {
  const std::string input = Write("square.g2o", kSquare2d);
  for (const std::string method : {"cb-mcb", "cb-fcb", "vb"}) {
    const CommandResult run = Tool(kTool2d, "--input='" + input + "' --method=" + method +
                                      " --summary_json='" + directory_ +
                                      "/summary.json'");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("CONVERGENCE"), std::string::npos);
    // Ceres' 2D format: "id x y yaw_radians", one pose per line.
    std::istringstream optimized(Read("poses_optimized.txt"));
    int lines = 0, id = 0;
    double x, y, yaw;
    while (optimized >> id >> x >> y >> yaw) ++lines;
    EXPECT_EQ(lines, 4);
    EXPECT_TRUE(Exists("poses_original.txt"));
    const std::string json = Read("summary.json");
    for (const std::string& key :
         {"\"method\":\"" + method + "\"", std::string("\"nu\":2"),
          std::string("\"vertices\":4"), std::string("\"edges\":5"),
          std::string("\"converged\":true"), std::string("\"iterations_log\""),
          std::string("\"final_cost\""), std::string("\"seconds\"")}) {
      EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
    }
  }
}

TEST_F(PoseGraphToolTest, BadInputNamesFileAndLineAndWritesNothing) {
  const std::string input =
      Write("bad.g2o",
            "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0\n");
  const CommandResult run = Tool(kTool2d, "--input='" + input + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("bad.g2o:3:"), std::string::npos) << run.output;
  EXPECT_FALSE(Exists("poses_optimized.txt"));
}

TEST_F(PoseGraphToolTest, RejectsMissingFileWrongDimensionAndUnknownFlags) {
  CommandResult run = Tool(kTool3d, "--input=/nonexistent/graph.g2o");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("/nonexistent/graph.g2o"), std::string::npos);

  const std::string input = Write("square.g2o", kSquare2d);
  run = Tool(kTool3d, "--input='" + input + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("square.g2o"), std::string::npos) << run.output;

  run = Tool(kTool2d, "--input='" + input + "' --method=gauss");
  EXPECT_EQ(run.exit_code, 1);
  EXPECT_NE(run.output.find("--method"), std::string::npos);
  EXPECT_FALSE(Exists("poses_optimized.txt"));
}

// kSquare2d with FIX 1 and two priors; one line of an unsupported
// constraint type.
TEST_F(PoseGraphToolTest, SolvesWithFixAndPriorsAndCountsThem) {
  const std::string input = Write(
      "square_fix.g2o",
      std::string(kSquare2d) +
          "FIX 1\n"
          "EDGE_SE2_PRIOR 0 0.01 -0.02 0.01 50 0 0 50 0 500\n"
          "EDGE_SE2_PRIOR 2 1.02 1.01 3.13 50 0 0 50 0 500\n");
  for (const std::string method : {"cb-mcb", "cb-fcb", "vb"}) {
    SCOPED_TRACE(method);
    const CommandResult run =
        Tool(kTool2d, "--input='" + input + "' --method=" + method +
                          " --summary_json='" + directory_ +
                          "/summary.json' --output_g2o='" + directory_ +
                          "/out.g2o'");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("Fixed vertices                    1"),
              std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("Priors                            2"),
              std::string::npos)
        << run.output;
    // nu of the contracted graph: ground + 3 free vertices, 5 edges + 2
    // priors.
    const std::string json = Read("summary.json");
    for (const std::string key :
         {"\"fixed_vertices\":1", "\"priors\":2", "\"vertices\":4",
          "\"edges\":5", "\"nu\":4", "\"skipped_constraint_lines\":{}"}) {
      EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
    }
    // Vertex 1 is where its VERTEX line puts it, to the last digit.
    EXPECT_EQ(OptimizedPoseLine(1), "1 1 0 1.5707963");
    // cbpgo_objective scores the result with the prior terms: final_cost.
    const size_t at = json.find("\"final_cost\":");
    ASSERT_NE(at, std::string::npos);
    const double final_cost = std::strtod(json.c_str() + at + 13, nullptr);
    const CommandResult score =
        RunCommand(kObjective + " --input='" + input + "' --poses='" +
                   directory_ + "/poses_optimized.txt'");
    ASSERT_EQ(score.exit_code, 0) << score.output;
    EXPECT_NEAR(std::strtod(score.output.c_str(), nullptr), final_cost,
                1e-9 * final_cost)
        << score.output;
    const std::string g2o = Read("out.g2o");
    EXPECT_NE(g2o.find("FIX 1\n"), std::string::npos) << g2o;
    EXPECT_NE(g2o.find("EDGE_SE2_PRIOR 2 1.02 1.01 3.1299999"), std::string::npos)
        << g2o;
  }
}

TEST_F(PoseGraphToolTest, Se3PriorsWithIdentityOffsetAndRobustMode) {
  const std::string information =
      " 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 1000 0 0 1000 0 1000";
  std::string graph;
  for (int i = 0; i < 4; ++i) {
    graph += "VERTEX_SE3:QUAT " + std::to_string(i) + " " +
             std::to_string(i) + " 0 0 0 0 0 1\n";
  }
  for (int i = 0; i < 3; ++i) {
    graph += "EDGE_SE3:QUAT " + std::to_string(i) + " " +
             std::to_string(i + 1) + " 1.01 0.02 0 0 0 0.01 1" + information +
             "\n";
  }
  graph += "PARAMS_SE3OFFSET 0 0 0 0 0 0 0 1\n";
  graph += "EDGE_SE3_PRIOR 0 0 0 0 0 0 0 0 1" + information + "\n";
  graph += "EDGE_SE3_PRIOR 3 0 2.9 0.1 0 0 0 0 1" + information + "\n";
  graph += "EDGE_SE3_XYZ 0 7 1 2 3 1 0 0 1 0 1\n";
  const std::string input = Write("priors3d.g2o", graph);
  CommandResult run = Tool(kTool3d, "--input='" + input +
                                        "' --summary_json='" + directory_ +
                                        "/summary.json'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("Skipped EDGE_SE3_XYZ lines        1"),
            std::string::npos)
      << run.output;
  std::string json = Read("summary.json");
  for (const std::string key :
       {"\"priors\":2", "\"fixed_vertices\":0", "\"nu\":1",
        "\"skipped_constraint_lines\":{\"EDGE_SE3_XYZ\":1}"}) {
    EXPECT_NE(json.find(key), std::string::npos) << key << " in " << json;
  }
  // --robust: the priors are tested like loop closures; their rows follow
  // the edges' in the edge report.
  run = Tool(kTool3d, "--input='" + input + "' --robust --edge_report='" +
                          directory_ + "/edges.csv'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string csv = Read("edges.csv");
  EXPECT_NE(csv.find("\n3,-1,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\n4,-1,3,"), std::string::npos) << csv;
}

TEST_F(PoseGraphToolTest, FixWithoutVertexLinesHoldsTheComposedPose) {
  const std::string input = Write(
      "novertex_fix.g2o",
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 0 2 2.2 0 0 1 0 0 1 0 1\nFIX 2\n");
  const CommandResult run = Tool(kTool2d, "--input='" + input + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  // 0 -> 1 -> 2 composed from the identity.
  EXPECT_EQ(OptimizedPoseLine(2), "2 2 0 0");
}

TEST_F(PoseGraphToolTest, RejectsADisconnectedGraphWithComponentSizes) {
  const std::string input = Write(
      "two.g2o",
      "EDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\nEDGE_SE2 1 2 1 0 0 1 0 0 1 0 1\n"
      "EDGE_SE2 5 6 1 0 0 1 0 0 1 0 1\n");
  const CommandResult run = Tool(kTool2d, "--input='" + input + "'");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("disconnected"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("3, 2"), std::string::npos) << run.output;
  EXPECT_FALSE(Exists("poses_optimized.txt"));
}

// The fields of every line of a file.
std::vector<std::vector<double>> Numbers(const std::string& text) {
  std::vector<std::vector<double>> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    lines.emplace_back();
    double value;
    while (fields >> value) lines.back().push_back(value);
  }
  return lines;
}

TEST_F(PoseGraphToolTest, CovarianceOutWritesALinePerPose) {
  const std::string input = Write("square.g2o", kSquare2d);
  const std::string out = directory_ + "/covariances.txt";
  CommandResult run =
      Tool(kTool2d, "--input='" + input + "' --covariance_out='" + out + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  std::vector<std::vector<double>> lines = Numbers(Read("covariances.txt"));
  ASSERT_EQ(lines.size(), 4u);
  for (size_t v = 0; v < lines.size(); ++v) {
    ASSERT_EQ(lines[v].size(), 10u);  // id + 3x3
    EXPECT_EQ(lines[v][0], v);
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(lines[v][1 + 3 * r + c], lines[v][1 + 3 * c + r]);
      }
      if (v == 0) {
        EXPECT_EQ(lines[v][1 + 4 * r], 0.0);  // the anchor
      } else {
        EXPECT_GT(lines[v][1 + 4 * r], 0.0);
      }
    }
  }

  run = Tool(kTool2d, "--input='" + input + "' --method=vb --covariance_out='" +
                          out + "' --covariance_ids=3,1");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  lines = Numbers(Read("covariances.txt"));
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_EQ(lines[0][0], 1);
  EXPECT_EQ(lines[1][0], 3);

  RunCommand("rm -f '" + directory_ + "'/*.txt");
  run = Tool(kTool2d, "--input='" + input + "' --covariance_out='" + out +
                          "' --covariance_ids=1,9");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("vertex 9 is not in the graph"), std::string::npos)
      << run.output;
  EXPECT_FALSE(Exists("covariances.txt"));
  EXPECT_FALSE(Exists("poses_optimized.txt"));

  run = Tool(kTool2d, "--input='" + input + "' --covariance_out='" + out +
                          "' --covariance_ids=1,x");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("--covariance_ids"), std::string::npos);
}

TEST_F(PoseGraphToolTest, CovarianceOut3dHas36Values) {
  const std::string input = Write(
      "chain.g2o",
      "EDGE_SE3:QUAT 0 1 1 0 0 0 0 0.1 0.995 100 0 0 0 0 0 100 0 0 0 0 100 0 "
      "0 0 400 0 0 400 0 400\n"
      "EDGE_SE3:QUAT 1 2 1 0 0 0 0.1 0 0.995 100 0 0 0 0 0 100 0 0 0 0 100 0 "
      "0 0 400 0 0 400 0 400\n"
      "EDGE_SE3:QUAT 0 2 2 0 0 0 0.1 0.1 0.99 100 0 0 0 0 0 100 0 0 0 0 100 0 "
      "0 0 400 0 0 400 0 400\n");
  const std::string out = directory_ + "/covariances.txt";
  const CommandResult run =
      Tool(kTool3d, "--input='" + input + "' --covariance_out='" + out +
                        "' --covariance_ids=2");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::vector<std::vector<double>> lines =
      Numbers(Read("covariances.txt"));
  ASSERT_EQ(lines.size(), 1u);
  ASSERT_EQ(lines[0].size(), 37u);
  EXPECT_EQ(lines[0][0], 2);
  EXPECT_GT(lines[0][1], 0.0);
}

// A 40 x 40 grid (1600 poses, 3120 edges, nu = 1521): its minimum cycle basis
// (Horton candidates) and its fundamental basis (cycles up to ~80 edges) need
// several MiB, so --max_memory_mb=1 stops both with exit 1 and a message
// naming the need and the cap, before allocating it, and writes nothing.
TEST_F(PoseGraphToolTest, MaxMemoryCapEndsWithAClearMessage) {
  std::ostringstream grid;
  const int side = 40;
  for (int r = 0; r < side; ++r) {
    for (int c = 0; c < side; ++c) {
      const int id = r * side + c;
      if (c + 1 < side) {
        grid << "EDGE_SE2 " << id << " " << id + 1
             << " 1 0 0 100 0 0 100 0 1000\n";
      }
      if (r + 1 < side) {
        grid << "EDGE_SE2 " << id << " " << id + side
             << " 0 1 0 100 0 0 100 0 1000\n";
      }
    }
  }
  const std::string input = Write("grid.g2o", grid.str());
  for (const std::string method : {"cb-mcb", "cb-fcb"}) {
    SCOPED_TRACE(method);
    const CommandResult run =
        Tool(kTool2d, "--input='" + input + "' --method=" + method +
                          " --max_memory_mb=1");
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_NE(run.output.find("needs more memory than allowed"),
              std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("MiB > max_memory_bytes 1 MiB"),
              std::string::npos)
        << run.output;
    EXPECT_FALSE(Exists("poses_optimized.txt"));
  }
  const CommandResult run =
      Tool(kTool2d, "--input='" + input + "' --max_memory_mb=0");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("--max_memory_mb"), std::string::npos);
  // Without the cap the grid solves (exactly: the measurements agree).
  const CommandResult solved = Tool(kTool2d, "--input='" + input + "'");
  EXPECT_EQ(solved.exit_code, 0) << solved.output;
}

TEST_F(PoseGraphToolTest, NonConvergenceHasItsOwnExitStatus) {
  const std::string input = Write("square.g2o", kSquare2d);
  const CommandResult run = Tool(kTool2d, "--input='" + input +
                                    "' --method=vb --max_num_iterations=0");
  EXPECT_EQ(run.exit_code, 2) << run.output;
  EXPECT_TRUE(Exists("poses_optimized.txt"));
}

TEST_F(PoseGraphToolTest, RejectsUnknownLossAndBadScale) {
  const std::string input = Write("square.g2o", kSquare2d);
  CommandResult run = Tool(kTool2d, "--input='" + input + "' --loss=l2");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_NE(run.output.find("unknown loss 'l2'"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("huber|cauchy"), std::string::npos) << run.output;
  for (const std::string scale : {"-2", "nan", "inf"}) {
    run = Tool(kTool3d, "--loss=huber --loss_scale=" + scale);
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_NE(run.output.find("--loss_scale"), std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("positive"), std::string::npos) << run.output;
  }
  EXPECT_FALSE(Exists("poses_optimized.txt"));
}

// 24 poses on a circle of radius 5, exact odometry and exact loop closures
// i -> i + 2, except one loop closure replaced by a wrong pose: with
// --loss=cauchy the poses are the true ones, without a loss they are not.
TEST_F(PoseGraphToolTest, CauchyLossRejectsAWrongLoopClosure) {
  constexpr int kPoses = 24;
  auto pose = [](int i, double* x, double* y, double* yaw) {
    const double theta = 2.0 * M_PI * i / kPoses;
    *x = 5.0 * std::sin(theta);
    *y = 5.0 * (1.0 - std::cos(theta));
    *yaw = theta;
  };
  std::ostringstream g2o;
  auto edge = [&](int i, int j) {
    double xi, yi, ai, xj, yj, aj;
    pose(i % kPoses, &xi, &yi, &ai);
    pose(j % kPoses, &xj, &yj, &aj);
    const double dx = std::cos(ai) * (xj - xi) + std::sin(ai) * (yj - yi);
    const double dy = -std::sin(ai) * (xj - xi) + std::cos(ai) * (yj - yi);
    const double da = std::remainder(aj - ai, 2.0 * M_PI);
    g2o << "EDGE_SE2 " << i % kPoses << " " << j % kPoses << " ";
    if (i == 6 && j == 8) {
      g2o << "3 -4 2";  // the wrong loop closure
    } else {
      g2o.precision(17);
      g2o << dx << " " << dy << " " << da;
    }
    g2o << " 100 0 0 100 0 1000\n";
  };
  for (int i = 0; i < kPoses; ++i) edge(i, i + 1);
  for (int i = 0; i < kPoses; i += 2) edge(i, i + 2);
  const std::string input = Write("ring.g2o", g2o.str());
  auto max_error = [&]() {
    std::istringstream optimized(Read("poses_optimized.txt"));
    int id = 0;
    double x, y, yaw, error = 0.0;
    while (optimized >> id >> x >> y >> yaw) {
      double tx, ty, tyaw;
      pose(id, &tx, &ty, &tyaw);
      error = std::max(error, std::hypot(x - tx, y - ty));
    }
    return error;
  };
  CommandResult run = Tool(kTool2d, "--input='" + input +
                                        "' --loss=cauchy --loss_scale=1 "
                                        "--summary_json='" +
                                        directory_ + "/summary.json'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("Final robust cost"), std::string::npos)
      << run.output;
  EXPECT_NE(run.output.find("Suspect edges restarted           1"),
            std::string::npos)
      << run.output;
  // Exact inliers: only the loss's residual pull on the outlier remains.
  EXPECT_LT(max_error(), 0.01);
  const std::string json = Read("summary.json");
  EXPECT_NE(json.find("\"robust_loss\":true"), std::string::npos) << json;
  EXPECT_NE(json.find("\"final_robust_cost\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"robust_cost\""), std::string::npos) << json;
  // Edge lines: 24 odometry, then the loop closures 0->2, 2->4, 4->6, 6->8.
  EXPECT_NE(json.find("\"rejected_edges\":[27]"), std::string::npos) << json;
  EXPECT_NE(run.output.find("Rejected edges (rho' < 1/4)       1"),
            std::string::npos)
      << run.output;

  run = Tool(kTool2d, "--input='" + input + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_GT(max_error(), 1.0);
}

TEST_F(PoseGraphToolTest, RunsTheBuiltInExampleWithoutArguments) {
  const CommandResult run = RunCommand("cd '" + directory_ + "' && " + kTool3d +
                             " --progress=false");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("built-in example"), std::string::npos);
  EXPECT_TRUE(Exists("poses_optimized.txt"));
}

// The loader must not look for the tools' libraries in the working
// directory: a build-tree RUNPATH of empty entries ("::::", CMake's padding
// for the install RPATH) made it, so a file named like one of them there
// stopped the tool ("libglog.so.1: file too short") or would have been
// loaded in place of the system's.
TEST_F(PoseGraphToolTest, LoadsNoLibraryFromTheWorkingDirectory) {
  const std::string input = Write("square.g2o", kSquare2d);
  for (const char* library :
       {"libglog.so.1", "libgflags.so.2.2", "libcholmod.so.3",
        "liblapack.so.3", "libstdc++.so.6", "libm.so.6", "libc.so.6"}) {
    Write(library, "not a library\n");
  }
  const CommandResult run =
      RunCommand("cd '" + directory_ + "' && " + kTool2d +
                 " --progress=false --input='" + input + "'");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Exists("poses_optimized.txt"));
}

}  // namespace
}  // namespace cbpgo
