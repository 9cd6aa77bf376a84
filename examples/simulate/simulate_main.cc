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
// With --corrupt=IN.g2o it instead adds false loop closures to an existing
// graph (false_loop_closures.h; the outlier benchmark of Sünderhauf & Protzel):
//
//   cbpgo_simulate --corrupt=in.g2o --output=out.g2o --outliers=100
//       --outlier_mode=random|local|group --group_size=10 --seed=3
//
// out.g2o has the input's VERTEX poses (composed along the spanning tree if
// the input has none), its edges in file order and then the false ones;
// out.g2o.false.txt lists the false edges, "edge_index id_begin id_end" per
// line (0-based index among out.g2o's EDGE lines).
//
// --gps_prior_every=K --gps_sigma=S adds a simulated GPS prior on every K-th
// pose (simulation.h: GpsPriors) to both files, after the edges.
//
// Exit status: 0 written; 1 bad options or I/O error (message on stderr).

#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "cbpgo/false_loop_closures.h"
#include "cbpgo/io/atomic_file.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/io/pose_graph_writer.h"
#include "cbpgo/simulation.h"
#include "cbpgo/spanning_tree.h"
#include "examples/common/tool_flags.h"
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
DEFINE_string(output, "",
              "The simulated (or, with --corrupt, corrupted) pose graph "
              "(g2o). Required.");
DEFINE_string(ground_truth, "",
              "Optional: the true poses (Ceres poses format, or g2o if the "
              "name ends in .g2o).");
DEFINE_int32(gps_prior_every, 0,
             "Also write a simulated GPS prior (EDGE_SE2_PRIOR / "
             "EDGE_SE3_PRIOR) on every K-th pose: its true position plus "
             "noise of --gps_sigma, no orientation (README). 0: none.");
DEFINE_double(gps_sigma, 1.0, "--gps_prior_every: position noise std. dev. (m).");
DEFINE_string(corrupt, "",
              "A g2o/TORO pose graph to add false loop closures to, instead "
              "of simulating one; its dimension is the file's.");
DEFINE_int32(outliers, 100, "--corrupt: number of false loop closures.");
DEFINE_string(outlier_mode, "random",
              "--corrupt: random (anywhere), local (within 20 vertices) or "
              "group (groups of --group_size parallel edges).");
DEFINE_int32(group_size, 10, "--corrupt: edges per group in group mode.");
DEFINE_double(information_scale, 1.0,
              "--corrupt: every information matrix of the written graph "
              "(edges, the false ones included, and priors) times this: "
              "a front end that states its noise this many times too "
              "small (> 1) or too large (< 1).");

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

  GpsPriorOptions gps;
  gps.every = FLAGS_gps_prior_every;
  gps.sigma = FLAGS_gps_sigma;
  gps.seed = options.seed + 1;  // not the edges' noise
  if (!gps.IsValid(&error)) return Fail(error);
  const auto priors = GpsPriors(graph.ground_truth, gps);

  if (!FLAGS_ground_truth.empty()) {
    const bool written =
        EndsWith(FLAGS_ground_truth, ".g2o")
            ? WriteG2o(FLAGS_ground_truth, graph.ground_truth,
                       graph.constraints, priors, {}, &error)
            : WritePoses(FLAGS_ground_truth, graph.ground_truth, &error);
    if (!written) return Fail(error);
  }
  if (!WriteG2o(FLAGS_output, odometry, graph.constraints, priors, {},
                &error)) {
    return Fail(error);
  }

  const int num_edges = static_cast<int>(graph.constraints.size());
  const int nu = num_edges - options.num_poses + 1;
  std::cout << "Simulated a " << options.dimension
            << "D pose graph: " << options.num_poses << " poses, " << num_edges
            << " edges, " << nu << " loop closures, cycle ratio "
            << 100.0 * nu / num_edges << "% (requested "
            << 100.0 * options.cycle_ratio << "%), seed " << options.seed
            << ".\n";
  if (!priors.empty()) {
    std::cout << priors.size() << " GPS priors (every " << gps.every
              << " poses, sigma " << gps.sigma << " m).\n";
  }
  std::cout << "Wrote " << FLAGS_output;
  if (!FLAGS_ground_truth.empty()) std::cout << " and " << FLAGS_ground_truth;
  std::cout << "." << std::endl;
  return kExitWritten;
}

// The list of false edges: a header, then "edge_index id_begin id_end".
template <typename Constraints>
std::string FalseEdgeList(const Constraints& constraints,
                          const std::vector<int>& false_edges) {
  std::string out = "# edge_index id_begin id_end\n";
  for (const int k : false_edges) {
    out += std::to_string(k) + " " + std::to_string(constraints[k].id_begin) +
           " " + std::to_string(constraints[k].id_end) + "\n";
  }
  return out;
}

template <typename Graph, typename Poses>
int CorruptAndWrite(const FalseLoopClosureOptions& options, int dimension,
                    Graph* graph) {
  if (!graph->has_vertices) {
    // As a front end would: the measurements composed along the spanning
    // tree (which prefers odometry edges, spanning_tree.h) of the input's own
    // edges, before the false ones can shape the estimate.
    const SpanningTree tree = BuildSpanningTree(graph->constraints);
    if (!tree.IsConnected()) {
      return Fail(FLAGS_corrupt +
                  ": has no VERTEX lines and is not connected, so there are "
                  "no initial poses to write");
    }
    ComposeAlongTree(tree, Measurements(graph->constraints),
                     typename Poses::mapped_type(), &graph->poses);
  }
  const size_t original = graph->constraints.size();
  std::vector<int> false_edges;
  std::string error;
  if (!AddFalseLoopClosures(options, &graph->constraints, &false_edges,
                            &error)) {
    return Fail(FLAGS_corrupt + ": " + error);
  }
  // Uniform, so the optimum stays where it was; the robust tests' decisions
  // are what it moves (README, "Robust back end").
  for (auto& c : graph->constraints) c.information *= FLAGS_information_scale;
  for (auto& p : graph->priors) p.information *= FLAGS_information_scale;
  const std::string list_file = FLAGS_output + ".false.txt";
  // The input's FIX and priors go after all edges, so the edge indices of
  // the list stay those of the constraints.
  if (!WriteG2o(FLAGS_output, graph->poses, graph->constraints, graph->priors,
                graph->fixed_ids, &error)) {
    return Fail(error);
  }
  if (!WriteFileAtomically(list_file,
                           FalseEdgeList(graph->constraints, false_edges),
                           &error)) {
    // Nothing written on failure: a graph without its list is of no use.
    std::remove(FLAGS_output.c_str());
    return Fail(error);
  }
  std::cout << "Added " << false_edges.size() << " "
            << FalseLoopClosureModeToString(options.mode)
            << " false loop closures (seed " << options.seed << ") to the "
            << dimension << "D graph " << FLAGS_corrupt << " (" << original
            << " edges).\nWrote " << FLAGS_output << " and " << list_file
            << "." << std::endl;
  return kExitWritten;
}

int Corrupt() {
  if (!FLAGS_ground_truth.empty()) {
    return Fail("--ground_truth does not apply to --corrupt");
  }
  FalseLoopClosureOptions options;
  options.num_outliers = FLAGS_outliers;
  options.group_size = FLAGS_group_size;
  options.seed = FLAGS_seed;
  if (!StringToFalseLoopClosureMode(FLAGS_outlier_mode, &options.mode)) {
    return Fail("--outlier_mode must be random, local or group, not '" +
                FLAGS_outlier_mode + "'");
  }
  std::string error;
  if (!options.IsValid(&error)) return Fail(error);
  if (!(FLAGS_information_scale > 0.0) ||
      !std::isfinite(FLAGS_information_scale)) {
    return Fail("--information_scale must be a finite number > 0, not " +
                std::to_string(FLAGS_information_scale));
  }
  PoseGraphFile file;
  if (!ReadPoseGraphFile(FLAGS_corrupt, &file, &error)) return Fail(error);
  if (!gflags::GetCommandLineFlagInfoOrDie("dimension").is_default &&
      FLAGS_dimension != file.dimension) {
    return Fail("--dimension=" + std::to_string(FLAGS_dimension) + " but " +
                FLAGS_corrupt + " is a " + std::to_string(file.dimension) +
                "D graph");
  }
  return file.dimension == 2
             ? CorruptAndWrite<PoseGraph2d, MapOfPoses2d>(options, 2,
                                                          &file.graph2d)
             : CorruptAndWrite<PoseGraph3d, MapOfPoses>(options, 3,
                                                        &file.graph3d);
}

int Run(int argc) {
  if (argc > 1) return Fail("unexpected positional arguments; see --help");
  if (FLAGS_output.empty()) return Fail("--output=FILE.g2o is required");
  if (!FLAGS_corrupt.empty()) return Corrupt();
  if (!gflags::GetCommandLineFlagInfoOrDie("information_scale").is_default) {
    return Fail("--information_scale applies to --corrupt only");
  }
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
      "[--seed=K] [--ground_truth=FILE] [--gps_prior_every=K "
      "--gps_sigma=S]\n"
      "  cbpgo_simulate --corrupt=IN.g2o --output=OUT.g2o [--outliers=N] "
      "[--outlier_mode=random|local|group] [--group_size=G] [--seed=K] "
      "[--information_scale=S]");
  cbpgo::ParseToolFlags(__FILE__, &argc, &argv);
  google::InitGoogleLogging(argv[0]);
  return cbpgo::Run(argc);
}
