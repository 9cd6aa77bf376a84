// Locating the standard g2o datasets for the dataset tests.
//
// The datasets are never part of the repository: they are read from
// $CBPGO_DATA_DIR, or from ../shared/datasets beside the checkout. Where
// neither exists (a user's fresh clone) the dataset tests are reported as
// SKIPPED with a loud message, never as passed.

#ifndef CBPGO_TEST_TEST_DATA_H_
#define CBPGO_TEST_TEST_DATA_H_

#include <sys/stat.h>

#include <cstdlib>
#include <string>

#include "gtest/gtest.h"

namespace cbpgo {
namespace testing {

inline std::string DataDir() {
  const char* from_environment = std::getenv("CBPGO_DATA_DIR");
  if (from_environment != nullptr && *from_environment != '\0') {
    return from_environment;
  }
  return CBPGO_DEFAULT_DATA_DIR;
}

inline std::string DatasetPath(const std::string& name) {
  return DataDir() + "/" + name;
}

inline bool FileExists(const std::string& path) {
  struct stat info;
  return stat(path.c_str(), &info) == 0 && S_ISREG(info.st_mode);
}

}  // namespace testing
}  // namespace cbpgo

// Skips the current test, loudly, when the dataset file is not there.
#define CBPGO_REQUIRE_DATASET(name)                                         \
  do {                                                                      \
    if (!::cbpgo::testing::FileExists(::cbpgo::testing::DatasetPath(name))) \
      GTEST_SKIP() << "\n*** DATASET MISSING: "                             \
                   << ::cbpgo::testing::DatasetPath(name)                   \
                   << " — set CBPGO_DATA_DIR; this test did NOT run. ***";  \
  } while (0)

#endif  // CBPGO_TEST_TEST_DATA_H_
