// cbpgo_incremental — replays a pose graph file as a robot would have
// produced it and keeps the estimate optimal with cbpgo::IncrementalSolver:
// vertices in id order, each edge with the later of its two vertices
// (cbpgo/incremental/arrival_order.h), an update after every arrival (or
// every --batch_size arrivals), reading the newest pose after each.
//
//   cbpgo_incremental --input=intel.g2o --summary_json=intel.json
//   cbpgo_incremental --input=MIT.g2o --check_steps=20   # vs batch prefixes
//   cbpgo_incremental --input=MIT.g2o --baseline=batch   # Solve() per closure
//
// Writes poses_optimized.txt (--output_dir) in the format of the Ceres
// examples, like the other tools. Exit status: 0 every update converged;
// 1 bad input, options or I/O (nothing written); 2 some update stopped at
// --max_num_iterations (outputs written); 3 numerical failure (nothing
// written).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>
#if defined(__GLIBC__)  // defined by the headers above
#include <malloc.h>
#endif

#include "cbpgo/incremental/arrival_order.h"
#include "cbpgo/incremental/incremental_solver.h"
#include "cbpgo/io/atomic_file.h"
#include "cbpgo/io/json_writer.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/io/pose_graph_writer.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/solver.h"
#include "cbpgo/spanning_tree.h"
#include "examples/common/output_directory.h"
#include "examples/common/tool_flags.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_string(input, "", "The pose graph to replay (g2o or TORO, 2D or 3D).");
DEFINE_int32(batch_size, 1, "Arrivals (vertices with their edges) per update.");
DEFINE_string(baseline, "",
              "batch: instead of the incremental solver, solve the whole "
              "graph so far with batch CB-MCB (Solve) after every update "
              "with a loop closure, for comparison.");
DEFINE_int32(max_num_iterations, 50, "Maximum SQP iterations per update.");
DEFINE_double(step_tolerance, 1e-3, "Converged when the step norm is below.");
DEFINE_double(constraint_tolerance, 1e-3,
              "Converged only when every cycle residual is below.");
DEFINE_double(relinearization_ratio, 3.0,
              "Fluid relinearization: recompute an edge's Jacobian once its "
              "relative pose moved more than this times --step_tolerance "
              "(0: every iteration).");
DEFINE_int32(rebuild_basis_every, 200,
             "Exact minimum cycle basis every this many loop closures (0: "
             "never; the basis grows and is repaired locally).");
DEFINE_bool(predicted_convergence, true,
            "Stop an update after a full step shorter than "
            "sqrt(--step_tolerance) with the cycles closed, without the "
            "step that certifies it.");
DEFINE_bool(robust, false,
            "Test every loop closure against the estimate's prediction "
            "before it enters the basis, and keep out those that fail "
            "(IncrementalSolverOptions::robust); the JSON lists them.");
DEFINE_double(robust_confidence, 0.999,
              "With --robust: the chi-square test's confidence.");
DEFINE_double(robust_band, 2.0,
              "With --robust: a loop closure on a sharp prediction passes "
              "while its chi2 is within this many times the test's "
              "quantile.");
DEFINE_double(robust_band_spread, 20.0,
              "With --robust: how loose a prediction may be (its covariance "
              "over the loop closure's own noise) for the band to apply.");
DEFINE_int32(robust_revise_every, 100,
             "With --robust: revise the gate's decisions with the batch "
             "robust pipeline every this many of them (0: never).");
DEFINE_bool(robust_revise_at_end, true,
            "With --robust: revise them once more after the last arrival.");
DEFINE_bool(repair_basis, true,
            "Replace basis cycles made non-minimal by a new loop closure.");
DEFINE_int32(check_steps, 0,
             "At this many evenly spaced updates, solve the graph so far "
             "with batch CB-MCB and compute its exact minimum cycle basis, "
             "and report f and the basis weight against them (untimed).");
DEFINE_int32(threads, 1, "SQP threads (0 = all cores).");
DEFINE_string(output_dir, ".",
              "Where poses_optimized.txt goes (created if missing).");
DEFINE_string(summary_json, "",
              "Write steps, per-step latency, total time and final f as JSON "
              "here.");
DEFINE_bool(progress, true, "Print one line per update with a loop closure.");

namespace cbpgo {
namespace {

constexpr int kExitConverged = 0;
constexpr int kExitBadInput = 1;
constexpr int kExitNotConverged = 2;
constexpr int kExitFailure = 3;

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int Fail(const std::string& message) {
  std::cerr << "ERROR: " << message << std::endl;
  return kExitBadInput;
}

// The q-quantile of `values` (nearest rank); 0 if empty.
double Quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const size_t rank = static_cast<size_t>(
      std::ceil(q * static_cast<double>(values.size())));
  return values[std::min(values.size() - 1, rank == 0 ? 0 : rank - 1)];
}

void WriteLatency(const std::vector<double>& latencies, JsonWriter* json) {
  double sum = 0.0;
  for (const double t : latencies) sum += t;
  json->BeginObject();
  json->Key("count").Int(static_cast<int64_t>(latencies.size()));
  json->Key("median").Double(Quantile(latencies, 0.5));
  json->Key("p99").Double(Quantile(latencies, 0.99));
  json->Key("max").Double(Quantile(latencies, 1.0));
  json->Key("mean").Double(latencies.empty() ? 0.0 : sum / latencies.size());
  json->Key("sum").Double(sum);
  json->EndObject();
}

// One --check_steps row: the estimate against Solve() and the exact MCB of
// the graph so far.
struct Checkpoint {
  int step = 0;
  int num_edges = 0;
  double cost = 0.0;
  double batch_cost = 0.0;
  int64_t basis_weight = 0;
  int64_t exact_weight = 0;
};

// What a replay measured, for the report and the JSON.
struct ReplayResult {
  bool baseline = false;
  int num_steps = 0;
  int num_vertices = 0;
  int num_edges = 0;
  int nu = 0;
  std::vector<double> latencies;          // per update
  std::vector<double> closure_latencies;  // updates with a loop closure
  std::vector<Checkpoint> checkpoints;
  int total_iterations = 0;
  int num_not_converged = 0;
  int num_loop_closures = 0;
  // --robust: the file indices of the constraints and priors kept out.
  std::vector<int> rejected_constraints;
  std::vector<int> rejected_priors;
  std::vector<double> rejected_chi_squares;  // of both, in the gate's order
  int num_revisions = 0;  // --robust: the graph rebuilt by a revision
  int num_rebuilds = 0;
  int num_repairs = 0;
  int64_t basis_weight = 0;
  double cost = 0.0;
  double total_seconds = 0.0;
  // The SQP's stages summed over the updates (SolverSummary::stage_seconds),
  // and the basis maintenance.
  SolverSummary stages;
};

SolverOptions BatchOptions() {
  SolverOptions batch_options;
  batch_options.max_num_iterations = FLAGS_max_num_iterations;
  batch_options.step_tolerance = FLAGS_step_tolerance;
  batch_options.constraint_tolerance = FLAGS_constraint_tolerance;
  batch_options.num_threads = FLAGS_threads;
  return batch_options;
}

// The updates (0-based) of --check_steps, evenly spaced, the last one last.
std::vector<int> CheckSteps(int num_steps) {
  std::vector<int> check_at;
  for (int c = 1; c <= FLAGS_check_steps; ++c) {
    check_at.push_back(std::max(0, c * num_steps / FLAGS_check_steps - 1));
  }
  return check_at;
}

// The file's arrivals (arrival_order.h): its vertices with their FIX, edges
// and priors.
template <typename Graph>
std::vector<Arrival> FileArrivals(const Graph& graph) {
  std::vector<int> prior_ids;
  for (const auto& prior : graph.priors) prior_ids.push_back(prior.id);
  return ArrivalOrder(EdgeEndpoints(graph.constraints), prior_ids,
                      graph.fixed_ids);
}

// The pose a FIX holds its vertex at (the reader checks it has one).
template <typename Graph>
auto FixedPose(const Graph& graph, int id) {
  const auto it = graph.poses.find(id);
  CHECK(it != graph.poses.end()) << "FIX " << id << " without a pose";
  return it->second;
}

// The graph so far of a replay, as Solve() takes it: the constraints,
// priors and FIX of the arrivals added, and the poses the FIX hold.
template <int kDimension>
struct Prefix {
  typename IncrementalSolver<kDimension>::Constraints constraints;
  typename IncrementalTypes<kDimension>::Priors priors;
  SolverOptions options;  // the replay's, with the fixed_ids so far
  typename IncrementalSolver<kDimension>::Poses fixed;

  template <typename Graph>
  void Add(const Graph& graph, const Arrival& arrival) {
    if (arrival.fixed) {
      options.fixed_ids.push_back(arrival.id);
      fixed[arrival.id] = FixedPose(graph, arrival.id);
    }
    for (const int k : arrival.constraints) {
      constraints.push_back(graph.constraints[k]);
    }
    for (const int p : arrival.priors) priors.push_back(graph.priors[p]);
  }
  // Solve() from *poses, the fixed poses set to theirs.
  bool Solve(typename IncrementalSolver<kDimension>::Poses* poses,
             SolverSummary* summary) const {
    for (const auto& [id, pose] : fixed) (*poses)[id] = pose;
    return cbpgo::Solve(options, constraints, priors, poses, summary);
  }
};

template <int kDimension, typename Graph>
int ReplayIncremental(const Graph& graph, ReplayResult* result,
                      typename IncrementalSolver<kDimension>::Poses* poses) {
  using Solver = IncrementalSolver<kDimension>;
  using Poses = typename Solver::Poses;

  IncrementalSolverOptions options;
  options.max_num_iterations = FLAGS_max_num_iterations;
  options.step_tolerance = FLAGS_step_tolerance;
  options.constraint_tolerance = FLAGS_constraint_tolerance;
  options.num_threads = FLAGS_threads;
  options.rebuild_basis_every = FLAGS_rebuild_basis_every;
  options.relinearization_ratio = FLAGS_relinearization_ratio;
  options.repair_cycle_basis = FLAGS_repair_basis;
  options.predicted_convergence = FLAGS_predicted_convergence;
  options.robust = FLAGS_robust;
  options.robust_confidence = FLAGS_robust_confidence;
  options.robust_band = FLAGS_robust_band;
  options.robust_band_spread = FLAGS_robust_band_spread;
  options.robust_revise_every = FLAGS_robust_revise_every;
  std::string error;
  if (!options.IsValid(&error)) return Fail(error);
  // The checks' reference is the prefix's optimum, whatever the updates'
  // iteration limit.
  SolverOptions batch_options = BatchOptions();
  batch_options.max_num_iterations = std::max(
      batch_options.max_num_iterations, SolverOptions().max_num_iterations);

  const std::vector<Arrival> arrivals = FileArrivals(graph);
  if (arrivals.empty()) return Fail(FLAGS_input + ": no edges to replay");
  Solver solver(options);
  // The anchor at its file pose, as in Solve(); a fixed first vertex makes
  // the ground (the world frame) the anchor instead.
  const int anchor = arrivals.front().id;
  const auto anchor_pose = graph.poses.find(anchor);
  if (!arrivals.front().fixed) {
    CHECK(solver.AddPose(anchor,
                         anchor_pose == graph.poses.end()
                             ? typename Solver::Pose()
                             : anchor_pose->second,
                         &error));
  }

  const int num_arrivals = static_cast<int>(arrivals.size());
  const int num_steps = (num_arrivals + FLAGS_batch_size - 1) /
                        FLAGS_batch_size;
  result->num_steps = num_steps;
  const std::vector<int> check_at = CheckSteps(num_steps);
  // The file index of each AddConstraint call (k), or of each AddPrior
  // call (-1 - p): what rejected_arrivals() count.
  std::vector<int> arrival_terms;
  // Only for the checks: the graph so far.
  Prefix<kDimension> prefix{{}, {}, batch_options, {}};
  const auto replay_start = Clock::now();
  double excluded_seconds = 0.0;  // the checks' batch solves
  for (int step = 0; step < num_steps; ++step) {
    const int first = step * FLAGS_batch_size;
    const int last = std::min(num_arrivals, first + FLAGS_batch_size);
    const auto update_start = Clock::now();
    // One arrival's FIX, edges and priors, in that order (arrival_order.h);
    // the reader validated them, so a refusal is the solver's own check.
    for (int a = first; a < last; ++a) {
      const Arrival& arrival = arrivals[a];
      if (arrival.fixed &&
          !solver.AddFixedPose(arrival.id, FixedPose(graph, arrival.id),
                               &error)) {
        return Fail(FLAGS_input + ": FIX " + std::to_string(arrival.id) +
                    ": " + error);
      }
      for (const int k : arrival.constraints) {
        arrival_terms.push_back(k);
        if (!solver.AddConstraint(graph.constraints[k], &error)) {
          return Fail(FLAGS_input + ":" +
                      std::to_string(graph.constraint_lines[k]) + ": " + error);
        }
      }
      for (const int p : arrival.priors) {
        arrival_terms.push_back(-1 - p);
        if (!solver.AddPrior(graph.priors[p], &error)) {
          return Fail(FLAGS_input + ":" + std::to_string(graph.prior_lines[p]) +
                      ": " + error);
        }
      }
    }
    IncrementalSolverSummary summary;
    const bool ok = solver.Optimize(&summary);
    const typename Solver::Pose newest = solver.NewestPose();
    (void)newest;  // what a robot reads after each update
    const double latency = SecondsSince(update_start);
    if (!ok) return Fail(FLAGS_input + ": " + summary.message);
    if (!summary.IsSolutionUsable()) {
      std::cerr << "ERROR: " << FLAGS_input << ": update " << step + 1
                << " failed (" << summary.message << "); no poses written"
                << std::endl;
      return kExitFailure;
    }
    result->latencies.push_back(latency);
    result->total_iterations += summary.iterations;
    result->num_loop_closures += summary.num_loop_closures;
    result->num_rebuilds += summary.basis_rebuilt ? 1 : 0;
    result->num_revisions += summary.revised ? 1 : 0;
    result->cost = summary.final_cost;
    for (const auto& [stage, seconds] : summary.sqp_summary.stage_seconds) {
      result->stages.AddStageTime(stage, seconds);
    }
    result->stages.num_factorizations +=
        summary.sqp_summary.num_factorizations;
    result->stages.num_preconditioned_steps +=
        summary.sqp_summary.num_preconditioned_steps;
    result->stages.AddStageTime("basis_rebuild", summary.basis_seconds);
    if (summary.num_loop_closures > 0) {
      result->closure_latencies.push_back(latency);
      if (!summary.converged()) ++result->num_not_converged;
      if (FLAGS_progress) {
        std::printf(
            "step %6d/%d  id %6d  closures %5d  nu %5d  iter %2d  f "
            "%.9e  %8.5f s%s\n",
            step + 1, num_steps, solver.newest_id(),
            result->num_loop_closures, summary.nu, summary.iterations,
            summary.final_cost, latency,
            summary.converged() ? "" : "  (not converged)");
      }
    }
    if (!check_at.empty()) {
      for (int a = first; a < last; ++a) prefix.Add(graph, arrivals[a]);
    }
    if (std::binary_search(check_at.begin(), check_at.end(), step)) {
      const auto check_start = Clock::now();
      Checkpoint check;
      check.step = step + 1;
      check.num_edges = static_cast<int>(prefix.constraints.size());
      check.cost = summary.final_cost;
      check.basis_weight = solver.cycle_basis().total_weight();
      if (!prefix.constraints.empty()) {
        Poses optimum;
        SolverSummary batch;
        if (!prefix.Solve(&optimum, &batch)) {
          return Fail(FLAGS_input + ": batch check: " + batch.message);
        }
        check.batch_cost = batch.final_cost;
      }
      mcb::MinimumCycleBasisOptions mcb_options;
      mcb_options.num_threads = FLAGS_threads;
      mcb::MinimumCycleBasisSummary mcb_summary;
      mcb::MinimumCycleBasis(solver.cycle_basis().graph(), mcb_options,
                             &mcb_summary);
      check.exact_weight = mcb_summary.total_weight;
      result->checkpoints.push_back(check);
      excluded_seconds += SecondsSince(check_start);
    }
  }
  if (FLAGS_robust && FLAGS_robust_revise_at_end) {
    // The last arrivals' gate decisions revised too: the map as a whole.
    IncrementalSolverSummary summary;
    if (!solver.ReviseLoopClosures(&summary)) {
      return Fail(FLAGS_input + ": " + summary.message);
    }
    if (!summary.IsSolutionUsable()) {
      std::cerr << "ERROR: " << FLAGS_input << ": the final revision failed ("
                << summary.message << "); no poses written" << std::endl;
      return kExitFailure;
    }
    result->cost = summary.final_cost;
    result->num_revisions += summary.revised ? 1 : 0;
  }
  result->total_seconds = SecondsSince(replay_start) - excluded_seconds;
  if (solver.num_pending_constraints() > 0) {
    return Fail(FLAGS_input + ": the graph is disconnected: " +
                std::to_string(solver.num_pending_constraints()) +
                " constraints never reach vertex " + std::to_string(anchor));
  }
  result->rejected_chi_squares = solver.rejected_chi_squares();
  for (const int arrival : solver.rejected_arrivals()) {
    const int term = arrival_terms[arrival];
    if (term >= 0) {
      result->rejected_constraints.push_back(term);
    } else {
      result->rejected_priors.push_back(-1 - term);
    }
  }
  result->num_vertices = static_cast<int>(solver.poses().size());
  result->num_edges = static_cast<int>(solver.constraints().size());
  result->nu = static_cast<int>(solver.cycle_basis().cycles().size());
  result->basis_weight = solver.cycle_basis().total_weight();
  result->num_repairs = solver.cycle_basis().num_repairs();
  *poses = solver.poses();
  return kExitConverged;
}

// --baseline=batch: Solve() on the whole graph so far after every update
// that brings a loop closure (an edge between two vertices that already
// arrived), nothing between them; a last solve if poses arrived after the
// last loop closure, so that every pose has an estimate.
template <int kDimension, typename Graph>
int ReplayBatchBaseline(const Graph& graph, ReplayResult* result,
                        typename IncrementalSolver<kDimension>::Poses* poses) {
  result->baseline = true;
  const SolverOptions batch_options = BatchOptions();
  const std::vector<Arrival> arrivals = FileArrivals(graph);
  if (arrivals.empty()) return Fail(FLAGS_input + ": no edges to replay");
  const int anchor = arrivals.front().id;
  const auto anchor_pose = graph.poses.find(anchor);
  const int num_arrivals = static_cast<int>(arrivals.size());
  const int num_steps = (num_arrivals + FLAGS_batch_size - 1) /
                        FLAGS_batch_size;
  result->num_steps = num_steps;
  std::vector<char> arrived(num_arrivals, 0);
  auto arrival_of = [&arrivals](int id) {
    return std::lower_bound(arrivals.begin(), arrivals.end(), id,
                            [](const Arrival& a, int x) { return a.id < x; }) -
           arrivals.begin();
  };
  arrived[0] = 1;
  // Solve() from the measurements, the anchor at its file pose (as the
  // incremental solver's), the fixed poses so far at theirs.
  auto reset_poses = [&]() {
    poses->clear();
    if (anchor_pose != graph.poses.end()) {
      (*poses)[anchor] = anchor_pose->second;
    }
  };
  Prefix<kDimension> prefix{{}, {}, batch_options, {}};
  bool solved_all = true;
  const auto replay_start = Clock::now();
  for (int step = 0; step < num_steps; ++step) {
    const auto update_start = Clock::now();
    const int first = step * FLAGS_batch_size;
    const int last = std::min(num_arrivals, first + FLAGS_batch_size);
    int closures = 0;
    for (int a = first; a < last; ++a) {
      prefix.Add(graph, arrivals[a]);
      // A FIX or a prior changes the optimum as a loop closure does.
      closures += (arrivals[a].fixed ? 1 : 0) +
                  static_cast<int>(arrivals[a].priors.size());
      for (const int k : arrivals[a].constraints) {
        const auto& c = graph.constraints[k];
        char& begin = arrived[arrival_of(c.id_begin)];
        char& end = arrived[arrival_of(c.id_end)];
        if (begin && end) {
          ++closures;
        } else {
          begin = end = 1;
        }
      }
    }
    solved_all = false;
    const bool solve = closures > 0 && !prefix.constraints.empty();
    if (solve) {
      reset_poses();
      SolverSummary batch;
      if (!prefix.Solve(poses, &batch)) {
        return Fail(FLAGS_input + ": " + batch.message);
      }
      if (!batch.IsSolutionUsable()) {
        std::cerr << "ERROR: " << FLAGS_input << ": batch solve failed ("
                  << batch.message << ")" << std::endl;
        return kExitFailure;
      }
      solved_all = true;
      result->num_loop_closures += closures;
      result->total_iterations += batch.iterations;
      result->cost = batch.final_cost;
      result->nu = batch.nu;
      for (const auto& [stage, seconds] : batch.stage_seconds) {
        result->stages.AddStageTime(stage, seconds);
      }
      result->stages.num_factorizations += batch.num_factorizations;
      if (!batch.converged()) ++result->num_not_converged;
    }
    const double latency = SecondsSince(update_start);
    result->latencies.push_back(latency);
    if (solve) {
      result->closure_latencies.push_back(latency);
      if (FLAGS_progress) {
        std::printf("step %6d/%d  closures %5d  nu %5d  f %.9e  %8.5f s\n",
                    step + 1, num_steps, result->num_loop_closures,
                    result->nu, result->cost, latency);
      }
    }
  }
  if (!solved_all) {
    reset_poses();
    SolverSummary batch;
    if (!prefix.Solve(poses, &batch)) {
      return Fail(FLAGS_input + ": " + batch.message);
    }
    result->cost = batch.final_cost;
  }
  result->total_seconds = SecondsSince(replay_start);
  result->num_vertices = static_cast<int>(poses->size());
  result->num_edges = static_cast<int>(prefix.constraints.size());
  return kExitConverged;
}

template <int kDimension, typename Graph>
int Replay(const Graph& graph) {
  typename IncrementalSolver<kDimension>::Poses poses;
  ReplayResult result;
  const int status =
      FLAGS_baseline == "batch"
          ? ReplayBatchBaseline<kDimension>(graph, &result, &poses)
          : ReplayIncremental<kDimension>(graph, &result, &poses);
  if (status != kExitConverged) return status;
  std::string error;
  std::printf(
      "Replayed %s: %d vertices, %d edges, %d loop closures in %d updates "
      "(batch size %d)%s\n",
      FLAGS_input.c_str(), result.num_vertices, result.num_edges,
      result.num_loop_closures, result.num_steps, FLAGS_batch_size,
      result.baseline ? ", baseline: batch CB-MCB per loop closure" : "");
  if (FLAGS_robust) {
    std::printf("Robust: %d revisions; %d loop closures kept out (%d "
                "constraints, %d priors)\n",
                result.num_revisions,
                static_cast<int>(result.rejected_constraints.size() +
                                 result.rejected_priors.size()),
                static_cast<int>(result.rejected_constraints.size()),
                static_cast<int>(result.rejected_priors.size()));
  }
  std::printf("Total %.4f s; per update: median %.3e s, p99 %.3e s, max "
              "%.3e s; SQP iterations %d\n",
              result.total_seconds, Quantile(result.latencies, 0.5),
              Quantile(result.latencies, 0.99),
              Quantile(result.latencies, 1.0), result.total_iterations);
  std::printf("Final f %.10e; cycle basis weight %lld (%d rebuilds, %d "
              "repairs)\n",
              result.cost, static_cast<long long>(result.basis_weight),
              result.num_rebuilds, result.num_repairs);
  std::printf("Time per stage (s):");
  for (const auto& [stage, seconds] : result.stages.stage_seconds) {
    std::printf(" %s %.3f", stage.c_str(), seconds);
  }
  std::printf("\nFactorizations of N %d; steps with an earlier factor %d\n",
              result.stages.num_factorizations,
              result.stages.num_preconditioned_steps);
  double worst_cost_ratio = 0.0;
  double worst_weight_ratio = 0.0;
  for (const Checkpoint& check : result.checkpoints) {
    // Relative, with an absolute floor for graphs without cycles (f ~ 1e-30).
    const double cost_ratio =
        std::abs(check.cost - check.batch_cost) / (check.batch_cost + 1e-12);
    const double weight_ratio =
        check.exact_weight > 0
            ? static_cast<double>(check.basis_weight) / check.exact_weight
            : 1.0;
    worst_cost_ratio = std::max(worst_cost_ratio, cost_ratio);
    worst_weight_ratio = std::max(worst_weight_ratio, weight_ratio);
  }
  if (!result.checkpoints.empty()) {
    std::printf("Checks at %d updates: max |f - f_batch| / f_batch %.3e, "
                "max basis weight / MCB weight %.4f\n",
                static_cast<int>(result.checkpoints.size()), worst_cost_ratio,
                worst_weight_ratio);
  }

  if (!FLAGS_summary_json.empty()) {
    JsonWriter json;
    json.BeginObject();
    json.Key("input").String(FLAGS_input);
    json.Key("mode").String(result.baseline ? "batch_per_loop_closure"
                                            : "incremental");
    json.Key("dimension").Int(kDimension);
    json.Key("num_vertices").Int(result.num_vertices);
    json.Key("num_edges").Int(result.num_edges);
    json.Key("nu").Int(result.nu);
    json.Key("batch_size").Int(FLAGS_batch_size);
    json.Key("steps").Int(result.num_steps);
    json.Key("loop_closures").Int(result.num_loop_closures);
    json.Key("robust").Bool(FLAGS_robust);
    json.Key("revisions").Int(result.num_revisions);
    json.Key("rejected_constraints").BeginArray();
    for (const int k : result.rejected_constraints) json.Int(k);
    json.EndArray();
    json.Key("rejected_priors").BeginArray();
    for (const int p : result.rejected_priors) json.Int(p);
    json.EndArray();
    json.Key("rejected_chi_squares").BeginArray();
    for (const double chi2 : result.rejected_chi_squares) json.Double(chi2);
    json.EndArray();
    json.Key("updates_not_converged").Int(result.num_not_converged);
    json.Key("sqp_iterations").Int(result.total_iterations);
    json.Key("total_seconds").Double(result.total_seconds);
    json.Key("latency_seconds");
    WriteLatency(result.latencies, &json);
    json.Key("loop_closure_latency_seconds");
    WriteLatency(result.closure_latencies, &json);
    json.Key("final_cost").Double(result.cost);
    json.Key("stage_seconds").BeginObject();
    for (const auto& [stage, seconds] : result.stages.stage_seconds) {
      json.Key(stage).Double(seconds);
    }
    json.EndObject();
    json.Key("factorizations").Int(result.stages.num_factorizations);
    json.Key("preconditioned_steps")
        .Int(result.stages.num_preconditioned_steps);
    json.Key("cycle_basis").BeginObject();
    json.Key("weight").Int(result.basis_weight);
    json.Key("rebuilds").Int(result.num_rebuilds);
    json.Key("repairs").Int(result.num_repairs);
    json.EndObject();
    json.Key("checks").BeginArray();
    for (const Checkpoint& check : result.checkpoints) {
      json.BeginObject();
      json.Key("step").Int(check.step);
      json.Key("num_edges").Int(check.num_edges);
      json.Key("cost").Double(check.cost);
      json.Key("batch_cost").Double(check.batch_cost);
      json.Key("basis_weight").Int(check.basis_weight);
      json.Key("mcb_weight").Int(check.exact_weight);
      json.EndObject();
    }
    json.EndArray();
    json.Key("step_latencies").BeginArray();
    for (const double t : result.latencies) json.Double(t);
    json.EndArray();
    json.EndObject();
    if (!WriteFileAtomically(FLAGS_summary_json, json.str(), &error)) {
      return Fail(error);
    }
  }
  if (!WritePoses(FLAGS_output_dir + "/poses_optimized.txt", poses, &error)) {
    return Fail(error);
  }
  if (result.num_not_converged > 0) {
    std::cerr << "WARNING: " << FLAGS_input << ": " << result.num_not_converged
              << " updates did not converge within "
              << FLAGS_max_num_iterations << " iterations" << std::endl;
    return kExitNotConverged;
  }
  return kExitConverged;
}

int Run() {
  if (FLAGS_input.empty()) return Fail("--input=FILE is required");
  if (FLAGS_batch_size < 1) return Fail("--batch_size must be >= 1");
  if (FLAGS_check_steps < 0) return Fail("--check_steps must be >= 0");
  if (FLAGS_robust && !FLAGS_baseline.empty()) {
    return Fail("--robust is for the incremental solver, not --baseline");
  }
  if (!FLAGS_baseline.empty() && FLAGS_baseline != "batch") {
    return Fail("unknown --baseline '" + FLAGS_baseline +
                "' (expected batch)");
  }
  std::string error;
  // Before the replay: a directory that cannot be made fails at once.
  if (!PrepareOutputDirectory(FLAGS_output_dir, &FLAGS_output_dir, &error)) {
    return Fail(error);
  }
  PoseGraphFile file;
  if (!ReadPoseGraphFile(FLAGS_input, &file, &error)) return Fail(error);
  return file.dimension == 2 ? Replay<2>(file.graph2d)
                             : Replay<3>(file.graph3d);
}

}  // namespace
}  // namespace cbpgo

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // A replay frees and allocates factors of N (and their solves) hundreds of
  // times as they grow. glibc raises its mmap threshold to the size of each
  // mapping freed, up to 32 MB, so the later ones come from the heap, and
  // what they leave there when freed stays resident. A fixed threshold of
  // 1 MB maps the large ones and unmaps them on free: peak RSS of sphere2500's
  // first 1000 poses 37.9 -> 33.8 MB for about the same page faults (256 KB:
  // 31.4 MB, 4x the faults); docs/incremental.md, section 7.
  mallopt(M_MMAP_THRESHOLD, 1 << 20);
#endif
  google::InitGoogleLogging(argv[0]);
  FLAGS_logtostderr = true;
  gflags::SetUsageMessage(
      "cbpgo_incremental: replay a pose graph as a robot would have built "
      "it, optimizing in the cycle space after every arrival.\n  " +
      std::string(argv[0]) + " --input=FILE.g2o [--batch_size=K]");
  cbpgo::ParseToolFlags(__FILE__, &argc, &argv);
  if (argc > 1) {
    std::cerr << "ERROR: unexpected argument '" << argv[1]
              << "' (flags are --name=value; see --help)" << std::endl;
    return 1;
  }
  return cbpgo::Run();
}
