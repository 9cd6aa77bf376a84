// cbpgo::Solve — the one entry point for 2D and 3D pose graph optimization,
// vertex-based (VB) or cycle-based (CB), in the shape of ceres::Solver.
//
// A drop-in for BuildOptimizationProblem() + SolveOptimizationProblem() of the
// Ceres pose-graph examples:
//
//   cbpgo::SolverOptions options;            // auto: CB-MCB or VB-chordal
//   cbpgo::SolverSummary summary;
//   if (!cbpgo::Solve(options, constraints, &poses, &summary)) {
//     LOG(ERROR) << summary.message;         // bad input: nothing was solved
//   }
//   std::cout << summary.FullReport();
//
// `poses` is read and written: on input it may hold any subset of the vertices
// (the anchor, or a full initial guess for Initialization::kInput); on output
// it holds every vertex of the graph. The anchor — the vertex with the
// smallest id — keeps its input pose (identity if absent) in every method.
//
// Fixed vertices and priors (issue #14): the vertices of
// SolverOptions::fixed_ids keep their input poses (bit for bit) in every
// method and initialization, and the overloads with priors add unary terms
// r = Log(Z^-1 T_i) to f (types.h). With either there is no anchor: the
// fixed vertices and the priors' world frame fix the gauge, and a graph is
// solvable when each connected component of it has a fixed vertex or a
// prior. CB contracts them into one ground vertex (ground_contraction.h), VB
// holds the fixed blocks constant and adds a unary residual per prior.

#ifndef CBPGO_SOLVER_H_
#define CBPGO_SOLVER_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cbpgo/robust/robust_options.h"
#include "cbpgo/types.h"

namespace ceres {
class LossFunction;
}  // namespace ceres

namespace cbpgo {

enum class Method {
  // One variable per pose; Ceres, sparse normal Cholesky (Sec. IV, Eq. (2)).
  kVertexBased,
  // One variable per edge, constrained by a minimum cycle basis; SQP
  // (Sec. V, Eq. (4)-(6)).
  kCycleBasedMinimumBasis,
  // As above with the fundamental cycle basis of a BFS spanning tree.
  kCycleBasedFundamentalBasis,
  // kCycleBasedMinimumBasis or kVertexBased (from the chordal relaxation),
  // whichever the graph's sizes predict to be faster; CB also from the
  // chordal relaxation, keeping the lower f, when the odometry cycles show
  // high rotation noise and the first start converges slowly
  // (method_choice.h); SolverSummary::method,
  // initialization and method_reason say which and why. With the robust
  // back end, the sizes are those of the graph it keeps. The default: in
  // Fig. 5's Monte Carlo on every dataset its success rate is at or above
  // the best fixed method's at every noise level and it never ends above
  // CB-MCB's f (examples/benchmark/results/auto_monte_carlo.md).
  kAuto,
};

enum class Initialization {
  // Measurements for CB methods, odometry for VB: the paper's "natural"
  // initialization of each (Sec. IX).
  kDefault,
  // CB only: the relative poses start at the measurements.
  kMeasurements,
  // Poses composed from the measurements along a spanning tree that prefers
  // odometry edges (|id_end - id_begin| == 1), grown from the anchor.
  kOdometry,
  // Chordal relaxation of the rotations, then translations (Sec. VIII).
  kChordal,
  // The poses passed in (every vertex must be present).
  kInput,
};

enum class TerminationType {
  // Step norm and (CB) constraint residual fell below their tolerances.
  CONVERGENCE,
  // Stopped at max_num_iterations before converging; the poses are usable.
  NO_CONVERGENCE,
  // The solver broke down (non-finite values, failed factorization); the
  // poses are the last finite iterate.
  FAILURE,
  // The input was rejected before solving (see SolverSummary::message).
  INVALID_INPUT,
};

// "vb", "cb-mcb", "cb-fcb", "auto"
const char* MethodToString(Method method);
bool StringToMethod(const std::string& name, Method* method);
// "default", "measurements", "odometry", "chordal", "input"
const char* InitializationToString(Initialization initialization);
bool StringToInitialization(const std::string& name,
                            Initialization* initialization);
const char* TerminationTypeToString(TerminationType type);

// One line of the per-iteration trace. Iteration 0 is the initial point.
struct IterationSummary {
  int iteration = 0;
  // The shared objective f of the current poses (objective.h). For CB the
  // poses are composed from the current relative poses along the spanning
  // tree, as in Sec. IX of the paper.
  double cost = 0.0;
  // The robust cost F_rho = sum_k rho(s_k) the method minimizes
  // (SolverOptions::loss_function) of the same poses as `cost`; equals
  // `cost` without a loss.
  double robust_cost = 0.0;
  // CB: max_i ||Log(C_i)|| over the basis cycles; 0 for VB.
  double constraint_norm = 0.0;
  // Norm of the step taken to reach this iterate (0 for iteration 0).
  double step_norm = 0.0;
  // CB with globalization: the accepted step length in (0, 1]; VB: 1.
  double step_size = 1.0;
  // Wall time since Solve() started.
  double seconds = 0.0;
};

struct SolverOptions {
  Method method = Method::kAuto;
  Initialization initialization = Initialization::kDefault;

  // Stopping, as in Sec. IX of the paper.
  int max_num_iterations = 50;
  double step_tolerance = 1e-3;        // ||xi|| (CB), ||delta x|| (VB)
  double constraint_tolerance = 1e-3;  // CB: max_i ||Log(C_i)||

  // VB: Levenberg-Marquardt (Ceres' trust region) when true; Gauss-Newton
  // otherwise, realised as the same trust region with a huge fixed radius
  // (negligible damping) — see ceres_adapter/vertex_based_solver.h.
  bool levenberg_marquardt = true;

  // CB: backtracking line search on an l1 merit function of cost and
  // constraint violation (beyond the paper, which takes full SQP steps).
  bool globalization = true;
  // CB: after convergence, a few projections of the relative poses back onto
  // the constraint manifold with the last factorization, so the returned
  // cycles close to ~1e-9 rather than to constraint_tolerance.
  bool polish_constraints = true;
  // CB: also stop after a full step (no backtracking) shorter than
  // sqrt(step_tolerance) that leaves the cycles closed, without the next
  // step that the test above waits for: near the optimum the steps shrink
  // fast, so the estimate is about that next step's size from the optimum,
  // but it is not certified (at step_tolerance 1e-7 the poses stopped up to
  // 7e-6 away). For warm starts that are already close, the incremental
  // solver's updates, where the next update continues from the estimate;
  // off for one-off solves.
  bool predicted_convergence = false;

  // Robust loss rho on every edge term (ceres_adapter/robust_loss.h): the
  // methods minimize F_rho = sum_k rho(s_k), s_k = r_k^T Omega_k r_k (no
  // factor 1/2; Ceres' cost is F_rho / 2). Null: the squared loss, F_rho = f.
  // Any ceres::LossFunction works (Huber, Cauchy, ..., user-defined); its
  // scale a is a Mahalanobis distance, i.e. the loss acts from s ~ a^2.
  // Shared, never owned by a ceres::Problem (VB builds it with
  // DO_NOT_TAKE_OWNERSHIP), so SolverOptions copies freely and one loss
  // object may serve many solves; it must be safe to call Evaluate() from
  // several threads at once (Ceres' losses are). CB uses it by iteratively
  // reweighted least squares inside the SQP (cycle_based_solver.h).
  std::shared_ptr<const ceres::LossFunction> loss_function;
  // CB with a loss_function, from the measurements: seed the IRLS with the
  // cycle-consistency report of the measurements (cycle_consistency.h) at
  // this confidence — its suspect edges restart at relative poses composed
  // from the other edges, so a wrong loop closure's cycle error is not spread
  // over its cycles by the first step (cycle_based_solver.h). 0: no seeding.
  double robust_seed_confidence = 0.99;

  // The robust back end for graphs with wrong loop closures
  // (robust/robust_solver.h): odometry trusted, loop closures screened and
  // decided, the clean graph solved. Off by default; --robust on the tools.
  RobustOptions robust;

  // Vertices held at their input pose (g2o's FIX): each must be a key of the
  // poses passed to Solve(). Empty: the anchor is held, unless there are
  // priors (then nothing is held).
  std::vector<int> fixed_ids;

  // Threads for the minimum cycle basis and Ceres; 0 = all cores.
  int num_threads = 0;
  // Abort the minimum cycle basis with a clear message rather than allocate
  // more than this (bytes).
  int64_t max_memory_bytes = int64_t{16} << 30;

  // Called after every iteration (and once for iteration 0), e.g. to print
  // progress lines. Must not throw.
  std::function<void(const IterationSummary&)> iteration_callback;

  // False, with a reason, if an option is out of range.
  bool IsValid(std::string* error) const;
};

struct SolverSummary {
  Method method = Method::kCycleBasedMinimumBasis;  // as run (never kAuto)
  // Method::kAuto: the choice and its reason (method_choice.h); else empty.
  // With two starts it gives both f; the rest of the summary is the kept
  // run's, but total_seconds counts both.
  std::string method_reason;
  Initialization initialization = Initialization::kDefault;  // as resolved
  TerminationType termination_type = TerminationType::INVALID_INPUT;
  std::string message;

  int dimension = 0;  // 2 or 3
  int num_vertices = 0;
  int num_edges = 0;  // constraints, without the priors
  // |E| - |V| + 1: dimension of the cycle space. With fixed vertices or
  // priors, of the graph with them contracted into one ground vertex
  // (ground_contraction.h): each prior is an edge, the fixed vertices one.
  int nu = 0;
  int num_fixed_vertices = 0;  // SolverOptions::fixed_ids, without duplicates
  int num_priors = 0;
  // Not set by Solve(): the tools copy the reader's count of skipped lines
  // whose tag looks like a constraint (EDGE_*), per tag, so the report says
  // which measurements the solve did not see.
  std::vector<std::pair<std::string, int>> skipped_constraint_lines;

  // CB only: size of the graph after smoothing degree-2 chains, and the
  // total length of the cycle basis.
  int reduced_vertices = 0;
  int reduced_edges = 0;
  int64_t cycle_basis_total_weight = 0;

  int iterations = 0;  // iterations taken (excluding iteration 0)
  // The shared objective f (objective.h) at the start and the end, also
  // with a robust loss: one objective everywhere.
  double initial_cost = 0.0;
  double final_cost = 0.0;
  // The robust cost F_rho = sum_k rho(s_k) of the poses at the start and the
  // end (SolverOptions::loss_function); equal to the costs above without a
  // loss.
  double initial_robust_cost = 0.0;
  double final_robust_cost = 0.0;
  bool has_loss_function = false;  // SolverOptions::loss_function was set
  // CB robust seeding (robust_seed_confidence): the starts solved from
  // (0 without seeding), the kept one (lowest F_rho; 0: the report's
  // suspects restarted, 1: also the flagged cycles' loop closures) and the
  // edges it restarted, plus those the rehabilitation restarted if its rerun
  // was kept (cycle_based_solver.h).
  int num_robust_starts = 0;
  int robust_start = 0;
  int num_robust_restarts = 0;
  // CB rehabilitation: the rejected edges it restarted at their measurements
  // when its rerun was kept (0: no rerun, or not kept).
  int num_rehabilitated = 0;
  // With a loss: the constraints the loss rejects at the result, indices into
  // the constraint vector (for a file, the order of its edge lines), then
  // constraints.size() + p for prior p, increasing: rho'(s_k) < 1/4, for Geman-McClure s_k > a^2
  // (ceres_adapter/robust_loss.h). Empty without a loss.
  std::vector<int> rejected_edges;
  // With SolverOptions::robust: the decision on every input edge, in input
  // order (then every prior, as rejected_edges numbers them), and true. rejected_edges then lists the kRejected ones.
  bool robust = false;
  std::vector<EdgeDecision> edge_decisions;
  int robust_rounds = 0;                   // acceptance rounds run
  int robust_gauss_newton_iterations = 0;  // in all rounds
  // The a-posteriori variance factor the last tests used (f / degrees of
  // freedom of the kept graph, at the information they decided on:
  // robust_information_scale; robust/robust_solver.cc).
  double robust_variance_factor = 1.0;
  // The factor by which the decisions divided every stated information
  // matrix, having found it uniformly over-confident (1: they did not).
  // Costs and s are reported at the stated information.
  double robust_information_scale = 1.0;
  double max_constraint_residual = 0.0;  // CB: max_i ||Log(C_i)|| at the end
  // CB: numeric factorizations of N = G W G^T, and the SQP steps computed
  // with an earlier factor instead (warm-started solves on a given basis,
  // cycle_based_solver.h).
  int num_factorizations = 0;
  int num_preconditioned_steps = 0;
  std::vector<IterationSummary> iterations_log;

  // Wall time per stage, in execution order, e.g. {"initialization", ...},
  // {"mcb", ...}, {"symbolic_analysis", ...}, {"linearization", ...},
  // {"factorization", ...}, {"recovery", ...}. Stages a method does not have
  // are absent.
  std::vector<std::pair<std::string, double>> stage_seconds;
  double total_seconds = 0.0;
  int num_threads = 0;  // as resolved

  bool IsSolutionUsable() const {
    return termination_type == TerminationType::CONVERGENCE ||
           termination_type == TerminationType::NO_CONVERGENCE;
  }
  bool converged() const {
    return termination_type == TerminationType::CONVERGENCE;
  }
  // Adds `seconds` to the stage `name`, appending it if new.
  void AddStageTime(const std::string& name, double seconds);

  std::string BriefReport() const;  // one line
  std::string FullReport() const;   // multi-line, as ceres::Solver::Summary
};

// Solves the pose graph given by `constraints`. Returns false, with
// summary->termination_type == INVALID_INPUT and a message, if the input
// cannot be solved (invalid options, no constraints, a disconnected graph,
// an information matrix that is not positive definite, ...); `poses` is then
// unchanged. Otherwise returns true and fills `poses`, also when the solver
// did not converge (see summary->termination_type). If `initial_poses` is
// not null it receives the poses the method started from (for CB from the
// measurements: the measurements composed along the spanning tree) — what
// the tools write to poses_original.txt.
bool Solve(const SolverOptions& options, const VectorOfConstraints& constraints,
           MapOfPoses* poses, SolverSummary* summary,
           MapOfPoses* initial_poses = nullptr);
bool Solve(const SolverOptions& options,
           const VectorOfConstraints2d& constraints, MapOfPoses2d* poses,
           SolverSummary* summary, MapOfPoses2d* initial_poses = nullptr);

// The same with unary priors (types.h). Also rejected: a prior whose
// information matrix is not positive definite, a component of the graph with
// neither a fixed vertex nor a prior.
bool Solve(const SolverOptions& options, const VectorOfConstraints& constraints,
           const VectorOfPosePriors& priors, MapOfPoses* poses,
           SolverSummary* summary, MapOfPoses* initial_poses = nullptr);
bool Solve(const SolverOptions& options,
           const VectorOfConstraints2d& constraints,
           const VectorOfPosePriors2d& priors, MapOfPoses2d* poses,
           SolverSummary* summary, MapOfPoses2d* initial_poses = nullptr);

}  // namespace cbpgo

#endif  // CBPGO_SOLVER_H_
