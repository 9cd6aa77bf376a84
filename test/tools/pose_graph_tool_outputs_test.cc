// The outputs of cbpgo_pose_graph_2d / _3d under stress: a run killed with
// SIGKILL at any moment (also in the middle of writing) never leaves a partial
// output file; non-finite values never reach an output; the TUM trajectory
// (--tum_out) and the cycle-consistency report (--report_cycles) outputs.

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/io/pose_graph_writer.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/tools/run_command.h"

extern char** environ;

namespace cbpgo {
namespace {

using ::cbpgo::testing::CommandResult;
using ::cbpgo::testing::RunCommand;
using ::testing::HasSubstr;
using Clock = std::chrono::steady_clock;

const std::string kTool2d =
    CBPGO_BINARY_DIR "/examples/pose_graph/cbpgo_pose_graph_2d";
const std::string kTool3d =
    CBPGO_BINARY_DIR "/examples/pose_graph/cbpgo_pose_graph_3d";
const std::string kSimulate =
    CBPGO_BINARY_DIR "/examples/simulate/cbpgo_simulate";

class PoseGraphToolOutputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/cbpgo_outputs_test_XXXXXX";
    ASSERT_NE(mkdtemp(pattern), nullptr);
    directory_ = pattern;
  }
  void TearDown() override { RunCommand("rm -rf '" + directory_ + "'"); }

  std::string Path(const std::string& name) const {
    return directory_ + "/" + name;
  }
  std::string Read(const std::string& name) const {
    std::ifstream in(Path(name), std::ios::binary);
    std::stringstream contents;
    contents << in.rdbuf();
    return contents.str();
  }
  bool Exists(const std::string& name) const {
    struct stat info;
    return stat(Path(name).c_str(), &info) == 0;
  }
  std::vector<std::string> List() const {
    std::vector<std::string> names;
    DIR* dir = opendir(directory_.c_str());
    if (dir == nullptr) return names;
    while (const dirent* entry = readdir(dir)) {
      const std::string name = entry->d_name;
      if (name != "." && name != "..") names.push_back(name);
    }
    closedir(dir);
    return names;
  }
  // Name -> (inode, size, modification time) of every file in the directory.
  std::map<std::string, std::tuple<ino_t, off_t, int64_t>> Snapshot() const {
    std::map<std::string, std::tuple<ino_t, off_t, int64_t>> files;
    for (const std::string& name : List()) {
      struct stat info;
      if (stat(Path(name).c_str(), &info) != 0) continue;
      files[name] = {
          info.st_ino, info.st_size,
          int64_t{info.st_mtim.tv_sec} * 1000000000 + info.st_mtim.tv_nsec};
    }
    return files;
  }
  bool HasTemporary() const {
    for (const std::string& name : List()) {
      if (name.find(".tmp.") != std::string::npos) return true;
    }
    return false;
  }

  std::string directory_;
};

// Starts `argv` with stdout and stderr to /dev/null; returns its pid.
pid_t Spawn(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const std::string& arg : argv)
    args.push_back(const_cast<char*>(arg.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  const int status =
      posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  return status == 0 ? pid : -1;
}

// SIGKILL at random moments of a run, and right after the tool starts writing
// (a file of the output directory appears or changes). After every kill the
// previous poses_optimized.txt is either byte-for-byte intact or replaced by
// a complete file (every line parses, one pose per vertex); the only strays
// allowed are the temporaries of WriteFileAtomically ("*.tmp.*": a SIGKILL
// cannot run clean-up code), never a partial target.
TEST_F(PoseGraphToolOutputsTest, SigkillNeverLeavesAPartialOutput) {
  constexpr int kNumPoses = 6000;
  const CommandResult simulated = RunCommand(
      kSimulate + " --dimension=3 --poses=" + std::to_string(kNumPoses) +
      " --cycle_ratio=0.05 --seed=5 --output='" + Path("graph.g2o") + "'");
  ASSERT_EQ(simulated.exit_code, 0) << simulated.output;
  // The previous result: complete, and distinguishable from any new one.
  MapOfPoses previous_poses;
  for (int id = 0; id < kNumPoses; ++id) previous_poses[id] = Pose3d();
  std::string error;
  ASSERT_TRUE(WritePoses(Path("poses_optimized.txt"), previous_poses, &error))
      << error;
  const std::vector<std::string> argv = {
      kTool3d,
      "--input=" + Path("graph.g2o"),
      "--output_dir=" + directory_,
      "--output_g2o=" + Path("optimized.g2o"),
      "--max_num_iterations=3",
      "--progress=false"};

  // A complete run: how long one takes (the range of the kill moments).
  const auto start = Clock::now();
  const pid_t reference = Spawn(argv);
  ASSERT_GT(reference, 0);
  int status = 0;
  ASSERT_EQ(waitpid(reference, &status, 0), reference);
  const double seconds =
      std::chrono::duration<double>(Clock::now() - start).count();
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_TRUE(WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 2)
      << "exit " << WEXITSTATUS(status);
  MapOfPoses poses;
  ASSERT_TRUE(ReadPoses(Path("poses_optimized.txt"), &poses, &error)) << error;
  ASSERT_EQ(static_cast<int>(poses.size()), kNumPoses);

  std::mt19937 rng(11);
  std::uniform_real_distribution<double> moment(0.0, 1.1 * seconds);
  std::uniform_int_distribution<int> extra_microseconds(0, 3000);
  int killed = 0, killed_while_writing = 0, intact = 0, replaced = 0,
      temporaries = 0;
  for (int run = 0; run < 12; ++run) {
    // Start from the identity poses again so that "intact" is recognizable.
    ASSERT_TRUE(
        WritePoses(Path("poses_optimized.txt"), previous_poses, &error));
    const std::string before = Read("poses_optimized.txt");
    const bool during_write = run % 2 == 1;
    const auto files_before = Snapshot();
    const pid_t pid = Spawn(argv);
    ASSERT_GT(pid, 0);
    bool reaped = false;
    if (during_write) {
      // Poll until the tool starts writing (any file of the directory
      // appears or changes), then kill within ~3 ms.
      const auto deadline =
          Clock::now() + std::chrono::duration<double>(5.0 * seconds + 5.0);
      bool seen = false;
      while (!seen && !reaped && Clock::now() < deadline) {
        reaped = waitpid(pid, &status, WNOHANG) == pid;
        seen = Snapshot() != files_before;
      }
      if (seen) {
        std::this_thread::sleep_for(
            std::chrono::microseconds(extra_microseconds(rng)));
      }
    } else {
      std::this_thread::sleep_for(std::chrono::duration<double>(moment(rng)));
    }
    if (!reaped) {
      kill(pid, SIGKILL);  // harmless if it already exited (a zombie)
      ASSERT_EQ(waitpid(pid, &status, 0), pid);
    }
    if (WIFSIGNALED(status)) {
      ++killed;
      killed_while_writing += during_write;
    }

    const std::string after = Read("poses_optimized.txt");
    if (after == before) {
      ++intact;
    } else {
      MapOfPoses written;
      ASSERT_TRUE(ReadPoses(Path("poses_optimized.txt"), &written, &error))
          << "run " << run << ": " << error;
      ASSERT_EQ(static_cast<int>(written.size()), kNumPoses) << "run " << run;
      ++replaced;
    }
    // The other outputs: absent or complete.
    for (const std::string name : {"poses_original.txt"}) {
      if (!Exists(name)) continue;
      MapOfPoses written;
      ASSERT_TRUE(ReadPoses(Path(name), &written, &error)) << error;
      EXPECT_EQ(static_cast<int>(written.size()), kNumPoses);
    }
    if (Exists("optimized.g2o")) {
      PoseGraph3d graph;
      ASSERT_TRUE(ReadPoseGraph3d(Path("optimized.g2o"), &graph, &error))
          << error;
      EXPECT_EQ(static_cast<int>(graph.poses.size()), kNumPoses);
    }
    for (const std::string& name : List()) {
      if (name.find(".tmp.") != std::string::npos) {
        ++temporaries;
        std::remove(Path(name).c_str());
        continue;
      }
      EXPECT_THAT(name,
                  ::testing::AnyOf("graph.g2o", "poses_original.txt",
                                   "poses_optimized.txt", "optimized.g2o"));
    }
  }
  std::printf(
      "[ measured ] run %.2f s; 12 kills: %d killed (%d while an output was "
      "being written), %d left the previous file intact, %d replaced it "
      "completely, %d stray temporaries\n",
      seconds, killed, killed_while_writing, intact, replaced, temporaries);
  EXPECT_GE(killed, 6);
  EXPECT_GE(killed_while_writing, 3);
}

// 2D: x = 1e308 twice along the odometry composes to x = inf, so the
// initial and the optimized poses are not finite: the tool must fail and
// write no pose file (and no half of one).
TEST_F(PoseGraphToolOutputsTest, NonFiniteValuesNeverReachAnOutputFile) {
  {
    std::ofstream(Path("overflow.g2o"))
        << "EDGE_SE2 0 1 1e308 0 0 1 0 0 1 0 1\n"
           "EDGE_SE2 1 2 1e308 0 0 1 0 0 1 0 1\n"
           "EDGE_SE2 2 0 1 0 0 1 0 0 1 0 1\n";
  }
  for (const std::string method : {"cb-mcb", "vb"}) {
    const CommandResult run =
        RunCommand(kTool2d + " --progress=false --method=" + method +
                   " --input='" + Path("overflow.g2o") + "' --output_dir='" +
                   directory_ + "' --tum_out='" + Path("t.tum") +
                   "' --output_g2o='" + Path("o.g2o") + "'");
    EXPECT_NE(run.exit_code, 0) << method << "\n" << run.output;
    for (const std::string name :
         {"poses_original.txt", "poses_optimized.txt", "t.tum", "o.g2o"}) {
      EXPECT_FALSE(Exists(name)) << method << ": " << name << "\n"
                                 << Read(name);
    }
    EXPECT_FALSE(HasTemporary());
  }
}

// The unit square 0 -> 1 -> 2 -> 3 -> 0 (each side (1, 0, pi/2) in the frame
// of its start) with the diagonal 0 -> 2; exact measurements. Its minimum
// cycle basis is the two triangles through the diagonal.
const char kSquare2d[] =
    "VERTEX_SE2 0 0 0 0\n"
    "VERTEX_SE2 1 1 0 1.5707963267948966\n"
    "VERTEX_SE2 2 1 1 3.141592653589793\n"
    "VERTEX_SE2 3 0 1 -1.5707963267948966\n"
    "EDGE_SE2 0 1 1 0 1.5707963267948966 100 0 0 100 0 1000\n"
    "EDGE_SE2 1 2 1 0 1.5707963267948966 100 0 0 100 0 1000\n"
    "EDGE_SE2 2 3 1 0 1.5707963267948966 100 0 0 100 0 1000\n"
    "EDGE_SE2 3 0 1 0 1.5707963267948966 100 0 0 100 0 1000\n"
    "EDGE_SE2 0 2 1 1 3.141592653589793 100 0 0 100 0 1000\n";

TEST_F(PoseGraphToolOutputsTest, WritesTumTrajectory) {
  {
    std::ofstream(Path("square.g2o")) << kSquare2d;
  }
  const CommandResult run =
      RunCommand(kTool2d + " --progress=false --input='" + Path("square.g2o") +
                 "' --output_dir='" + directory_ + "' --tum_out='" +
                 Path("trajectory.tum") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  MapOfPoses2d optimized;
  MapOfPoses tum;
  std::string error;
  ASSERT_TRUE(ReadPoses(Path("poses_optimized.txt"), &optimized, &error))
      << error;
  ASSERT_TRUE(ReadPoses(Path("trajectory.tum"), &tum, &error)) << error;
  ASSERT_EQ(tum.size(), optimized.size());
  for (const auto& [id, pose] : optimized) {
    EXPECT_EQ(tum[id].p, Eigen::Vector3d(pose.x, pose.y, 0.0));
    EXPECT_NEAR(tum[id].q.angularDistance(Eigen::Quaterniond(Eigen::AngleAxisd(
                    pose.yaw_radians, Eigen::Vector3d::UnitZ()))),
                0.0, 1e-12);
  }
  const CommandResult bad = RunCommand(
      kTool2d + " --progress=false --input='" + Path("square.g2o") +
      "' --output_dir='" + directory_ + "' --tum_out=/nonexistent/dir/t.tum");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output, HasSubstr("/nonexistent/dir/t.tum"));
}

TEST_F(PoseGraphToolOutputsTest, CreatesAMissingOutputDirectory) {
  {
    std::ofstream(Path("square.g2o")) << kSquare2d;
  }
  const CommandResult run =
      RunCommand(kTool2d + " --progress=false --input='" + Path("square.g2o") +
                 "' --output_dir='" + Path("new/sub") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(Exists("new/sub/poses_original.txt"));
  EXPECT_TRUE(Exists("new/sub/poses_optimized.txt"));
  // A path that cannot be a directory fails before the solve, naming it.
  const CommandResult bad = RunCommand(
      kTool2d + " --progress=false --input='" + Path("square.g2o") +
      "' --output_dir='" + Path("square.g2o") + "'");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.output,
              HasSubstr(Path("square.g2o") + ": exists and is not a directory"));
}

TEST_F(PoseGraphToolOutputsTest, ReportsInconsistentCycles) {
  // The loop closure 3 -> 0 is wrong by 1 m: the triangle through it is
  // flagged, the other one is not. Of the two edges on the flagged triangle
  // only (2 -> 3 and 3 -> 0), the loop closure is the suspect.
  std::string contents = kSquare2d;
  contents.replace(contents.find("EDGE_SE2 3 0 1 0"), 16, "EDGE_SE2 3 0 2 0");
  {
    std::ofstream(Path("wrong.g2o")) << contents;
  }
  const CommandResult run =
      RunCommand(kTool2d + " --progress=false --input='" + Path("wrong.g2o") +
                 "' --output_dir='" + directory_ + "' --report_cycles='" +
                 Path("cycles.csv") + "'");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_THAT(run.output, HasSubstr("2 cycles, 1 flagged"));
  const std::string csv = Read("cycles.csv");
  EXPECT_THAT(csv, HasSubstr("\nsuspect,1,3,3,0,1,1,1\n"));
  int cycles = 0, flagged = 0;
  std::istringstream lines(csv);
  for (std::string line; std::getline(lines, line);) {
    if (line.rfind("cycle,", 0) != 0) continue;
    ++cycles;
    std::vector<std::string> fields;
    std::stringstream fields_in(line);
    for (std::string field; std::getline(fields_in, field, ',');) {
      fields.push_back(field);
    }
    ASSERT_EQ(fields.size(), 7u) << line;
    flagged += fields[4] == "1";
  }
  EXPECT_EQ(cycles, 2);
  EXPECT_EQ(flagged, 1);
}

}  // namespace
}  // namespace cbpgo
