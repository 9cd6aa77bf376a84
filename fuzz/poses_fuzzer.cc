// libFuzzer target: ReadPosesFromString, 2D and 3D on the same bytes (the
// Ceres poses files that WritePoses writes). Any bytes must give poses that
// satisfy pose_graph_reader.h's guarantees or an error, never a crash.

#include <cstddef>
#include <cstdint>
#include <string>

#include "cbpgo/io/pose_graph_reader.h"
#include "fuzz/fuzz_checks.h"
#include "glog/logging.h"

namespace {

template <typename Poses>
void Check(const std::string& contents) {
  using cbpgo::fuzz::Require;
  Poses poses;
  std::string error;
  if (cbpgo::ReadPosesFromString(contents, "fuzz", &poses, &error)) {
    Require(!poses.empty(), "accepted poses are not empty");
    cbpgo::fuzz::CheckPoses(poses);
  } else {
    Require(poses.empty(), "no partial poses on failure");
    Require(error.rfind("fuzz", 0) == 0, "the error names the input");
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  FLAGS_minloglevel = 2;
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string contents(reinterpret_cast<const char*>(data), size);
  Check<cbpgo::MapOfPoses2d>(contents);
  Check<cbpgo::MapOfPoses>(contents);
  return 0;
}
