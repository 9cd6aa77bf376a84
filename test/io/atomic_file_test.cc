#include "cbpgo/io/atomic_file.h"

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "gtest/gtest.h"

namespace cbpgo {
namespace {

std::string MakeTemporaryDirectory() {
  char pattern[] = "/tmp/cbpgo_atomic_file_test_XXXXXX";
  const char* directory = mkdtemp(pattern);
  EXPECT_NE(directory, nullptr);
  return directory;
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path);
  std::stringstream contents;
  contents << in.rdbuf();
  return contents.str();
}

int CountEntries(const std::string& directory) {
  int count = 0;
  DIR* dir = opendir(directory.c_str());
  while (dirent* entry = readdir(dir)) {
    const std::string name = entry->d_name;
    if (name != "." && name != "..") ++count;
  }
  closedir(dir);
  return count;
}

TEST(WriteFileAtomically, WritesAndReplacesWithoutLeavingTemporaries) {
  const std::string directory = MakeTemporaryDirectory();
  const std::string path = directory + "/out.txt";
  std::string error;
  ASSERT_TRUE(WriteFileAtomically(path, "first\n", &error)) << error;
  EXPECT_EQ(ReadAll(path), "first\n");
  ASSERT_TRUE(WriteFileAtomically(path, std::string(1 << 20, 'x'), &error))
      << error;
  EXPECT_EQ(ReadAll(path).size(), size_t{1} << 20);
  EXPECT_EQ(CountEntries(directory), 1);
  struct stat info;
  ASSERT_EQ(stat(path.c_str(), &info), 0);
  EXPECT_TRUE(info.st_mode & S_IRUSR);
  EXPECT_TRUE(info.st_mode & S_IRGRP);  // not mkstemp's 0600
  unlink(path.c_str());
  rmdir(directory.c_str());
}

TEST(WriteFileAtomically, FailureNamesThePathAndKeepsThePreviousFile) {
  std::string error;
  EXPECT_FALSE(WriteFileAtomically("/nonexistent_directory_cbpgo/out.txt",
                                   "data", &error));
  EXPECT_NE(error.find("/nonexistent_directory_cbpgo/out.txt"),
            std::string::npos);

  // A directory in the way of the rename: the old entry must stay intact.
  const std::string directory = MakeTemporaryDirectory();
  const std::string blocked = directory + "/blocked";
  ASSERT_EQ(mkdir(blocked.c_str(), 0755), 0);
  ASSERT_EQ(mkdir((blocked + "/child").c_str(), 0755), 0);
  EXPECT_FALSE(WriteFileAtomically(blocked, "data", &error));
  struct stat info;
  ASSERT_EQ(stat(blocked.c_str(), &info), 0);
  EXPECT_TRUE(S_ISDIR(info.st_mode));
  EXPECT_EQ(CountEntries(directory), 1);  // no temporary left behind
  rmdir((blocked + "/child").c_str());
  rmdir(blocked.c_str());
  rmdir(directory.c_str());
}

}  // namespace
}  // namespace cbpgo
