#include "cbpgo/solver.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <type_traits>

#include "cbpgo/ceres_adapter/pose_graph_cost_functions.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/ceres_adapter/vertex_based_solver.h"
#include "cbpgo/chordal_initialization.h"
#include "cbpgo/cycle_based_solver.h"
#include "cbpgo/ground_contraction.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/method_choice.h"
#include "cbpgo/robust/robust_solver.h"
#include "cbpgo/rotation_noise_estimate.h"
#include "cbpgo/spanning_tree.h"
#include "glog/logging.h"

namespace cbpgo {

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                       start)
      .count();
}

bool IsCycleBased(Method method) { return method != Method::kVertexBased; }

std::string Format(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), format, value);
  return buffer;
}

// The ids of the input poses, so that a vertex without constraints makes the
// graph disconnected instead of being silently left out.
template <typename Poses>
std::vector<int> KeysOf(const Poses& poses) {
  std::vector<int> keys;
  keys.reserve(poses.size());
  for (const auto& [id, pose] : poses) keys.push_back(id);
  return keys;
}

std::string DescribeComponents(const std::vector<int>& sizes) {
  std::ostringstream out;
  out << "the graph is disconnected: " << sizes.size()
      << " connected components of sizes ";
  const size_t shown = std::min<size_t>(sizes.size(), 10);
  for (size_t i = 0; i < shown; ++i) out << (i ? ", " : "") << sizes[i];
  if (shown < sizes.size()) out << ", ...";
  out << " (vertices). cbpgo solves one connected graph with one anchor; "
         "split the file into its components to solve each";
  return out.str();
}

// One implementation for 2D and 3D: everything dimension-specific is reached
// through overloads on the constraint and pose types. With fixed vertices or
// priors the graph is first contracted into a ground vertex (the anchor of
// the contracted graph, ground_contraction.h); the methods see that graph,
// except VB, which solves the input graph with the fixed vertices constant.
template <typename Constraints, typename Priors, typename Poses>
bool SolveImpl(const SolverOptions& options, const Constraints& constraints,
               const Priors& priors, Poses* poses, SolverSummary* summary,
               Poses* initial_poses, int dimension) {
  using Pose = typename Poses::mapped_type;
  const auto start = std::chrono::steady_clock::now();
  CHECK(poses != nullptr);
  CHECK(summary != nullptr);
  *summary = SolverSummary();
  summary->method = options.method;
  summary->dimension = dimension;
  summary->has_loss_function = options.loss_function != nullptr;
  summary->num_threads = mcb::ResolveNumThreads(options.num_threads);
  auto reject = [&](const std::string& message) {
    summary->termination_type = TerminationType::INVALID_INPUT;
    summary->message = message;
    summary->total_seconds = SecondsSince(start);
    return false;
  };

  std::string error;
  if (!options.IsValid(&error)) return reject("invalid options: " + error);
  if (constraints.empty()) return reject("the pose graph has no constraints");
  // The robust back end chooses for the graph it keeps (its clean solve
  // calls Solve() again): false loop closures inflate nu (sphere2500 + 1000
  // random: 3450 / 2500 > 1.3 chose VB, 0.95 s, for a kept graph where
  // CB-MCB takes 0.65 s).
  if (options.method == Method::kAuto && !options.robust.enabled) {
    // The sizes of the graph solved: the fixed vertices are one, priors are
    // edges to the world frame (a vertex of its own without fixed ones).
    std::set<int> ids(options.fixed_ids.begin(), options.fixed_ids.end());
    const int num_fixed = static_cast<int>(ids.size());
    for (const auto& c : constraints) ids.insert({c.id_begin, c.id_end});
    for (const auto& prior : priors) ids.insert(prior.id);
    for (const auto& [id, pose] : *poses) ids.insert(id);
    const int num_vertices = static_cast<int>(ids.size()) -
                             std::max(0, num_fixed - 1) +
                             (num_fixed == 0 && !priors.empty() ? 1 : 0);
    const MethodChoice choice = ChooseMethod(
        num_vertices, static_cast<int>(constraints.size() + priors.size()),
        options.initialization, EstimateRotationNoise(constraints).sigma);
    SolverOptions chosen = options;
    chosen.method = choice.method;
    chosen.initialization = choice.initialization;
    const Poses input = *poses;
    bool ok = SolveImpl(chosen, constraints, priors, poses, summary,
                        initial_poses, dimension);
    std::string reason = choice.reason;
    const bool two_starts = choice.also_from_chordal;
    const bool converged_quickly =
        ok && summary->termination_type == TerminationType::CONVERGENCE &&
        summary->iterations < kAutoChordalStartIterations;
    if (two_starts && converged_quickly) {
      reason += " (converged in " + std::to_string(summary->iterations) +
                " iterations: one start)";
    } else if (two_starts) {
      chosen.initialization = Initialization::kChordal;
      Poses chordal = input;
      Poses chordal_initial;
      SolverSummary chordal_summary;
      const bool chordal_ok =
          SolveImpl(chosen, constraints, priors, &chordal, &chordal_summary,
                    initial_poses != nullptr ? &chordal_initial : nullptr,
                    dimension);
      const bool usable = ok && summary->IsSolutionUsable();
      const bool chordal_usable =
          chordal_ok && chordal_summary.IsSolutionUsable();
      const bool keep_chordal =
          chordal_usable &&
          (!usable || chordal_summary.final_cost < summary->final_cost);
      char buffer[160];
      std::snprintf(buffer, sizeof(buffer),
                    " (f = %.10g from the measurements, %.10g from chordal)",
                    usable ? summary->final_cost : HUGE_VAL,
                    chordal_usable ? chordal_summary.final_cost : HUGE_VAL);
      reason += buffer;
      if (keep_chordal) {
        *poses = std::move(chordal);
        if (initial_poses != nullptr) *initial_poses = std::move(chordal_initial);
        *summary = std::move(chordal_summary);
        ok = chordal_ok;
      }
    }
    summary->method_reason = std::move(reason);
    summary->total_seconds = SecondsSince(start);
    return ok;
  }
  for (size_t p = 0; p < priors.size(); ++p) {
    std::decay_t<decltype(priors[p].information)> sqrt_information;
    if (!SqrtInformation(priors[p].information, &sqrt_information)) {
      return reject("prior " + std::to_string(p) + " (on vertex " +
                    std::to_string(priors[p].id) +
                    "): the information matrix is not symmetric positive "
                    "definite");
    }
  }

  const bool grounded_graph = !priors.empty() || !options.fixed_ids.empty();
  GroundedGraph<Constraints> grounded;
  const Constraints* graph = &constraints;
  Poses work = *poses;
  if (grounded_graph) {
    if (!ContractToGround(constraints, priors, options.fixed_ids, *poses,
                          &grounded, &error)) {
      return reject(error);
    }
    graph = &grounded.constraints;
    work = ToGrounded(grounded, *poses);
  }
  // Sizes of the input graph, and nu of the graph solved.
  const auto count = [&](const SpanningTree& tree) {
    summary->num_vertices = static_cast<int>(tree.vertex_ids.size());
    summary->num_edges = static_cast<int>(graph->size());
    summary->nu = summary->num_edges - summary->num_vertices + 1;
    if (!grounded_graph) return;
    summary->num_vertices += static_cast<int>(grounded.fixed_ids.size()) - 1;
    summary->num_edges = static_cast<int>(constraints.size());
    summary->num_fixed_vertices = static_cast<int>(grounded.fixed_ids.size());
    summary->num_priors = static_cast<int>(priors.size());
  };
  // The contracted graph's poses back to the input's vertices.
  const auto expand = [&](const Poses& solved) {
    return grounded_graph ? FromGrounded(grounded, solved, *poses) : solved;
  };

  if (options.robust.enabled) {
    // Priors are loop closures there: tested, not trusted. The contracted
    // graph has no fixed vertices left.
    SolverOptions graph_options = options;
    graph_options.fixed_ids.clear();
    Poses robust_initial;
    const bool ok = SolveRobust(graph_options, *graph, &work, summary,
                                initial_poses ? &robust_initial : nullptr);
    if (ok && grounded_graph) {
      count(BuildSpanningTree(EdgeEndpoints(*graph), KeysOf(work)));
    }
    if (ok) *poses = expand(work);
    if (ok && initial_poses != nullptr) *initial_poses = expand(robust_initial);
    return ok;
  }

  Initialization initialization = options.initialization;
  if (initialization == Initialization::kDefault) {
    initialization = IsCycleBased(options.method) ? Initialization::kMeasurements
                                                  : Initialization::kOdometry;
  }
  if (initialization == Initialization::kMeasurements &&
      !IsCycleBased(options.method)) {
    return reject(
        "initialization 'measurements' initializes relative poses and applies "
        "to the cycle-based methods only; use odometry, chordal or input with "
        "vb");
  }
  summary->initialization = initialization;

  const SpanningTree tree =
      BuildSpanningTree(EdgeEndpoints(*graph), KeysOf(work));
  count(tree);
  if (tree.component_sizes.size() > 1) {
    if (grounded_graph) {
      return reject(
          "the graph is disconnected and " +
          std::to_string(tree.component_sizes.size() - 1) +
          " of its connected components have neither a fixed vertex nor a "
          "prior (their frame would be undetermined)");
    }
    return reject(DescribeComponents(tree.component_sizes));
  }

  // The anchor keeps the pose it was given (identity if none): Remark 2, the
  // gauge freedom of PGO is fixed by holding the first pose. With fixed
  // vertices or priors the anchor is the ground, at the identity.
  const auto anchor = work.find(tree.root_id);
  const Pose anchor_pose = anchor != work.end() ? anchor->second : Pose();

  const auto init_start = std::chrono::steady_clock::now();
  Poses initial;
  switch (initialization) {
    case Initialization::kMeasurements:
    case Initialization::kOdometry:
      ComposeAlongTree(tree, Measurements(*graph), anchor_pose, &initial);
      break;
    case Initialization::kChordal:
      if (!ChordalInitialization(*graph, tree, anchor_pose, &initial, &error,
                                 options.num_threads)) {
        return reject("chordal initialization failed: " + error);
      }
      break;
    case Initialization::kInput:
      for (const int id : tree.vertex_ids) {
        if (work.count(id) == 0) {
          const int input_id =
              grounded_graph ? id - GroundedGraph<Constraints>::kIdShift : id;
          return reject("initialization 'input' needs a pose for every "
                        "vertex; vertex " +
                        std::to_string(input_id) + " has none");
        }
      }
      initial = work;
      break;
    case Initialization::kDefault:
      LOG(FATAL) << "unreachable";
  }
  summary->AddStageTime("initialization", SecondsSince(init_start));
  if (initial_poses != nullptr) *initial_poses = expand(initial);

  bool ok = false;
  if (IsCycleBased(options.method)) {
    ok = SolveCycleBased(options, *graph, tree,
                         initialization == Initialization::kMeasurements,
                         &initial, summary);
    count(tree);  // the solver counts the graph it solved
  } else if (grounded_graph) {
    Poses input_graph_poses = expand(initial);
    ok = SolveVertexBased(
        options, constraints, priors,
        std::set<int>(grounded.fixed_ids.begin(), grounded.fixed_ids.end()),
        &input_graph_poses, summary);
    initial = ToGrounded(grounded, input_graph_poses);
  } else {
    ok = SolveVertexBased(options, constraints, tree.root_id, &initial,
                          summary);
  }
  summary->total_seconds = SecondsSince(start);
  if (!ok) {
    // The backends return false only for input they cannot solve (e.g. an
    // information matrix that is not positive definite).
    if (summary->termination_type != TerminationType::INVALID_INPUT) {
      summary->termination_type = TerminationType::INVALID_INPUT;
    }
    return false;
  }
  if (summary->IsSolutionUsable() ||
      summary->termination_type == TerminationType::FAILURE) {
    for (const auto& [id, pose] : expand(initial)) (*poses)[id] = pose;
    summary->rejected_edges =
        RejectedEdges(initial, *graph, options.loss_function.get());
  }
  return true;
}

}  // namespace

const char* MethodToString(Method method) {
  switch (method) {
    case Method::kVertexBased:
      return "vb";
    case Method::kCycleBasedMinimumBasis:
      return "cb-mcb";
    case Method::kCycleBasedFundamentalBasis:
      return "cb-fcb";
    case Method::kAuto:
      return "auto";
  }
  return "unknown";
}

bool StringToMethod(const std::string& name, Method* method) {
  for (const Method candidate :
       {Method::kVertexBased, Method::kCycleBasedMinimumBasis,
        Method::kCycleBasedFundamentalBasis, Method::kAuto}) {
    if (name == MethodToString(candidate)) {
      *method = candidate;
      return true;
    }
  }
  return false;
}

const char* InitializationToString(Initialization initialization) {
  switch (initialization) {
    case Initialization::kDefault:
      return "default";
    case Initialization::kMeasurements:
      return "measurements";
    case Initialization::kOdometry:
      return "odometry";
    case Initialization::kChordal:
      return "chordal";
    case Initialization::kInput:
      return "input";
  }
  return "unknown";
}

bool StringToInitialization(const std::string& name,
                            Initialization* initialization) {
  for (const Initialization candidate :
       {Initialization::kDefault, Initialization::kMeasurements,
        Initialization::kOdometry, Initialization::kChordal,
        Initialization::kInput}) {
    if (name == InitializationToString(candidate)) {
      *initialization = candidate;
      return true;
    }
  }
  return false;
}

const char* TerminationTypeToString(TerminationType type) {
  switch (type) {
    case TerminationType::CONVERGENCE:
      return "CONVERGENCE";
    case TerminationType::NO_CONVERGENCE:
      return "NO_CONVERGENCE";
    case TerminationType::FAILURE:
      return "FAILURE";
    case TerminationType::INVALID_INPUT:
      return "INVALID_INPUT";
  }
  return "UNKNOWN";
}

bool SolverOptions::IsValid(std::string* error) const {
  if (max_num_iterations < 0) {
    *error = "max_num_iterations must be >= 0";
    return false;
  }
  if (!(step_tolerance > 0.0) || !std::isfinite(step_tolerance)) {
    *error = "step_tolerance must be positive and finite";
    return false;
  }
  if (!(constraint_tolerance > 0.0) || !std::isfinite(constraint_tolerance)) {
    *error = "constraint_tolerance must be positive and finite";
    return false;
  }
  if (!(robust_seed_confidence >= 0.0 && robust_seed_confidence < 1.0)) {
    *error = "robust_seed_confidence must be in [0, 1) (0 = no seeding)";
    return false;
  }
  if (num_threads < 0) {
    *error = "num_threads must be >= 0 (0 = all cores)";
    return false;
  }
  if (!robust.IsValid(error)) return false;
  if (max_memory_bytes <= 0) {
    *error = "max_memory_bytes must be positive";
    return false;
  }
  return true;
}

void SolverSummary::AddStageTime(const std::string& name, double seconds) {
  for (auto& [stage, total] : stage_seconds) {
    if (stage == name) {
      total += seconds;
      return;
    }
  }
  stage_seconds.emplace_back(name, seconds);
}

std::string SolverSummary::BriefReport() const {
  std::ostringstream out;
  out << "cbpgo " << MethodToString(method) << " (init "
      << InitializationToString(initialization) << "), " << dimension
      << "D, |V|=" << num_vertices << " |E|=" << num_edges << " nu=" << nu
      << ": " << TerminationTypeToString(termination_type);
  if (termination_type == TerminationType::INVALID_INPUT) {
    out << " (" << message << ")";
    return out.str();
  }
  out << ", iterations " << iterations << ", cost "
      << Format("%.10g", initial_cost) << " -> " << Format("%.10g", final_cost)
      << ", " << Format("%.3f", total_seconds) << " s";
  return out.str();
}

std::string SolverSummary::FullReport() const {
  std::ostringstream out;
  out << "\ncbpgo Solver Report\n"
      << "-------------------\n";
  // Not a fixed buffer: auto's reason runs past 160 characters.
  auto row = [&out](const std::string& name, const std::string& value) {
    out << name << std::string(name.size() < 34 ? 34 - name.size() : 1, ' ')
        << value << "\n";
  };
  row("Method", MethodToString(method));
  if (!method_reason.empty()) row("Chosen by --method=auto", method_reason);
  row("Initialization", InitializationToString(initialization));
  row("Dimension", std::to_string(dimension) + "D");
  row("Vertices |V|", std::to_string(num_vertices));
  row("Edges |E|", std::to_string(num_edges));
  row("Cycle space dimension nu", std::to_string(nu));
  if (num_fixed_vertices > 0 || num_priors > 0) {
    row("Fixed vertices", std::to_string(num_fixed_vertices));
    row("Priors", std::to_string(num_priors));
  }
  for (const auto& [tag, lines] : skipped_constraint_lines) {
    row("Skipped " + tag + " lines", std::to_string(lines) + " (unsupported)");
  }
  if (method != Method::kVertexBased) {
    row("Reduced graph |V'| / |E'|", std::to_string(reduced_vertices) + " / " +
                                         std::to_string(reduced_edges));
    row("Cycle basis total length", std::to_string(cycle_basis_total_weight));
    row("Factorizations of N", std::to_string(num_factorizations));
  }
  row("Threads", std::to_string(num_threads));
  out << "\n";
  row("Initial cost f", Format("%.10e", initial_cost));
  row("Final cost f", Format("%.10e", final_cost));
  if (has_loss_function || robust) {
    row("Initial robust cost sum rho(s)", Format("%.10e", initial_robust_cost));
    row("Final robust cost sum rho(s)", Format("%.10e", final_robust_cost));
    if (method != Method::kVertexBased && !robust) {
      row("Robust starts (kept)", std::to_string(num_robust_starts) + " (" +
                                      std::to_string(robust_start) + ")");
      row("Suspect edges restarted", std::to_string(num_robust_restarts));
      row("Rehabilitated edges", std::to_string(num_rehabilitated));
    }
    if (robust) {
      int trusted = 0, by_odometry = 0, by_posterior = 0, by_loss = 0;
      for (const EdgeDecision& d : edge_decisions) {
        trusted += d.kind == EdgeDecision::Kind::kTrusted;
        if (d.kind != EdgeDecision::Kind::kRejected) continue;
        by_odometry += d.reason == EdgeDecision::Reason::kOdometryCycle;
        by_posterior += d.reason == EdgeDecision::Reason::kPosterior;
        by_loss += d.reason == EdgeDecision::Reason::kRobustLoss;
      }
      row("Trusted (odometry tree) edges", std::to_string(trusted));
      row("Loop closures", std::to_string(num_edges - trusted));
      row("Acceptance rounds (Gauss-Newton)",
          std::to_string(robust_rounds) + " (" +
              std::to_string(robust_gauss_newton_iterations) + ")");
      row("Variance factor (f / dof)", Format("%.4g", robust_variance_factor));
      if (robust_information_scale != 1.0) {
        row("Information divided by",
            Format("%.4g", robust_information_scale));
      }
      row("  rejected: odometry cycle", std::to_string(by_odometry));
      row("  rejected: posterior", std::to_string(by_posterior));
      if (by_loss > 0) row("  rejected: loss", std::to_string(by_loss));
      row("Rejected edges", std::to_string(rejected_edges.size()));
    } else {
      row("Rejected edges (rho' < 1/4)", std::to_string(rejected_edges.size()));
    }
  }
  if (method != Method::kVertexBased) {
    row("Max cycle residual", Format("%.3e", max_constraint_residual));
  }
  row("Iterations", std::to_string(iterations));
  out << "\nTime (in seconds):\n";
  for (const auto& [stage, seconds] : stage_seconds) {
    row("  " + stage, Format("%.6f", seconds));
  }
  row("Total", Format("%.6f", total_seconds));
  out << "\nTermination:                      "
      << TerminationTypeToString(termination_type);
  if (!message.empty()) out << " (" << message << ")";
  out << "\n";
  return out.str();
}

bool Solve(const SolverOptions& options, const VectorOfConstraints& constraints,
           MapOfPoses* poses, SolverSummary* summary,
           MapOfPoses* initial_poses) {
  return Solve(options, constraints, VectorOfPosePriors(), poses, summary,
               initial_poses);
}

bool Solve(const SolverOptions& options,
           const VectorOfConstraints2d& constraints, MapOfPoses2d* poses,
           SolverSummary* summary, MapOfPoses2d* initial_poses) {
  return Solve(options, constraints, VectorOfPosePriors2d(), poses, summary,
               initial_poses);
}

bool Solve(const SolverOptions& options, const VectorOfConstraints& constraints,
           const VectorOfPosePriors& priors, MapOfPoses* poses,
           SolverSummary* summary, MapOfPoses* initial_poses) {
  return SolveImpl(options, constraints, priors, poses, summary, initial_poses,
                   3);
}

bool Solve(const SolverOptions& options,
           const VectorOfConstraints2d& constraints,
           const VectorOfPosePriors2d& priors, MapOfPoses2d* poses,
           SolverSummary* summary, MapOfPoses2d* initial_poses) {
  return SolveImpl(options, constraints, priors, poses, summary, initial_poses,
                   2);
}

}  // namespace cbpgo
