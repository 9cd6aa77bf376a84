// cbpgo_objective --input=GRAPH.g2o [--poses=poses_optimized.txt]
//
// Prints f = sum_k r_k^T Omega_k r_k, r_k = Log(Z_k^-1 T_i^-1 T_j) (the exact
// SE(2)/SE(3) logarithm, no factor 1/2; objective.h), with the file's prior
// terms r = Log(Z^-1 T_id), of the poses in --poses
// (Ceres' poses format: "id x y z qx qy qz qw" or "id x y yaw") or, without
// --poses, of the graph file's own VERTEX poses. This is how the outputs of
// other tools (e.g. Ceres' pose_graph_3d example) are compared with cbpgo's.
// Exit status 1, with the reason, if a file is bad or a pose is missing.

#include <cstdio>
#include <iostream>
#include <string>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "examples/common/tool_flags.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_string(input, "", "The pose graph (g2o or TORO).");
DEFINE_string(poses, "",
              "Poses to score, in Ceres' poses format; default: the graph's "
              "VERTEX lines.");

namespace cbpgo {
namespace {

template <typename Graph, typename Poses>
int Score(const std::string& input, Graph* graph) {
  Poses poses = graph->poses;
  std::string error;
  if (!FLAGS_poses.empty() && !ReadPoses(FLAGS_poses, &poses, &error)) {
    std::cerr << "ERROR: " << error << std::endl;
    return 1;
  }
  const std::string source = FLAGS_poses.empty() ? input : FLAGS_poses;
  if (poses.empty()) {
    std::cerr << "ERROR: " << input
              << ": the file has no VERTEX lines; pass --poses" << std::endl;
    return 1;
  }
  for (const auto& constraint : graph->constraints) {
    for (const int id : {constraint.id_begin, constraint.id_end}) {
      if (poses.count(id) == 0) {
        std::cerr << "ERROR: " << source << ": no pose for vertex " << id
                  << std::endl;
        return 1;
      }
    }
  }
  for (const auto& prior : graph->priors) {
    if (poses.count(prior.id) == 0) {
      std::cerr << "ERROR: " << source << ": no pose for vertex " << prior.id
                << " (of a prior)" << std::endl;
      return 1;
    }
  }
  std::printf("%.12g\n", Objective(poses, graph->constraints, graph->priors));
  return 0;
}

int Run() {
  PoseGraphFile file;
  std::string error;
  if (FLAGS_input.empty()) {
    std::cerr << "ERROR: --input is required" << std::endl;
    return 1;
  }
  if (!ReadPoseGraphFile(FLAGS_input, &file, &error)) {
    std::cerr << "ERROR: " << error << std::endl;
    return 1;
  }
  return file.dimension == 2
             ? Score<PoseGraph2d, MapOfPoses2d>(FLAGS_input, &file.graph2d)
             : Score<PoseGraph3d, MapOfPoses>(FLAGS_input, &file.graph3d);
}

}  // namespace
}  // namespace cbpgo

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  // What --help prints above the flags (the file comment's first line).
  gflags::SetUsageMessage(
      "cbpgo_objective --input=GRAPH.g2o [--poses=poses_optimized.txt]");
  cbpgo::ParseToolFlags(__FILE__, &argc, &argv);
  return cbpgo::Run();
}
