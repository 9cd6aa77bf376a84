// Every command-line tool answers --help, --helpshort and -h with its usage
// and its own flags first (examples/common/tool_flags.h), not with glog's.

#include <unistd.h>

#include <sstream>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/tools/run_command.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
using testing::RunCommand;

struct Tool {
  std::string path;  // relative to the build directory
  std::string usage;     // the start of its usage message
  std::string own_flag;  // a flag defined in its own source
};

const std::vector<Tool>& Tools() {
  static const auto* tools = new std::vector<Tool>{
      {"examples/pose_graph/cbpgo_pose_graph_2d", "Pose graph optimization",
       "--input"},
      {"examples/pose_graph/cbpgo_pose_graph_3d", "Pose graph optimization",
       "--input"},
      {"examples/simulate/cbpgo_simulate", "cbpgo_simulate", "--corrupt"},
      {"examples/objective/cbpgo_objective", "cbpgo_objective", "--input"},
      {"examples/incremental/cbpgo_incremental", "cbpgo_incremental",
       "--batch_size"},
      {"examples/mcb/cbpgo_mcb", "cbpgo_mcb", "--input"},
      {"examples/benchmark/mcb_benchmark", "mcb_benchmark", "--repetitions"},
      {"examples/benchmark/cbpgo_monte_carlo", "cbpgo_monte_carlo",
       "--input"},
  };
  return *tools;
}

// The first `n` lines of `text`.
std::string Head(const std::string& text, int n) {
  std::istringstream in(text);
  std::string line, head;
  for (int i = 0; i < n && std::getline(in, line); ++i) head += line + "\n";
  return head;
}

TEST(ToolHelpTest, HelpListsTheToolsOwnFlagsFirst) {
  for (const Tool& tool : Tools()) {
    const std::string path = CBPGO_BINARY_DIR "/" + tool.path;
    ASSERT_EQ(access(path.c_str(), X_OK), 0) << path << " is not built";
    for (const std::string request : {"--help", "--helpshort", "-h"}) {
      SCOPED_TRACE(tool.path + " " + request);
      const auto run = RunCommand(path + " " + request);
      EXPECT_EQ(run.exit_code, 0) << run.output;
      EXPECT_THAT(run.output, StartsWith(tool.usage));
      EXPECT_THAT(Head(run.output, 4), HasSubstr("Flags of "));
      EXPECT_THAT(Head(run.output, 40), HasSubstr(tool.own_flag + " ("));
      // No library flag at all; they are one --helpfull away.
      EXPECT_THAT(run.output, Not(HasSubstr("logtostderr")));
      EXPECT_THAT(run.output, Not(HasSubstr("No modules matched")));
      EXPECT_THAT(run.output, HasSubstr("--helpfull"));
    }
  }
}

TEST(ToolHelpTest, HelpfullStillListsTheLibraryFlags) {
  const auto run = RunCommand(CBPGO_BINARY_DIR
                              "/examples/simulate/cbpgo_simulate --helpfull");
  EXPECT_EQ(run.exit_code, 0);
  EXPECT_THAT(run.output, HasSubstr("logtostderr"));
  EXPECT_THAT(run.output, HasSubstr("corrupt"));
}

TEST(ToolHelpTest, HelpAfterDoubleDashIsAnArgument) {
  // gflags stops at "--": what follows is a positional argument, which
  // cbpgo_simulate refuses, instead of a help request.
  const auto run = RunCommand(CBPGO_BINARY_DIR
                              "/examples/simulate/cbpgo_simulate "
                              "--output=/nonexistent/x.g2o -- --help");
  EXPECT_EQ(run.exit_code, 1) << run.output;
  EXPECT_THAT(run.output, HasSubstr("ERROR: unexpected positional"));
}

}  // namespace
}  // namespace cbpgo
