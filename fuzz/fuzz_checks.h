// Invariants that the fuzz targets check on what a reader accepted. A failed
// check aborts, which libFuzzer reports as a crash with the input saved.

#ifndef CBPGO_FUZZ_FUZZ_CHECKS_H_
#define CBPGO_FUZZ_FUZZ_CHECKS_H_

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "cbpgo/types.h"

namespace cbpgo {
namespace fuzz {

inline void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "fuzz invariant violated: %s\n", what);
    std::abort();
  }
}

inline void CheckPose(const Pose2d& pose) {
  Require(std::isfinite(pose.x) && std::isfinite(pose.y) &&
              std::isfinite(pose.yaw_radians),
          "2D pose is finite");
}

inline void CheckPose(const Pose3d& pose) {
  Require(pose.p.allFinite() && pose.q.coeffs().allFinite(),
          "3D pose is finite");
  Require(std::abs(pose.q.norm() - 1.0) < 1e-9, "quaternion is unit");
}

// The same as predicates, for callers that report context first.
inline bool PoseIsFinite(const Pose2d& pose) {
  return std::isfinite(pose.x) && std::isfinite(pose.y) &&
         std::isfinite(pose.yaw_radians);
}

inline bool PoseIsFinite(const Pose3d& pose) {
  return pose.p.allFinite() && pose.q.coeffs().allFinite() &&
         std::abs(pose.q.norm() - 1.0) < 1e-9;
}

template <typename Poses>
void CheckPoses(const Poses& poses) {
  for (const auto& [id, pose] : poses) {
    Require(id >= 0, "vertex id is non-negative");
    CheckPose(pose);
  }
}

}  // namespace fuzz
}  // namespace cbpgo

#endif  // CBPGO_FUZZ_FUZZ_CHECKS_H_
