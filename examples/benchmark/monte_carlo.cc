// Fig. 5 of the paper (Sec. IX-C): success rate of each method against the
// rotation noise, on graphs regenerated from a benchmark's topology.
//
//   cbpgo_monte_carlo --input=manhattan.g2o --graphs=20 --json=mc.json
//
// Ground truth: the optimum of the dataset itself (solved once with CB-MCB).
// For every noise level and graph g, every measurement is redrawn around the
// truth (Renoise, simulation.h) with --translation_noise and the level's
// rotation noise; each method solves the graph from its own initialization.
// f* is the best objective reached on that graph: by VB started at the truth
// (Initialization::kInput) or by any method, if one got lower — so a method
// that finds a better minimum than the truth's neighbourhood is not failed.
// A run succeeds when |f / f* - 1| < --success_tolerance (0.01).
//
// Everything runs in-process (no files per graph). Prints one table row per
// level; --json receives every f and time for plotting, rewritten after
// every round (one graph per level), so a stopped run leaves usable results.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "cbpgo/io/atomic_file.h"
#include "cbpgo/io/json_writer.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "examples/common/tool_flags.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_string(input, "", "The benchmark whose topology and optimum are used.");
DEFINE_int32(graphs, 20, "Graphs per noise level.");
DEFINE_string(rotation_noise, "0.01,0.05,0.10,0.15,0.20",
              "Comma-separated rotation noise levels (radians).");
DEFINE_double(translation_noise, 0.1, "Translation noise (meters).");
DEFINE_string(methods, "vb,vb-chord,cb-mcb,cb-mcb-chord,cb-fcb",
              "Comma-separated methods: vb, vb-chord, cb-mcb, cb-mcb-chord, "
              "cb-fcb, auto (-chord: chordal initialization; otherwise each "
              "method's default: odometry for VB, measurements for CB; auto: "
              "Method::kAuto, which picks both, method_choice.h).");
DEFINE_double(success_tolerance, 0.01, "Success when |f/f* - 1| < this.");
DEFINE_int32(max_num_iterations, 50, "Iterations per solve.");
DEFINE_int32(threads, 0, "Threads (0 = all cores).");
DEFINE_uint64(seed, 1, "Base seed; graph g of level l uses seed+1000*l+g.");
DEFINE_string(json, "", "Write every run's results here.");
DEFINE_double(max_seconds, 0.0,
              "If > 0, start no new round after this many seconds (the "
              "results then hold fewer graphs, the same at every level).");

namespace {

struct MethodSpec {
  std::string name;
  cbpgo::Method method;
  cbpgo::Initialization initialization;
};

bool ParseMethod(const std::string& name, MethodSpec* spec) {
  static const char kChord[] = "-chord";
  std::string base = name;
  spec->name = name;
  spec->initialization = cbpgo::Initialization::kDefault;
  const size_t n = sizeof(kChord) - 1;
  if (base.size() > n && base.compare(base.size() - n, n, kChord) == 0) {
    base.resize(base.size() - n);
    spec->initialization = cbpgo::Initialization::kChordal;
  }
  return cbpgo::StringToMethod(base, &spec->method);
}

std::vector<std::string> Split(const std::string& list) {
  std::vector<std::string> items;
  std::stringstream in(list);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (!item.empty()) items.push_back(item);
  }
  return items;
}

struct Run {
  double f = 0.0;
  double seconds = 0.0;
  int iterations = 0;
  bool usable = false;
  // What ran ("cb-mcb/measurements") and, for auto, why (method_reason).
  std::string ran;
  std::string reason;
};

// Solves and scores with the shared objective (objective.h) of the returned
// poses, as every other benchmark table does.
template <typename Poses, typename Constraints>
Run SolveOnce(const cbpgo::SolverOptions& options,
              const Constraints& constraints, Poses poses) {
  cbpgo::SolverSummary summary;
  const auto start = std::chrono::steady_clock::now();
  const bool ok = cbpgo::Solve(options, constraints, &poses, &summary);
  Run run;
  run.seconds = std::chrono::duration<double>(
                    std::chrono::steady_clock::now() - start)
                    .count();
  run.usable = ok && summary.IsSolutionUsable();
  run.iterations = summary.iterations;
  run.ran = std::string(cbpgo::MethodToString(summary.method)) + "/" +
            cbpgo::InitializationToString(summary.initialization);
  run.reason = summary.method_reason;
  run.f = run.usable ? cbpgo::Objective(poses, constraints) : HUGE_VAL;
  return run;
}

// One Monte Carlo graph: its seed, f from the truth, f*, and each method's run.
struct Graph {
  uint64_t seed = 0;
  double f_truth_init = 0.0;
  double f_star = 0.0;
  std::vector<Run> runs;  // one per method
  std::vector<bool> success;
};

bool WriteJson(const std::vector<MethodSpec>& methods,
               const std::vector<double>& levels,
               const std::vector<std::vector<Graph>>& graphs,
               const cbpgo::SolverSummary& truth_summary) {
  cbpgo::JsonWriter json;
  json.BeginObject();
  json.Key("input").String(FLAGS_input);
  json.Key("graphs").Int(static_cast<int64_t>(graphs[0].size()));
  json.Key("translation_noise").Double(FLAGS_translation_noise);
  json.Key("success_tolerance").Double(FLAGS_success_tolerance);
  json.Key("threads").Int(truth_summary.num_threads);
  json.Key("truth_cost").Double(truth_summary.final_cost);
  json.Key("methods").BeginArray();
  for (const MethodSpec& m : methods) json.String(m.name);
  json.EndArray();
  json.Key("levels").BeginArray();
  for (size_t l = 0; l < levels.size(); ++l) {
    json.BeginObject().Key("rotation_noise").Double(levels[l]);
    json.Key("runs").BeginArray();
    std::vector<int> successes(methods.size(), 0);
    for (const Graph& graph : graphs[l]) {
      json.BeginObject().Key("seed").Int(static_cast<int64_t>(graph.seed));
      json.Key("f_truth_init").Double(graph.f_truth_init);
      json.Key("f_star").Double(graph.f_star);
      json.Key("results").BeginArray();
      for (size_t k = 0; k < methods.size(); ++k) {
        successes[k] += graph.success[k];
        json.BeginObject()
            .Key("f")
            .Double(graph.runs[k].f)
            .Key("seconds")
            .Double(graph.runs[k].seconds)
            .Key("iterations")
            .Int(graph.runs[k].iterations)
            .Key("success")
            .Bool(graph.success[k])
            .Key("ran")
            .String(graph.runs[k].ran);
        if (!graph.runs[k].reason.empty()) {
          json.Key("reason").String(graph.runs[k].reason);
        }
        json.EndObject();
      }
      json.EndArray().EndObject();
    }
    json.EndArray();
    json.Key("success_rate").BeginArray();
    for (int count : successes) {
      json.Double(static_cast<double>(count) / graphs[l].size());
    }
    json.EndArray().EndObject();
  }
  json.EndArray().EndObject();
  std::string error;
  if (!cbpgo::WriteFileAtomically(FLAGS_json, json.str(), &error)) {
    std::fprintf(stderr, "ERROR: %s\n", error.c_str());
    return false;
  }
  return true;
}

template <typename Poses, typename Constraints>
int MonteCarlo(const Poses& dataset_poses, const Constraints& dataset) {
  std::vector<MethodSpec> methods;
  for (const std::string& name : Split(FLAGS_methods)) {
    MethodSpec spec;
    if (!ParseMethod(name, &spec)) {
      std::fprintf(stderr, "ERROR: unknown method '%s'\n", name.c_str());
      return 1;
    }
    methods.push_back(spec);
  }
  std::vector<double> levels;
  for (const std::string& level : Split(FLAGS_rotation_noise)) {
    levels.push_back(std::stod(level));
  }

  // The ground truth: the dataset's optimum.
  cbpgo::SolverOptions truth_options;
  truth_options.num_threads = FLAGS_threads;
  truth_options.max_num_iterations = 100;
  Poses truth = dataset_poses;
  cbpgo::SolverSummary truth_summary;
  if (!cbpgo::Solve(truth_options, dataset, &truth, &truth_summary) ||
      !truth_summary.IsSolutionUsable()) {
    std::fprintf(stderr, "ERROR: ground truth solve failed: %s\n",
                 truth_summary.message.c_str());
    return 1;
  }
  std::printf("# ground truth: CB-MCB optimum of the dataset, f = %.10g\n",
              truth_summary.final_cost);
  std::printf("# %d graphs per level, translation noise %.3g m, %d threads\n",
              FLAGS_graphs, FLAGS_translation_noise, truth_summary.num_threads);
  std::printf("%-8s", "rot");
  for (const MethodSpec& m : methods) std::printf(" %14s", m.name.c_str());
  std::printf("\n");

  // Rounds: one graph per level per round, so that a run stopped early (it
  // rewrites --json after every round) has the same number of graphs at
  // every level.
  std::vector<std::vector<Graph>> graphs(levels.size());
  const auto start = std::chrono::steady_clock::now();
  for (int g = 0; g < FLAGS_graphs; ++g) {
    const double elapsed = std::chrono::duration<double>(
                               std::chrono::steady_clock::now() - start)
                               .count();
    if (g > 0 && FLAGS_max_seconds > 0.0 && elapsed > FLAGS_max_seconds) {
      std::printf("# stopped after %d graphs per level (--max_seconds)\n", g);
      break;
    }
    for (size_t l = 0; l < levels.size(); ++l) {
      cbpgo::SimulationOptions noise;
      noise.translation_noise = FLAGS_translation_noise;
      noise.rotation_noise = levels[l];
      noise.seed = FLAGS_seed + 1000 * l + g;
      Constraints constraints = dataset;
      cbpgo::Renoise(truth, noise, &constraints);

      cbpgo::SolverOptions options;
      options.num_threads = FLAGS_threads;
      options.max_num_iterations = FLAGS_max_num_iterations;
      options.method = cbpgo::Method::kVertexBased;
      options.initialization = cbpgo::Initialization::kInput;
      Graph graph;
      graph.seed = noise.seed;
      graph.f_truth_init = SolveOnce(options, constraints, truth).f;
      graph.f_star = graph.f_truth_init;
      for (const MethodSpec& m : methods) {
        options.method = m.method;
        options.initialization = m.initialization;
        graph.runs.push_back(SolveOnce(options, constraints, Poses()));
        graph.f_star = std::min(graph.f_star, graph.runs.back().f);
      }
      for (const Run& run : graph.runs) {
        graph.success.push_back(std::abs(run.f / graph.f_star - 1.0) <
                                FLAGS_success_tolerance);
      }
      graphs[l].push_back(graph);
    }
    std::fprintf(stderr, "round %d/%d done\n", g + 1, FLAGS_graphs);
    if (!FLAGS_json.empty() &&
        !WriteJson(methods, levels, graphs, truth_summary)) {
      return 1;
    }
  }
  for (size_t l = 0; l < levels.size(); ++l) {
    std::printf("%-8.3f", levels[l]);
    for (size_t k = 0; k < methods.size(); ++k) {
      int successes = 0;
      for (const Graph& graph : graphs[l]) successes += graph.success[k];
      std::printf(" %14.2f",
                  static_cast<double>(successes) / graphs[l].size());
    }
    std::printf("\n");
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage(
      "cbpgo_monte_carlo --input=G.g2o [--graphs=20] [--json=FILE]");
  cbpgo::ParseToolFlags(__FILE__, &argc, &argv);
  google::InitGoogleLogging(argv[0]);
  if (FLAGS_input.empty() || FLAGS_graphs < 1) {
    std::fprintf(stderr, "ERROR: --input is required and --graphs >= 1\n");
    return 1;
  }
  cbpgo::PoseGraphFile file;
  std::string error;
  if (!cbpgo::ReadPoseGraphFile(FLAGS_input, &file, &error)) {
    std::fprintf(stderr, "ERROR: %s\n", error.c_str());
    return 1;
  }
  // Only the anchor is passed on: every method starts from its own
  // initialization, not from the file's VERTEX lines.
  if (file.dimension == 2) {
    return MonteCarlo(cbpgo::MapOfPoses2d(), file.graph2d.constraints);
  }
  return MonteCarlo(cbpgo::MapOfPoses(), file.graph3d.constraints);
}
