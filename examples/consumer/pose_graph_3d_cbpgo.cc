// Ceres' examples/slam/pose_graph_3d/pose_graph_3d.cc, moved to cbpgo.
//
// The stock example reads the file with its ReadG2oFile(), builds a
// ceres::Problem in BuildOptimizationProblem() and solves it in
// SolveOptimizationProblem(). With cbpgo the same program is:
//
//   ceres::examples::MapOfPoses poses;          ->  cbpgo::MapOfPoses poses;
//   ceres::examples::VectorOfConstraints ...;   ->  cbpgo::VectorOfConstraints
//   ReadG2oFile(FLAGS_input, &poses, &...);     ->  cbpgo::ReadPoseGraph3d(...)
//   BuildOptimizationProblem(...);              ->  cbpgo::Solve(options,
//   SolveOptimizationProblem(&problem);              constraints, &poses, &summary)
//   OutputPoses("poses_optimized.txt", poses);  ->  cbpgo::WritePoses(...)

#include <iostream>
#include <string>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/io/pose_graph_writer.h"
#include "cbpgo/solver.h"
#include "gflags/gflags.h"

DEFINE_string(input, "", "The pose graph definition filename in g2o format.");

int main(int argc, char** argv) {
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  if (FLAGS_input.empty()) {
    std::cerr << "Need to specify the filename to read.\n";
    return 1;
  }

  cbpgo::PoseGraph3d graph;
  std::string error;
  if (!cbpgo::ReadPoseGraph3d(FLAGS_input, &graph, &error)) {
    std::cerr << error << "\n";
    return 1;
  }
  std::cout << "Number of poses: " << graph.poses.size() << '\n';
  std::cout << "Number of constraints: " << graph.constraints.size() << '\n';

  if (!cbpgo::WritePoses("poses_original.txt", graph.poses, &error)) {
    std::cerr << error << "\n";
    return 1;
  }

  cbpgo::SolverOptions options;  // auto: CB-MCB, or VB where nu > 1.3 |V|
  cbpgo::SolverSummary summary;
  if (!cbpgo::Solve(options, graph.constraints, &graph.poses, &summary)) {
    std::cerr << summary.message << "\n";
    return 1;
  }
  std::cout << summary.FullReport() << '\n';

  if (!cbpgo::WritePoses("poses_optimized.txt", graph.poses, &error)) {
    std::cerr << error << "\n";
    return 1;
  }
  return summary.IsSolutionUsable() ? 0 : 1;
}
