// Running a command-line tool from a test: its exit status and its output.

#ifndef CBPGO_TEST_TOOLS_RUN_COMMAND_H_
#define CBPGO_TEST_TOOLS_RUN_COMMAND_H_

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace cbpgo {
namespace testing {

struct CommandResult {
  int exit_code = -1;  // -1 if the command could not run or was killed
  std::string output;  // stdout and stderr, interleaved
};

// Runs `command` with /bin/sh, capturing stdout and stderr.
inline CommandResult RunCommand(const std::string& command) {
  CommandResult result;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  char buffer[4096];
  size_t read = 0;
  while ((read = fread(buffer, 1, sizeof(buffer), pipe)) > 0) {
    result.output.append(buffer, read);
  }
  const int status = pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return result;
}

}  // namespace testing
}  // namespace cbpgo

#endif  // CBPGO_TEST_TOOLS_RUN_COMMAND_H_
