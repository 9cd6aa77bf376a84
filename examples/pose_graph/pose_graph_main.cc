// cbpgo_pose_graph_2d / cbpgo_pose_graph_3d — drop-in replacements for the
// pose_graph_2d / pose_graph_3d examples of Ceres: same --input flag, same
// output files (poses_original.txt, poses_optimized.txt in the working
// directory, or --output_dir), same formats; cycle-based by default.
//
//   cbpgo_pose_graph_3d --input=sphere2500.g2o                 # CB-MCB
//   cbpgo_pose_graph_3d --input=sphere2500.g2o --method=vb     # vertex-based
//   cbpgo_pose_graph_2d                          # built-in simulated example
//
// Exit status: 0 converged; 1 bad input, options or I/O (nothing written);
// 2 stopped at --max_num_iterations without converging (outputs written,
// usable); 3 numerical failure (nothing written).

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <set>
#include <string>
#include <vector>

#include "cbpgo/ceres_adapter/marginal_covariance.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/cycle_consistency.h"
#include "cbpgo/io/atomic_file.h"
#include "cbpgo/io/edge_report.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/io/pose_graph_writer.h"
#include "cbpgo/io/solver_summary_json.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "cbpgo/spanning_tree.h"
#include "examples/common/output_directory.h"
#include "examples/common/tool_flags.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

#ifndef CBPGO_TOOL_DIMENSION
#error "CBPGO_TOOL_DIMENSION must be 2 or 3"
#endif

DEFINE_string(input, "",
              "The pose graph (g2o or TORO). Without it, a built-in simulated "
              "graph is solved.");
DEFINE_string(method, "auto",
              "vb, cb-mcb, cb-fcb or auto (cb-mcb or vb from the chordal "
              "relaxation, whichever the graph's sizes predict faster; "
              "cb-mcb also from the chordal relaxation, the lower f kept, "
              "when the odometry cycles show rotation noise > 0.03 rad and "
              "the first start needs 7 or more iterations).");
DEFINE_string(init, "default",
              "default (measurements for cb-*, odometry for vb), "
              "measurements, odometry, chordal, or input (the file's VERTEX "
              "poses).");
DEFINE_int32(max_num_iterations, 50, "Maximum number of iterations.");
DEFINE_double(step_tolerance, 1e-3, "Converged when the step norm is below.");
DEFINE_double(constraint_tolerance, 1e-3,
              "cb-*: converged only when every cycle residual is below.");
DEFINE_bool(globalization, true,
            "cb-*: line search on a merit function (false: the paper's pure "
            "SQP steps).");
DEFINE_bool(levenberg_marquardt, true,
            "vb: Levenberg-Marquardt (false: Gauss-Newton).");
DEFINE_string(loss, "none",
              "Robust loss on every edge: none, huber, cauchy, soft_l1, "
              "arctan, tukey or geman_mcclure (for graphs with wrong loop "
              "closures; geman_mcclure is the one to try).");
DEFINE_double(loss_scale, 0.0,
              "--loss: where it starts to act, as a Mahalanobis distance "
              "sqrt(r^T Omega r): the loss acts on s = r^T Omega r beyond "
              "~scale^2. 0: the loss's default: 7 for geman_mcclure and "
              "tukey (scale^2 = 49 above consistent edges' s, chi2(3)/chi2(6) "
              "at most ~17 at 0.99, below wrong loop closures', >= 300 on the "
              "tested graphs), 3 for huber, cauchy, soft_l1 and arctan "
              "(three standard deviations along one axis: these keep pulling "
              "outliers, more so at a larger scale).");
DEFINE_bool(robust, false,
            "For graphs whose loop closures may be wrong (a place-recognition "
            "front end): odometry trusted, loop closures accepted while they "
            "agree with the estimate (odometry first, then the posterior of "
            "the accepted graph), the clean graph solved by --method (README, "
            "Robust back end). With --loss too, the final solve uses it.");
DEFINE_string(edge_report, "",
              "With --robust or --loss: write each edge's decision (trusted, "
              "inlier, rejected) and why as CSV here.");
DEFINE_int32(threads, 0, "Threads (0 = all cores).");
DEFINE_string(output_dir, ".",
              "Where poses_original.txt and poses_optimized.txt go (created "
              "if missing).");
DEFINE_string(summary_json, "", "Write the solver summary as JSON here.");
DEFINE_string(output_g2o, "", "Also write the optimized graph as g2o here.");
DEFINE_bool(progress, true, "Print one line per iteration.");
DEFINE_string(report_cycles, "",
              "Check that the measurements close every cycle of a minimum "
              "cycle basis within their noise and write the report (CSV: "
              "chi-square per cycle, suspect edges) here.");
DEFINE_double(report_confidence, 0.99,
              "--report_cycles: flag a cycle above this chi-square quantile.");
DEFINE_string(covariance_out, "",
              "Write the marginal covariance of every pose (or of "
              "--covariance_ids) at the solution here: a line per pose, its "
              "id then the 3x3 (2D) or 6x6 (3D) matrix row by row, in the "
              "right-perturbation tangent, translation first; the anchor "
              "(smallest id, held fixed) has zero covariance.");
DEFINE_string(covariance_ids, "",
              "--covariance_out: only these poses, comma-separated ids "
              "(e.g. 1,5,9); empty: every pose.");
DEFINE_int64(max_memory_mb, 16384,
             "cb-*: fail cleanly (exit 1, naming the memory needed) instead "
             "of allocating more than this for the cycle basis and the "
             "factorization of its system.");
DEFINE_string(tum_out, "",
              "Also write the optimized poses here in the TUM trajectory "
              "format (timestamp = vertex id; 2D poses at z = 0).");

namespace cbpgo {
namespace {

constexpr int kExitConverged = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitNotConverged = 2;
constexpr int kExitFailure = 3;

#if CBPGO_TOOL_DIMENSION == 3
using Graph = PoseGraph3d;
using Poses = MapOfPoses;
using Pose = Pose3d;
bool ReadGraph(const std::string& file, Graph* graph, std::string* error) {
  return ReadPoseGraph3d(file, graph, error);
}
#else
using Graph = PoseGraph2d;
using Poses = MapOfPoses2d;
using Pose = Pose2d;
bool ReadGraph(const std::string& file, Graph* graph, std::string* error) {
  return ReadPoseGraph2d(file, graph, error);
}
#endif

// The rows of --edge_report: the edges, then the priors as (-1, id), in the
// order of SolverSummary::edge_decisions.
std::vector<std::pair<int, int>> EdgeAndPriorEndpoints(const Graph& graph) {
  std::vector<std::pair<int, int>> endpoints = EdgeEndpoints(graph.constraints);
  for (const auto& prior : graph.priors) endpoints.emplace_back(-1, prior.id);
  return endpoints;
}

int Fail(const std::string& message) {
  std::cerr << "ERROR: " << message << std::endl;
  return kExitBadInput;
}

// "1,5,9" -> {1, 5, 9}; false on anything but comma-separated integers.
bool ParseIds(const std::string& text, std::vector<int>* ids) {
  ids->clear();
  if (text.empty()) return true;
  std::stringstream stream(text);
  std::string token;
  while (std::getline(stream, token, ',')) {
    char* end = nullptr;
    const long id = std::strtol(token.c_str(), &end, 10);
    if (token.empty() || *end != '\0' || id < 0 || id > 2147483647L) {
      return false;
    }
    ids->push_back(static_cast<int>(id));
  }
  return !text.empty() && text.back() != ',';
}

// The built-in example: what runs with no arguments.
bool MakeBuiltInExample(Graph* graph, std::string* error) {
  SimulationOptions simulation;
  simulation.dimension = CBPGO_TOOL_DIMENSION;
  simulation.num_poses = 2000;
  simulation.cycle_ratio = 0.05;
  simulation.translation_noise = 0.05;
  simulation.rotation_noise = 0.01;
  simulation.seed = 1;
#if CBPGO_TOOL_DIMENSION == 3
  SimulatedGraph3d simulated;
#else
  SimulatedGraph2d simulated;
#endif
  if (!Simulate(simulation, &simulated, error)) return false;
  graph->constraints = simulated.constraints;
  std::cout << "No --input given: solving the built-in example, a simulated "
            << CBPGO_TOOL_DIMENSION << "D pose graph with "
            << simulation.num_poses << " poses and "
            << graph->constraints.size() << " edges (cycle ratio "
            << simulation.cycle_ratio << ", seed " << simulation.seed
            << "). Pass --input=FILE.g2o to solve your own.\n";
  return true;
}

int Run() {
  SolverOptions options;
  if (!StringToMethod(FLAGS_method, &options.method)) {
    return Fail("unknown --method '" + FLAGS_method +
                "' (expected vb, cb-mcb or cb-fcb)");
  }
  if (!StringToInitialization(FLAGS_init, &options.initialization)) {
    return Fail("unknown --init '" + FLAGS_init +
                "' (expected default, measurements, odometry, chordal or "
                "input)");
  }
  options.max_num_iterations = FLAGS_max_num_iterations;
  options.step_tolerance = FLAGS_step_tolerance;
  options.constraint_tolerance = FLAGS_constraint_tolerance;
  options.globalization = FLAGS_globalization;
  options.levenberg_marquardt = FLAGS_levenberg_marquardt;
  options.num_threads = FLAGS_threads;
  if (FLAGS_max_memory_mb <= 0 || FLAGS_max_memory_mb > (int64_t{1} << 40)) {
    return Fail("--max_memory_mb must be in [1, 2^40]");
  }
  options.max_memory_bytes = FLAGS_max_memory_mb << 20;
  std::vector<int> covariance_ids;
  if (!ParseIds(FLAGS_covariance_ids, &covariance_ids)) {
    return Fail("--covariance_ids='" + FLAGS_covariance_ids +
                "': expected comma-separated vertex ids, e.g. 1,5,9");
  }
  if (!covariance_ids.empty() && FLAGS_covariance_out.empty()) {
    return Fail("--covariance_ids needs --covariance_out");
  }
  std::string error;
  if (!MakeLossFunction(FLAGS_loss, FLAGS_loss_scale, &options.loss_function,
                        &error)) {
    return Fail("--loss=" + FLAGS_loss + " --loss_scale=" +
                std::to_string(FLAGS_loss_scale) + ": " + error);
  }
  options.robust.enabled = FLAGS_robust;
  if (!FLAGS_edge_report.empty() && !FLAGS_robust &&
      options.loss_function == nullptr) {
    return Fail("--edge_report needs --robust or --loss");
  }
  if (!options.IsValid(&error)) return Fail(error);
  // Before the solve: a directory that cannot be made fails at once.
  if (!PrepareOutputDirectory(FLAGS_output_dir, &FLAGS_output_dir, &error)) {
    return Fail(error);
  }
  if (FLAGS_progress) {
    // With a loss, the robust cost sum rho(s) the method minimizes, too.
    const bool robust =
        options.loss_function != nullptr || options.robust.enabled;
    options.iteration_callback = [robust, last_flush = 0.0](
                                     const IterationSummary& iteration) mutable {
      if (iteration.iteration == 0) {
        std::printf("%4s %16s %12s %12s %8s %10s%s\n", "iter", "cost",
                    "|step|", "cycle_res", "step", "total_time",
                    robust ? "      robust_cost" : "");
      }
      std::printf("%4d % 16.9e % 12.4e % 12.4e %8.4f %10.4f", iteration.iteration,
                  iteration.cost, iteration.step_norm,
                  iteration.constraint_norm, iteration.step_size,
                  iteration.seconds);
      if (robust) std::printf(" % 16.9e", iteration.robust_cost);
      std::printf("\n");
      // Piped or redirected, stdout is block-buffered: flush at most every
      // 0.2 s so that a long solve shows its progress (| tee) while a small
      // one does not pay a write per line (0.25 ms of a 6 ms run).
      if (std::fabs(iteration.seconds - last_flush) >= 0.2) {
        std::fflush(stdout);
        last_flush = iteration.seconds;
      }
    };
  }

  Graph graph;
  if (FLAGS_input.empty()) {
    if (!MakeBuiltInExample(&graph, &error)) return Fail(error);
  } else if (!ReadGraph(FLAGS_input, &graph, &error)) {
    return Fail(error);
  }
  if (options.initialization == Initialization::kInput &&
      !graph.has_vertices && !FLAGS_input.empty()) {
    return Fail(FLAGS_input +
                ": --init=input needs VERTEX lines, and the file has none");
  }
  options.fixed_ids = graph.fixed_ids;
  Poses poses = graph.poses;
  if (!graph.has_vertices && !graph.fixed_ids.empty()) {
    // Without VERTEX lines a FIX holds the vertex at its initial pose: the
    // measurements composed along the spanning tree from the identity at the
    // smallest id (the poses_original.txt of a graph without FIX).
    Poses composed;
    const SpanningTree tree = BuildSpanningTree(graph.constraints);
    ComposeAlongTree(tree, Measurements(graph.constraints), Pose(), &composed);
    for (const int id : graph.fixed_ids) {
      if (composed.count(id) == 0) {
        return Fail(FLAGS_input + ": FIX " + std::to_string(id) +
                    ": the file has no VERTEX lines and the vertex is not "
                    "connected to vertex " + std::to_string(tree.root_id) +
                    ", so it has no initial pose to be held at");
      }
      poses[id] = composed.at(id);
    }
  }

  if (!FLAGS_report_cycles.empty()) {
    CycleConsistencyOptions report_options;
    report_options.confidence = FLAGS_report_confidence;
    report_options.num_threads = FLAGS_threads;
    CycleConsistencyReport report;
    if (!CheckCycleConsistency(report_options, graph.constraints, &report,
                               &error)) {
      return Fail((FLAGS_input.empty() ? "built-in example" : FLAGS_input) +
                  ": --report_cycles: " + error);
    }
    if (!WriteFileAtomically(FLAGS_report_cycles, report.ToCsv(), &error)) {
      return Fail(error);
    }
    std::cout << report.BriefReport() << std::endl;
  }

  Poses initial;
  SolverSummary summary;
  const bool solved = Solve(options, graph.constraints, graph.priors, &poses,
                            &summary, &initial);
  summary.skipped_constraint_lines = graph.skipped_constraint_lines;
  std::cout << summary.FullReport() << std::endl;
  const std::string source = FLAGS_input.empty() ? "built-in example"
                                                 : FLAGS_input;
  if (!solved) return Fail(source + ": " + summary.message);
  if (!FLAGS_summary_json.empty() &&
      !WriteFileAtomically(FLAGS_summary_json, SolverSummaryToJson(summary),
                           &error)) {
    return Fail(error);
  }
  if (!FLAGS_edge_report.empty() && summary.IsSolutionUsable() &&
      !WriteFileAtomically(
          FLAGS_edge_report,
          EdgeReportCsv(EdgeAndPriorEndpoints(graph), summary), &error)) {
    return Fail(error);
  }
  if (!summary.IsSolutionUsable()) {
    std::cerr << "ERROR: " << source << ": the solver failed ("
              << summary.message << "); no poses written" << std::endl;
    return kExitFailure;
  }
  // Covariances first: an error in them (an id not in the graph, a rank
  // deficient information) leaves no output behind.
  if (!FLAGS_covariance_out.empty()) {
    CovarianceOptions covariance_options;
    covariance_options.num_threads = FLAGS_threads;
#if CBPGO_TOOL_DIMENSION == 3
    MapOfCovariances covariances;
#else
    MapOfCovariances2d covariances;
#endif
    CovarianceSummary covariance_summary;
    // With --robust or --loss, of the graph the solver kept: without the
    // rejected edges and priors (summary.rejected_edges: increasing indices,
    // the edges first, then the priors).
    const std::set<int> rejected(summary.rejected_edges.begin(),
                                 summary.rejected_edges.end());
    auto kept = graph.constraints;
    auto kept_priors = graph.priors;
    if (!rejected.empty()) {
      kept.clear();
      kept_priors.clear();
      const int num_edges = static_cast<int>(graph.constraints.size());
      for (int k = 0; k < num_edges; ++k) {
        if (rejected.count(k) == 0) kept.push_back(graph.constraints[k]);
      }
      for (size_t p = 0; p < graph.priors.size(); ++p) {
        if (rejected.count(num_edges + static_cast<int>(p)) == 0) {
          kept_priors.push_back(graph.priors[p]);
        }
      }
    }
    if (!ComputeCovariances(covariance_options, kept, kept_priors,
                            graph.fixed_ids, poses, covariance_ids,
                            &covariances, &covariance_summary)) {
      return Fail(source + ": --covariance_out: " + covariance_summary.message);
    }
    if (!WriteCovariances(FLAGS_covariance_out, covariances, &error)) {
      return Fail(error);
    }
    std::printf("Covariances of %d poses in %.3f s -> %s\n",
                covariance_summary.num_requested,
                covariance_summary.total_seconds,
                FLAGS_covariance_out.c_str());
  }
  if (!WritePoses(FLAGS_output_dir + "/poses_original.txt", initial, &error) ||
      !WritePoses(FLAGS_output_dir + "/poses_optimized.txt", poses, &error)) {
    return Fail(error);
  }
  if (!FLAGS_output_g2o.empty() &&
      !WriteG2o(FLAGS_output_g2o, poses, graph.constraints, graph.priors,
                graph.fixed_ids, &error)) {
    return Fail(error);
  }
  if (!FLAGS_tum_out.empty() && !WriteTum(FLAGS_tum_out, poses, &error)) {
    return Fail(error);
  }
  if (!summary.converged()) {
    std::cerr << "WARNING: " << source << ": did not converge within "
              << options.max_num_iterations << " iterations" << std::endl;
    return kExitNotConverged;
  }
  return kExitConverged;
}

}  // namespace
}  // namespace cbpgo

int main(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  gflags::SetUsageMessage(
      "Pose graph optimization in the cycle space (cbpgo). Drop-in for Ceres' "
      "pose_graph_" +
      std::to_string(CBPGO_TOOL_DIMENSION) + "d example.\n  " +
      std::string(argv[0]) + " --input=FILE.g2o [--method=cb-mcb|cb-fcb|vb]");
  cbpgo::ParseToolFlags(__FILE__, &argc, &argv);
  if (argc > 1) {
    std::cerr << "ERROR: unexpected argument '" << argv[1]
              << "' (flags are --name=value; see --help)" << std::endl;
    return 1;
  }
  return cbpgo::Run();
}
