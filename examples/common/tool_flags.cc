#include "examples/common/tool_flags.h"

#include <cstdlib>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "gflags/gflags.h"

namespace cbpgo {
namespace {

bool IsHelpRequest(const char* argument) {
  for (const char* help :
       {"-h", "--help", "-help", "--helpshort", "-helpshort"}) {
    if (std::strcmp(argument, help) == 0) return true;
  }
  return false;
}

// gflags prints defaults as stored: a double with 17 digits ("0.1" as
// 0.10000000000000001). Six significant digits are what a reader wants.
std::string DefaultValue(const gflags::CommandLineFlagInfo& flag) {
  if (flag.type == "string") return "\"" + flag.default_value + "\"";
  if (flag.type == "double") {
    std::ostringstream value;
    value << std::stod(flag.default_value);
    return value.str();
  }
  return flag.default_value;
}

void PrintToolHelp(const char* tool_source_file, const char* program) {
  // (gflags learns the program's name only in ParseCommandLineFlags.)
  const char* slash = std::strrchr(program, '/');
  std::cout << gflags::ProgramUsage() << "\n\nFlags of "
            << (slash != nullptr ? slash + 1 : program) << ":\n";
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);  // sorted by file, then name
  int listed = 0;
  for (const gflags::CommandLineFlagInfo& flag : flags) {
    if (flag.filename != tool_source_file) continue;
    std::cout << "  --" << flag.name << " (" << flag.type
              << ", default: " << DefaultValue(flag) << ")\n      "
              << flag.description
              << "\n";
    ++listed;
  }
  if (listed == 0) std::cout << "  (none)\n";
  std::cout << "\nRun with --helpfull for all flags, including those of the "
               "libraries (glog, gflags).\n";
  std::cout.flush();
}

}  // namespace

void ParseToolFlags(const char* tool_source_file, int* argc, char*** argv) {
  for (int i = 1; i < *argc; ++i) {
    const char* argument = (*argv)[i];
    if (std::strcmp(argument, "--") == 0) break;  // gflags stops there too
    if (IsHelpRequest(argument)) {
      PrintToolHelp(tool_source_file, (*argv)[0]);
      std::exit(0);
    }
    // gflags' own --helpfull would exit with status 1; asking for help is
    // not an error.
    if (std::strcmp(argument, "--helpfull") == 0 ||
        std::strcmp(argument, "-helpfull") == 0) {
      gflags::ShowUsageWithFlags((*argv)[0]);
      std::exit(0);
    }
  }
  gflags::ParseCommandLineFlags(argc, argv, true);
}

}  // namespace cbpgo
