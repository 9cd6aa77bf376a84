// A fresh /tmp directory per tool test, removed afterwards, with helpers to
// name, find and read the files a tool writes there.

#ifndef CBPGO_TEST_TOOLS_TOOL_TEST_DIRECTORY_H_
#define CBPGO_TEST_TOOLS_TOOL_TEST_DIRECTORY_H_

#include <stdlib.h>
#include <sys/stat.h>

#include <fstream>
#include <sstream>
#include <string>

#include "gtest/gtest.h"
#include "test/tools/run_command.h"

namespace cbpgo {
namespace testing {

class ToolTestDirectory : public ::testing::Test {
 protected:
  void SetUp() override {
    char pattern[] = "/tmp/cbpgo_tool_test_XXXXXX";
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
  std::string Read(const std::string& name) const {
    std::ifstream in(Path(name));
    std::stringstream contents;
    contents << in.rdbuf();
    return contents.str();
  }

  std::string directory_;
};

}  // namespace testing
}  // namespace cbpgo

#endif  // CBPGO_TEST_TOOLS_TOOL_TEST_DIRECTORY_H_
