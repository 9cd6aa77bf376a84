// cbpgo_simulate — writes a simulated pose graph (simulation.h) as g2o, and
// optionally its ground truth.
//
//   cbpgo_simulate --dimension=2 --poses=4000 --cycle_ratio=0.05
//       --translation_noise=0.1 --rotation_noise=0.01 --seed=3
//       --output=sim.g2o --ground_truth=sim_truth.txt
//
// The g2o file's VERTEX lines are the poses composed from the noisy odometry
// (as a SLAM front end would give them); its EDGE lines are the noisy
// measurements. --ground_truth gets the true poses in the Ceres poses format
// (id x y yaw, or id x y z q_x q_y q_z q_w), or, if its name ends in .g2o, a
// g2o file with the true poses as VERTEX lines and the same noisy edges (to
// solve from the ground-truth initialization, as Sec. IX of the paper does to
// find the global minimum).
//
// Exit status: 0 written; 1 bad options or I/O error (message on stderr).

#include <iostream>
#include <string>

#include "cbpgo/io/pose_graph_writer.h"
#include "cbpgo/simulation.h"
#include "cbpgo/spanning_tree.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_int32(dimension, 2, "2 (SE(2)) or 3 (SE(3)).");
DEFINE_int32(poses, 1000, "Number of poses.");
DEFINE_double(cycle_ratio, 0.1,
              "nu / |E|, the dimension of the cycle space over the number of "
              "edges, in [0, 1).");
DEFINE_double(translation_noise, 0.1, "Translation noise std. dev. (m).");
DEFINE_double(rotation_noise, 0.01, "Rotation noise std. dev. (rad).");
DEFINE_uint64(seed, 0, "Random seed; a seed always gives the same graph.");
DEFINE_string(output, "", "The simulated pose graph (g2o). Required.");
DEFINE_string(ground_truth, "",
              "Optional: the true poses (Ceres poses format, or g2o if the "
              "name ends in .g2o).");

namespace cbpgo {
namespace {

constexpr int kExitWritten = 0;
constexpr int kExitBadInput = 1;

int Fail(const std::string& message) {
  std::cerr << "ERROR: " << message << std::endl;
  return kExitBadInput;
}

bool EndsWith(const std::string& text, const std::string& suffix) {
  return text.size() >= suffix.size() &&
         text.compare(text.size() - suffix.size(), suffix.size(), suffix) == 0;
}

template <typename Simulated, typename Poses>
int SimulateAndWrite(const SimulationOptions& options) {
  Simulated graph;
  std::string error;
  if (!Simulate(options, &graph, &error)) return Fail(error);

  // The front end's estimate: the noisy odometry composed from pose 0 (the
  // tree prefers the odometry edges, and the chain i -> i+1 is complete).
  const SpanningTree tree = BuildSpanningTree(graph.constraints);
  CHECK_EQ(static_cast<int>(tree.edges.size()), options.num_poses - 1);
  Poses odometry;
  ComposeAlongTree(tree, Measurements(graph.constraints),
                   graph.ground_truth.at(tree.root_id), &odometry);

  if (!FLAGS_ground_truth.empty()) {
    const bool written =
        EndsWith(FLAGS_ground_truth, ".g2o")
            ? WriteG2o(FLAGS_ground_truth, graph.ground_truth,
                       graph.constraints, &error)
            : WritePoses(FLAGS_ground_truth, graph.ground_truth, &error);
    if (!written) return Fail(error);
  }
  if (!WriteG2o(FLAGS_output, odometry, graph.constraints, &error)) {
    return Fail(error);
  }

  const int num_edges = static_cast<int>(graph.constraints.size());
  const int nu = num_edges - options.num_poses + 1;
  std::cout << "Simulated a " << options.dimension
            << "D pose graph: " << options.num_poses << " poses, " << num_edges
            << " edges, " << nu << " loop closures, cycle ratio "
            << 100.0 * nu / num_edges << "% (requested "
            << 100.0 * options.cycle_ratio << "%), seed " << options.seed
            << ".\nWrote " << FLAGS_output;
  if (!FLAGS_ground_truth.empty()) std::cout << " and " << FLAGS_ground_truth;
  std::cout << "." << std::endl;
  return kExitWritten;
}

int Run(int argc) {
  if (argc > 1) return Fail("unexpected positional arguments; see --help");
  if (FLAGS_output.empty()) return Fail("--output=FILE.g2o is required");
  SimulationOptions options;
  options.dimension = FLAGS_dimension;
  options.num_poses = FLAGS_poses;
  options.cycle_ratio = FLAGS_cycle_ratio;
  options.translation_noise = FLAGS_translation_noise;
  options.rotation_noise = FLAGS_rotation_noise;
  options.seed = FLAGS_seed;
  std::string error;
  if (!options.IsValid(&error)) return Fail(error);
  return options.dimension == 2
             ? SimulateAndWrite<SimulatedGraph2d, MapOfPoses2d>(options)
             : SimulateAndWrite<SimulatedGraph3d, MapOfPoses>(options);
}

}  // namespace
}  // namespace cbpgo

int main(int argc, char** argv) {
  gflags::SetUsageMessage(
      "cbpgo_simulate --output=FILE.g2o [--dimension=2|3] [--poses=N] "
      "[--cycle_ratio=R] [--translation_noise=S] [--rotation_noise=S] "
      "[--seed=K] [--ground_truth=FILE]");
  gflags::ParseCommandLineFlags(&argc, &argv, true);
  google::InitGoogleLogging(argv[0]);
  return cbpgo::Run(argc);
}
