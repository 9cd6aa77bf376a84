// libFuzzer target: ReadPoseGraphFromString (g2o 2D/3D and TORO 2D/3D; the
// format is detected from the tags, so one entry point covers all of them).
// Any bytes must give either a graph that satisfies the reader's documented
// guarantees (pose_graph_reader.h) or an error naming the input — never a
// crash, a leak, undefined behaviour or a partial graph.

#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "Eigen/Cholesky"
#include "cbpgo/io/pose_graph_reader.h"
#include "fuzz/fuzz_checks.h"
#include "glog/logging.h"

namespace cbpgo {
namespace fuzz {
namespace {

template <typename Graph>
void CheckGraph(const Graph& graph) {
  Require(!graph.constraints.empty(), "an accepted graph has edges");
  Require(graph.constraint_lines.size() == graph.constraints.size(),
          "one line number per constraint");
  CheckPoses(graph.poses);
  Require(graph.has_vertices == !graph.poses.empty(),
          "has_vertices iff VERTEX lines");
  for (size_t k = 0; k < graph.constraints.size(); ++k) {
    const auto& constraint = graph.constraints[k];
    Require(constraint.id_begin >= 0 && constraint.id_end >= 0,
            "edge ids are non-negative");
    Require(constraint.id_begin != constraint.id_end, "no self-loops");
    Require(graph.constraint_lines[k] >= 1, "line numbers are 1-based");
    if (k > 0) {
      Require(graph.constraint_lines[k] > graph.constraint_lines[k - 1],
              "constraints keep file order");
    }
    if (graph.has_vertices) {
      Require(graph.poses.count(constraint.id_begin) == 1 &&
                  graph.poses.count(constraint.id_end) == 1,
              "edge endpoints have VERTEX lines");
    }
    Require(constraint.information.allFinite(), "information is finite");
    Require((constraint.information - constraint.information.transpose())
                    .cwiseAbs()
                    .maxCoeff() == 0.0,
            "information is symmetric");
    Require(constraint.information.llt().info() == Eigen::Success,
            "information is positive definite");
  }
  std::set<int> fixed(graph.fixed_ids.begin(), graph.fixed_ids.end());
  Require(fixed.size() == graph.fixed_ids.size(), "FIX ids are unique");
}

void CheckConstraint(const Constraint2d& constraint) {
  Require(std::isfinite(constraint.x) && std::isfinite(constraint.y) &&
              std::isfinite(constraint.yaw_radians),
          "2D measurement is finite");
}

void CheckConstraint(const Constraint3d& constraint) { CheckPose(constraint.t_be); }

}  // namespace
}  // namespace fuzz
}  // namespace cbpgo

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  FLAGS_minloglevel = 2;  // the reader warns about unknown tags; keep quiet
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using cbpgo::fuzz::Require;
  const std::string contents(reinterpret_cast<const char*>(data), size);
  cbpgo::PoseGraphFile file;
  std::string error;
  if (!cbpgo::ReadPoseGraphFromString(contents, "fuzz", &file, &error)) {
    Require(error.rfind("fuzz:", 0) == 0, "the error names the input");
    Require(file.dimension == 0 && file.graph2d.constraints.empty() &&
                file.graph3d.constraints.empty() &&
                file.graph2d.poses.empty() && file.graph3d.poses.empty(),
            "no partial graph on failure");
    return 0;
  }
  Require(file.dimension == 2 || file.dimension == 3, "dimension is 2 or 3");
  if (file.dimension == 2) {
    Require(file.graph3d.constraints.empty(), "only the 2D graph is filled");
    cbpgo::fuzz::CheckGraph(file.graph2d);
    for (const auto& c : file.graph2d.constraints) {
      cbpgo::fuzz::CheckConstraint(c);
    }
  } else {
    Require(file.graph2d.constraints.empty(), "only the 3D graph is filled");
    cbpgo::fuzz::CheckGraph(file.graph3d);
    for (const auto& c : file.graph3d.constraints) {
      cbpgo::fuzz::CheckConstraint(c);
    }
  }
  Require(cbpgo::EdgeEndpoints(file).size() ==
              (file.dimension == 2 ? file.graph2d.constraints.size()
                                   : file.graph3d.constraints.size()),
          "EdgeEndpoints has one entry per constraint");
  return 0;
}
