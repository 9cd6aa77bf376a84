#include "cbpgo/cycle_based_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "Eigen/LU"
#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/cycle_consistency.h"
#include "cbpgo/cycle_space_system.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/mcb/parallel_for.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

// Armijo constant of the line search, its backtracking factor and limit.
constexpr double kArmijo = 1e-4;
constexpr double kBacktrack = 0.5;
constexpr int kMaxBacktracks = 30;
// The penalty mu exceeds the multipliers' bound 2 max ||lambda_i|| by this
// factor (strictly larger, so the merit function is exact).
constexpr double kPenaltyMargin = 1.1;
// Polishing: the target closure of every cycle and the projections allowed.
constexpr double kPolishTolerance = 1e-10;
constexpr int kMaxPolishSteps = 10;
// IRLS: the smallest edge weight rho'(s_k). A loss whose rho' vanishes (Tukey
// beyond its scale) would make W_k = M_k M_k^T / rho' infinite; with the floor
// such an edge is merely 1e12 times cheaper to move than an inlier. Not
// larger: manhattan's information matrices span 1e2..1e8, and with a floor of
// 1e-6 a rejected loop closure of information 1e8 stayed as stiff in the QP as
// an inlier of 1e2 and dragged its vertices off (robust CB ended at 3.9x the
// inlier optimum there instead of 1.006, docs/hardening.md).
constexpr double kMinWeight = 1e-12;
// Linearization: the fewest edges / cycles a thread is started for (see
// mcb::ParallelFor; an SE(3) edge takes ~5 us, a cycle a few edges' worth).
constexpr int kEdgesPerThread = 256;
constexpr int kCyclesPerThread = 64;
// Iterative refinement of the QP step: at most this many corrections, until
// the linearized constraints G xi = -beta hold to this fraction of beta (or
// to the absolute floor).
constexpr int kMaxRefinements = 3;
constexpr double kRefinementFraction = 1e-3;
constexpr double kRefinementFloor = 1e-12;
// Warm-started solves (reuse_factor_): corrections allowed when the step is
// computed with the previous iteration's factor.
constexpr int kMaxStaleRefinements = 8;
// A persistent solver borders its last factor with at most this many new
// cycles before it refactorizes (and re-analyzes the grown pattern).
constexpr int kMaxBorderCycles = 16;
// An edge whose information (largest diagonal entry) is below this fraction
// of the median edge's is "loose": the basis is chosen so that it lies on one
// cycle (Setup). The threshold only selects the basis, never the answer.
constexpr double kLooseEdgeRatio = 1e-8;

template <typename Traits>
class CycleBasedSolver {
 public:
  static constexpr int kDim = Traits::kTangentSize;
  using Group = typename Traits::Group;
  using Tangent = typename Traits::Tangent;
  using Jacobian = typename Traits::Jacobian;
  using Pose = typename Traits::Pose;
  using Poses = typename Traits::Poses;
  using Constraints = typename Traits::Constraints;
  using RelativePoses = std::vector<Group>;
  using Blocks = std::vector<Jacobian, Eigen::aligned_allocator<Jacobian>>;

  // `basis` (may be null): a cycle basis of the graph of `constraints` to
  // use instead of computing one (SolveCycleBasedOnBasis).
  // `relinearization_threshold` > 0 (on a given basis, without a loss):
  // fluid relinearization, see edge_current_.
  CycleBasedSolver(const SolverOptions& options,
                   const Constraints& constraints, const SpanningTree& tree,
                   SolverSummary* summary,
                   const std::vector<mcb::Cycle>* basis = nullptr,
                   double relinearization_threshold = 0.0)
      : options_(options),
        constraints_(constraints),
        tree_(tree),
        summary_(summary),
        start_(Clock::now()),
        num_threads_(mcb::ResolveNumThreads(options.num_threads)),
        loss_(options.loss_function.get()),
        given_basis_(basis),
        recover_each_iteration_(basis == nullptr),
        reuse_factor_(basis != nullptr),
        fluid_(basis != nullptr && relinearization_threshold > 0.0 &&
               loss_ == nullptr),
        relinearization_threshold_(relinearization_threshold) {}

  // Kept across solves (PersistentCycleBasedSolver): the next SolveFrom
  // reports into *summary, on the graph grown since the last one. Edges and
  // cycles may only have been appended, unless `cycles_rewritten` (a repair
  // or a rebuild of the basis changed old cycles).
  void Restart(SolverSummary* summary, bool cycles_rewritten) {
    summary_ = summary;
    start_ = Clock::now();
    cycles_rewritten_ = cycles_rewritten;
  }

  bool Solve(bool start_from_measurements, Poses* poses,
             std::vector<Pose>* relative_poses);
  const CycleSpaceSystem<kDim>* system() const { return system_.get(); }
  // The SQP from `relative` (one T_k per constraint), the anchor at
  // `anchor_pose`; the robust starts only if `robust_starts`.
  bool SolveFrom(RelativePoses relative, const Pose& anchor_pose,
                 bool robust_starts, Poses* poses,
                 std::vector<Pose>* relative_poses);

 private:
  // The edge terms, the cycle basis and the symbolic analysis: once.
  bool Setup();
  // The minimum (or fundamental) cycle basis into cycles_ (Setup).
  bool ComputeBasis();
  // One SQP run (and its polishing) from given relative poses.
  struct Run {
    RelativePoses relative;
    RelativePoses world;  // the poses, by tree slot (ComposeWorld)
    Eigen::VectorXd beta;
    double initial_cost = 0.0;
    double initial_robust_cost = 0.0;
    double cost = 0.0;
    double robust_cost = 0.0;
    int iterations = 0;
    int num_restarted = 0;
    int num_rehabilitated = 0;
    TerminationType termination = TerminationType::NO_CONVERGENCE;
    std::string message;
    std::vector<IterationSummary> log;
  };
  // The robust starts from the measurements (robust_seed_confidence), each
  // with the number of edges it restarts: (0) the cycle-consistency report's
  // suspects, (1) also every loop closure on a flagged cycle, restarted at
  // relative poses composed from the other edges. Empty: no suspect.
  bool RobustStarts(const RelativePoses& measurements,
                    std::vector<RelativePoses>* starts,
                    std::vector<int>* num_restarted);
  // The cycle-consistency report of the robust starts and rehabilitation.
  CycleConsistencyOptions SeedReportOptions() const {
    CycleConsistencyOptions report_options;
    report_options.confidence = options_.robust_seed_confidence;
    report_options.minimum_cycle_basis =
        options_.method != Method::kCycleBasedFundamentalBasis;
    report_options.num_threads = options_.num_threads;
    return report_options;
  }
  // The SQP from run->relative until convergence, then polishing.
  void RunSqp(Run* run);
  // After the robust starts: the edges *best rejects (rho' < 1/4) that the
  // cycle-consistency report does not suspect once the accepted edges take
  // *best's relative poses restart at their measurements, and the SQP runs
  // again from *best; the rerun replaces *best if its F_rho is lower.
  bool Rehabilitate(Run* best);
  // Residuals r_k, the IRLS weights w_k = rho'(||r_k||^2) (weights_), the
  // blocks W_k = J_k^-1 J_k^-T / w_k and G_ih of the system,
  // q_k = J_k^-1 r_k at `relative`; *edge_cost = sum_k rho(||r_k||^2).
  // *beta holds the cycle residuals at `relative` on entry (the SQP loop
  // has them from its line search); relinearized cycles rewrite theirs.
  // With `residuals_known`, *r holds the r_k at `relative` on entry (the
  // merit evaluated them) and edges keeping their Jacobian take them.
  // False if anything is not finite.
  bool Linearize(const RelativePoses& relative, bool residuals_known,
                 Eigen::VectorXd* r, Blocks* jacobians, Eigen::VectorXd* q,
                 Eigen::VectorXd* beta, double* edge_cost);
  // beta_i = Log(C_i), stacked.
  Eigen::VectorXd CycleResiduals(const RelativePoses& relative) const;
  // The edge residuals r_k = S_k Log(Z_k^-1 T_k) at `relative`, stacked into
  // *residuals, and their costs.
  struct EdgeCosts {
    Eigen::VectorXd residuals;
    double cost = 0.0;         // f = sum_k ||r_k||^2
    double robust_cost = 0.0;  // F_rho = sum_k rho(||r_k||^2)
  };
  // False (costs +inf) if anything is not finite.
  bool EvaluateEdges(const RelativePoses& relative, EdgeCosts* edges) const;
  // The merit function F_rho + mu sum_i ||beta_i||; +inf if not finite.
  // *edges receives the edge terms at `relative`.
  double Merit(const RelativePoses& relative, double mu,
               Eigen::VectorXd* beta, EdgeCosts* edges) const;
  // T_k * Exp(alpha xi_k) for every edge.
  static RelativePoses Retract(const RelativePoses& relative,
                               const Eigen::VectorXd& xi, double alpha);
  // The minimum-norm correction xi = -W G^T (G W G^T)^-1 beta with the last
  // factorization (second-order correction, polishing).
  Eigen::VectorXd Projection(const Eigen::VectorXd& beta) const;
  // Iterative refinement of the QP step xi with the last factorization until
  // G xi = -beta holds (kRefinementFraction); returns G xi + beta.
  Eigen::VectorXd RefineStep(const Eigen::VectorXd& beta, Eigen::VectorXd* xi,
                             int max_refinements = kMaxRefinements) const;
  static double RefinementTarget(const Eigen::VectorXd& beta) {
    return std::max(kRefinementFloor,
                    kRefinementFraction * MaxBlockNorm(beta));
  }
  // The poses composed along the tree from the anchor, by tree slot: slot 0
  // is the root, slot e + 1 the child of tree edge e (tree edges only grow,
  // so a persistent solver's slots stay valid).
  RelativePoses ComposeWorld(const RelativePoses& relative) const;
  // T_i^-1 T_j of every edge for the poses `world`: their f without a map
  // of poses (building and searching one was a third of CB's time on
  // kitti_00, a tenth of an incremental update).
  RelativePoses ImpliedRelativePoses(const RelativePoses& world) const;
  // The pose of every slot of `world` into *poses.
  void WritePoses(const RelativePoses& world, Poses* poses) const;
  // The cost of an iterate for the log: f of the poses composed from it,
  // or without recover_each_iteration_ the edge-space cost of `relative`
  // itself (*edges then holds its residuals; otherwise *edges is unchanged).
  double IterateCost(const RelativePoses& relative, double* robust_cost,
                     EdgeCosts* edges) const {
    EdgeCosts implied;
    EdgeCosts* target = recover_each_iteration_ ? &implied : edges;
    EvaluateEdges(recover_each_iteration_
                      ? ImpliedRelativePoses(ComposeWorld(relative))
                      : relative,
                  target);
    *robust_cost = target->robust_cost;
    return target->cost;
  }
  void Record(int iteration, double cost, double robust_cost,
              const Eigen::VectorXd& beta, double step_norm, double step_size);

  static double MaxBlockNorm(const Eigen::VectorXd& v) {
    double max_norm = 0.0;
    for (int i = 0; i < v.size() / kDim; ++i) {
      max_norm = std::max(max_norm, v.template segment<kDim>(kDim * i).norm());
    }
    return max_norm;
  }
  // d/dalpha sum_i ||beta_i + alpha (G xi)_i|| at alpha = 0, with
  // G xi = error - beta (-sum_i ||beta_i|| for an exact QP step).
  static double L1Slope(const Eigen::VectorXd& beta,
                        const Eigen::VectorXd& error) {
    double slope = 0.0;
    for (int i = 0; i < beta.size() / kDim; ++i) {
      const Tangent b = beta.template segment<kDim>(kDim * i);
      const Tangent direction = error.template segment<kDim>(kDim * i) - b;
      const double norm = b.norm();
      slope += norm > 0.0 ? b.dot(direction) / norm : direction.norm();
    }
    return slope;
  }
  static double SumBlockNorms(const Eigen::VectorXd& v) {
    double sum = 0.0;
    for (int i = 0; i < v.size() / kDim; ++i) {
      sum += v.template segment<kDim>(kDim * i).norm();
    }
    return sum;
  }

  const SolverOptions& options_;
  const Constraints& constraints_;
  const SpanningTree& tree_;
  SolverSummary* summary_;
  Clock::time_point start_;
  const int num_threads_;
  const ceres::LossFunction* const loss_;  // null: squared loss
  const std::vector<mcb::Cycle>* const given_basis_;  // null: compute one
  // Compose the poses after every iteration (their f is the iteration log's
  // cost, Sec. IX). Off on a given basis (the incremental solver): the log
  // then has the edge-space cost of Eq. (4), equal to f once the cycles
  // close, and the poses are composed once, at the end — composing all |V|
  // poses every iteration was a fifth of an incremental update's time.
  const bool recover_each_iteration_;
  // After the first iteration, first try the QP step with the previous
  // iteration's Cholesky factor (on a given basis, i.e. warm-started solves,
  // where one step moves the relative poses little). The blocks W_k, G_ih and
  // q_k are this iteration's and the step keeps the form xi = W G^T lambda - q
  // of the QP's stationarity; the old factor of N only preconditions the
  // refinement of lambda, accepted once G xi = -beta holds to RefineStep's
  // target (kRefinementFraction of |beta|, the batch's target for reweighted
  // steps; without a loss its fresh factor is exact to roundoff). Otherwise
  // N is refactorized as before. Replays: intel takes the old factor in every
  // second iteration, smallGrid3D in 63% of them; the tests compare with the
  // batch optimum at every update.
  const bool reuse_factor_;
  // Fluid relinearization (iSAM2's idea, in the edge space): an edge's
  // Jacobian J_k (and M_k = J_k^-1, W_k) is recomputed only when T_k has
  // moved more than relinearization_threshold_ (||Log(T_lin^-1 T_k)||) from
  // where it was last linearized, and a cycle's blocks G_ih only when one of
  // its edges was relinearized. The residuals r_k and beta_i, hence q_k, the
  // merit and the stopping rule, are always evaluated exactly at the current
  // T_k; a reused Jacobian only makes the QP step inexact, and its fixed
  // point satisfies the KKT conditions up to O(threshold * |lambda|). State
  // kept across solves of a persistent solver; new edges and cycles are
  // linearized when first seen. Without a loss only (IRLS weights change
  // W_k with every residual).
  const bool fluid_;
  const double relinearization_threshold_;
  bool cycles_rewritten_ = false;
  std::vector<char> edge_current_;      // per edge: J_k, M_k, W_k valid
  RelativePoses linearization_point_;   // per edge
  Blocks edge_jacobian_;                // J_k, per edge
  Blocks edge_inverse_;                 // M_k, per edge
  std::vector<char> relinearized_;      // per edge, this Linearize()
  std::vector<char> cycle_current_;     // per cycle: its G_ih valid

  Pose anchor_pose_;
  // Tree slots (ComposeWorld) of each tree edge's parent and of each
  // constraint's (begin, end); grown by Setup as the graph grows.
  std::unordered_map<int, int> slot_of_id_;
  std::vector<int> tree_edge_parent_slots_;
  std::vector<std::pair<int, int>> constraint_slots_;
  std::vector<double> weights_;
  std::vector<std::unique_ptr<EdgeLinearization<Traits>>> edges_;
  std::vector<mcb::Cycle> cycles_;  // the computed basis
  // The basis solved on: given_basis_ or &cycles_ (set by Setup).
  const std::vector<mcb::Cycle>* basis_ = &cycles_;
  std::unique_ptr<CycleSpaceSystem<kDim>> system_;
};

template <typename Traits>
bool CycleBasedSolver<Traits>::Setup() {
  const int num_edges = static_cast<int>(constraints_.size());
  // A persistent solver keeps the edge terms of the edges it has seen.
  edges_.reserve(num_edges);
  for (int k = static_cast<int>(edges_.size()); k < num_edges; ++k) {
    std::string error;
    edges_.push_back(EdgeLinearization<Traits>::Create(
        Traits::Measurement(constraints_[k]), constraints_[k].information,
        &error));
    if (edges_.back() == nullptr) {
      summary_->message = "constraint " + std::to_string(k) + " (" +
                          std::to_string(constraints_[k].id_begin) + " -> " +
                          std::to_string(constraints_[k].id_end) +
                          "): " + error;
      return false;
    }
  }
  if (slot_of_id_.empty()) slot_of_id_.emplace(tree_.root_id, 0);
  for (size_t e = tree_edge_parent_slots_.size(); e < tree_.edges.size();
       ++e) {
    const SpanningTree::TreeEdge& edge = tree_.edges[e];
    slot_of_id_.emplace(edge.child_id, static_cast<int>(e) + 1);
    tree_edge_parent_slots_.push_back(slot_of_id_.at(edge.parent_id));
  }
  for (int k = static_cast<int>(constraint_slots_.size()); k < num_edges;
       ++k) {
    constraint_slots_.emplace_back(slot_of_id_.at(constraints_[k].id_begin),
                                   slot_of_id_.at(constraints_[k].id_end));
  }
  if (given_basis_ != nullptr) {
    basis_ = given_basis_;
    summary_->nu = static_cast<int>(basis_->size());
  } else if (!ComputeBasis()) {
    return false;
  }
  int64_t num_entries = 0;
  for (const mcb::Cycle& cycle : *basis_) {
    num_entries += static_cast<int64_t>(cycle.size());
  }
  summary_->cycle_basis_total_weight = num_entries;
  // A persistent solver on a grown graph: appended cycles keep the blocks
  // G of the old ones (and their entry indices: entries are numbered cycle
  // by cycle), rewritten cycles are linearized afresh; W is per edge.
  const int num_cycles = static_cast<int>(basis_->size());
  if (system_ != nullptr && !cycles_rewritten_) {
    // The new cycles join the system; their analysis waits for the next
    // full factorization (RunSqp first borders the old factor).
    std::vector<std::vector<int>> cycle_edges;
    for (int i = system_->num_cycles(); i < num_cycles; ++i) {
      cycle_edges.emplace_back();
      for (const mcb::OrientedEdge& entry : (*basis_)[i]) {
        cycle_edges.back().push_back(entry.edge);
      }
    }
    system_->Append(cycle_edges, num_edges);
    return true;
  }
  cycle_current_.clear();

  // max_memory_bytes, checked before each large allocation: the blocks of
  // the system from the basis' length, then the Cholesky factor of N from
  // the symbolic analysis, before the numeric factorization allocates it.
  const auto over_memory = [this](const char* what, int64_t bytes) {
    if (bytes <= options_.max_memory_bytes) return false;
    summary_->message =
        std::string("the cycle-space system needs more memory than allowed (") +
        what + ": ~" + std::to_string((bytes + (1 << 20) - 1) >> 20) +
        " MiB > max_memory_bytes " +
        std::to_string(options_.max_memory_bytes >> 20) + " MiB)";
    return true;
  };
  if (over_memory("blocks of the cycle basis",
                  CycleSpaceSystem<kDim>::BlockBytes(num_entries,
                                                     num_edges))) {
    return false;
  }
  const auto stage = Clock::now();
  std::vector<std::vector<int>> cycle_edges(basis_->size());
  for (size_t i = 0; i < basis_->size(); ++i) {
    for (const mcb::OrientedEdge& entry : (*basis_)[i]) {
      cycle_edges[i].push_back(entry.edge);
    }
  }
  auto system = std::make_unique<CycleSpaceSystem<kDim>>(
      cycle_edges, num_edges, num_threads_);
  if (system_ != nullptr) {
    for (int k = 0; k < system_->num_edges(); ++k) system->W(k) = system_->W(k);
  }
  system_ = std::move(system);
  std::string error;
  const bool analyzed = system_->Analyze(&error);
  summary_->AddStageTime("symbolic_analysis", SecondsSince(stage));
  if (!analyzed) {
    summary_->message = error;
    return false;
  }
  if (over_memory("Cholesky factor of N = G W G^T",
                  system_->MemoryBytes() + system_->FactorBytes())) {
    return false;
  }
  return true;
}

template <typename Traits>
bool CycleBasedSolver<Traits>::ComputeBasis() {
  const int num_edges = static_cast<int>(constraints_.size());
  const std::vector<int>& ids = tree_.vertex_ids;

  // Loose edges: information below kLooseEdgeRatio of the median edge's.
  // W_k = J_k^-1 J_k^-T of such an edge dwarfs the other blocks of N, so
  // where it lies on several basis cycles their blocks of N differ from each
  // other only below its roundoff: the Cholesky factor of N is garbage (an
  // edge of information 1e-300 gave non-finite or indefinite systems). In a
  // basis where the edge lies on ONE cycle, its W_k enters one diagonal
  // block only and the factorization is exact. The optimum does not depend on
  // the basis, so this only chooses a basis: loose edges go last in the
  // graph (off the BFS tree of the FCB, which then gives each one cycle) with
  // weight |E| + 1 (more than any cycle of other edges, so the MCB has one
  // cycle through each unless a cycle needs several). Without loose edges
  // the graph is built exactly as before.
  std::vector<double> stiffness(num_edges);
  for (int k = 0; k < num_edges; ++k) {
    stiffness[k] = constraints_[k].information.diagonal().maxCoeff();
  }
  std::vector<double> sorted = stiffness;
  std::nth_element(sorted.begin(), sorted.begin() + num_edges / 2,
                   sorted.end());
  const double median = sorted[num_edges / 2];
  std::vector<int> constraint_of;  // graph edge -> constraint
  std::vector<int> loose;
  for (int k = 0; k < num_edges; ++k) {
    (stiffness[k] < kLooseEdgeRatio * median ? loose : constraint_of)
        .push_back(k);
  }
  const int num_firm = static_cast<int>(constraint_of.size());
  constraint_of.insert(constraint_of.end(), loose.begin(), loose.end());

  // The cycle basis of the constraint multigraph (Sec. V-E, VI), vertices by
  // their rank among the ids.
  auto stage = Clock::now();
  mcb::Graph graph(static_cast<int>(ids.size()));
  for (int e = 0; e < num_edges; ++e) {
    const auto& c = constraints_[constraint_of[e]];
    graph.AddEdge(tree_.IndexOf(c.id_begin), tree_.IndexOf(c.id_end),
                  e < num_firm ? 1 : int64_t{num_edges} + 1);
  }
  mcb::MinimumCycleBasisOptions mcb_options;
  mcb_options.num_threads = options_.num_threads;
  mcb_options.max_memory_bytes = options_.max_memory_bytes;
  mcb::MinimumCycleBasisSummary mcb_summary;
  cycles_ = options_.method == Method::kCycleBasedFundamentalBasis
                ? mcb::FundamentalCycleBasis(graph, mcb_options, &mcb_summary)
                : mcb::MinimumCycleBasis(graph, mcb_options, &mcb_summary);
  summary_->AddStageTime("mcb", SecondsSince(stage));
  if (!mcb_summary.success) {
    summary_->message = "cycle basis: " + mcb_summary.message;
    return false;
  }
  // Edge index = constraint index from here on.
  for (mcb::Cycle& cycle : cycles_) {
    for (mcb::OrientedEdge& entry : cycle) {
      entry.edge = constraint_of[entry.edge];
    }
  }
  summary_->nu = static_cast<int>(cycles_.size());
  summary_->reduced_vertices = mcb_summary.reduced_vertices;
  summary_->reduced_edges = mcb_summary.reduced_edges;
  return true;
}

template <typename Traits>
bool CycleBasedSolver<Traits>::RobustStarts(
    const RelativePoses& measurements, std::vector<RelativePoses>* starts,
    std::vector<int>* num_restarted) {
  // From the measurements every r_k = 0 and rho'(0) = 1: plain IRLS takes the
  // non-robust first step, the W-weighted minimum-norm correction of beta
  // (Eq. (6) with q = 0), which spreads a wrong loop closure's cycle error
  // over every edge of its cycles; from there the loss no longer tells the
  // outlier from its neighbours, and a random measurement (rotation up to
  // pi) is also far beyond where the linearized cycle constraint holds. So
  // the restarted edges take T_i^-1 T_j of the poses composed along a
  // spanning tree of the other edges (a restarted edge made a self-loop never
  // enters the tree): the cycles through it then start nearly closed by the
  // other measurements, a wrong one has a large residual, and rho' gives it
  // a small weight from the first iteration on. A wrongly restarted inlier
  // only starts off its measurement.
  CycleConsistencyReport report;
  std::string error;
  if (!CheckCycleConsistency(SeedReportOptions(), constraints_, &report,
                             &error)) {
    summary_->message = "robust seeding: " + error;
    return false;
  }
  if (report.suspects.empty()) return true;
  // Start 0: the suspects, the report's set cover of the flagged cycles. It
  // may miss a wrong loop closure whose flagged cycles another suspect
  // explains (simulated 3D, outlier draw 8: 2 of 11), which then starts at
  // its measurement and ends accepted. Start 1 also restarts every loop
  // closure (odometry rule of spanning_tree.h) on a flagged cycle; that
  // start alone restarts hundreds of inliers of manhattan from drifting
  // tree compositions and ends in a worse minimum there. Neither start is
  // right on every graph, so both run and the lower F_rho wins.
  std::vector<std::vector<char>> restart(2, std::vector<char>(
                                                constraints_.size(), 0));
  for (const SuspectEdge& s : report.suspects) {
    restart[0][s.constraint] = restart[1][s.constraint] = 1;
  }
  for (const CycleCheck& check : report.cycles) {
    if (!check.flagged) continue;
    for (const mcb::OrientedEdge& entry : check.cycle) {
      const auto& c = constraints_[entry.edge];
      if (!IsOdometry(c.id_begin, c.id_end)) restart[1][entry.edge] = 1;
    }
  }
  if (restart[1] == restart[0]) restart.pop_back();
  for (const std::vector<char>& edges : restart) {
    std::vector<std::pair<int, int>> endpoints = EdgeEndpoints(constraints_);
    for (size_t k = 0; k < constraints_.size(); ++k) {
      if (edges[k]) endpoints[k].second = endpoints[k].first;
    }
    const SpanningTree inlier_tree =
        BuildSpanningTree(endpoints, tree_.vertex_ids);
    if (!inlier_tree.IsConnected()) continue;  // no start without them
    Poses poses;
    ComposeAlongTree(inlier_tree, Measurements(constraints_), anchor_pose_,
                     &poses);
    RelativePoses relative = measurements;
    for (size_t k = 0; k < constraints_.size(); ++k) {
      if (!edges[k]) continue;
      relative[k] =
          Traits::ToGroup(poses.at(constraints_[k].id_begin)).Inverse() *
          Traits::ToGroup(poses.at(constraints_[k].id_end));
    }
    starts->push_back(std::move(relative));
    num_restarted->push_back(
        static_cast<int>(std::count(edges.begin(), edges.end(), 1)));
  }
  return true;
}

template <typename Traits>
bool CycleBasedSolver<Traits>::Rehabilitate(Run* best) {
  // Both starts can end with one stiff inlier loop closure rejected and the
  // graph bent slightly around it (manhattan, outlier draw 8: one edge with
  // s = 8e4 at the end, 0.13 at the inlier optimum; F_rho 7996.6 against
  // 7948.6). Its own Mahalanobis distance says outlier, but its cycles,
  // closed by the accepted edges at the solution, are consistent within the
  // cycles' covariance: the report tells it from a wrong one. A wrong edge
  // stays suspected and keeps its relative pose, so the rerun starts in the
  // basin *best found.
  const int num_edges = static_cast<int>(constraints_.size());
  Constraints check = constraints_;
  std::vector<char> rejected(num_edges, 0);
  for (int k = 0; k < num_edges; ++k) {
    Tangent residual;
    Jacobian jacobian;
    if (!edges_[k]->Linearize(best->relative[k], &residual, &jacobian)) {
      continue;
    }
    double rho[3];
    loss_->Evaluate(residual.squaredNorm(), rho);
    rejected[k] = rho[1] < kRejectedLossDerivative;
    if (!rejected[k]) Traits::SetMeasurement(best->relative[k], &check[k]);
  }
  CycleConsistencyReport report;
  std::string error;
  if (!CheckCycleConsistency(SeedReportOptions(), check, &report, &error)) {
    summary_->message = "robust rehabilitation: " + error;
    return false;
  }
  for (const SuspectEdge& s : report.suspects) rejected[s.constraint] = 0;
  if (std::count(rejected.begin(), rejected.end(), 1) == 0) return true;
  Run run;
  run.relative = best->relative;
  run.num_restarted = best->num_restarted;
  for (int k = 0; k < num_edges; ++k) {
    if (!rejected[k]) continue;
    run.relative[k] = Traits::Measurement(constraints_[k]);
    ++run.num_restarted;
    ++run.num_rehabilitated;
  }
  RunSqp(&run);
  if (run.termination != TerminationType::FAILURE &&
      run.robust_cost < best->robust_cost) {
    *best = std::move(run);
  }
  return true;
}

template <typename Traits>
bool CycleBasedSolver<Traits>::Linearize(const RelativePoses& relative,
                                         bool residuals_known,
                                         Eigen::VectorXd* r, Blocks* jacobians,
                                         Eigen::VectorXd* q,
                                         Eigen::VectorXd* beta,
                                         double* edge_cost) {
  const int num_edges = static_cast<int>(relative.size());
  const int num_cycles = static_cast<int>(basis_->size());
  CHECK(!residuals_known || r->size() == kDim * num_edges);
  r->resize(kDim * num_edges);
  q->resize(kDim * num_edges);
  jacobians->resize(num_edges);
  CHECK_EQ(beta->size(), kDim * num_cycles);
  weights_.resize(num_edges);
  edge_current_.resize(num_edges, 0);
  linearization_point_.resize(num_edges);
  edge_jacobian_.resize(num_edges);
  edge_inverse_.resize(num_edges);
  relinearized_.assign(num_edges, 0);
  cycle_current_.resize(num_cycles, 0);
  std::vector<double> edge_costs(num_edges, 0.0);
  // Every edge and every cycle writes only its own slots, so both loops run
  // in parallel and give the same result for any number of threads. A thread
  // takes at least kEdgesPerThread edges / kCyclesPerThread cycles (a few
  // microseconds each): below that, starting it costs more than it saves.
  std::vector<char> edge_ok(num_edges, 0);
  mcb::ParallelFor(0, num_edges, num_threads_, [&](int, int k) {
    Tangent residual;
    const bool reuse =
        fluid_ && edge_current_[k] &&
        (linearization_point_[k].Inverse() * relative[k]).Log().norm() <=
            relinearization_threshold_;
    if (reuse) {
      if (residuals_known) {
        residual = r->template segment<kDim>(kDim * k);
      } else if (!edges_[k]->Residual(relative[k], &residual)) {
        return;
      }
    } else {
      edge_current_[k] = 0;
      Jacobian& jacobian = edge_jacobian_[k];
      if (!edges_[k]->Linearize(relative[k], &residual, &jacobian)) return;
      // J_k = S_k A_k (Appendix A-A); M_k = J_k^-1 maps y_k back to xi_k.
      // By an LU with partial pivoting, not Eigen's closed-form inverse of
      // fixed sizes <= 4 (2D), which divides the cofactors by det(J_k): for
      // an information of 1e-300, det ~ (1e-150)^3 underflows to 0 although
      // every entry of J_k^-1 (~1e150) is representable
      // (fuzz/solver_fuzzer.cc).
      edge_inverse_[k] = jacobian.partialPivLu().inverse();
      if (!edge_inverse_[k].allFinite() || !residual.allFinite()) return;
      linearization_point_[k] = relative[k];
      edge_current_[k] = 1;
      relinearized_[k] = 1;
    }
    (*jacobians)[k] = edge_jacobian_[k];
    const Jacobian& m = edge_inverse_[k];
    // IRLS (Gauss-Newton on sum_k rho(||r_k||^2) without the rho'' term): the
    // QP objective sum_k w_k ||r_k + J_k xi_k||^2 has the same unconstrained
    // minimizer xi_k = -q_k, so the weight only scales the block of Eq. (6):
    // W_k = (w_k J_k^T J_k)^-1. The sparsity, hence the symbolic
    // factorization, is unchanged.
    double weight = 1.0;
    edge_costs[k] = EvaluateLoss(loss_, residual.squaredNorm(), &weight);
    if (!std::isfinite(edge_costs[k]) || !std::isfinite(weight)) return;
    weights_[k] = std::max(weight, kMinWeight);
    r->template segment<kDim>(kDim * k) = residual;
    q->template segment<kDim>(kDim * k) = m * residual;
    if (!reuse) system_->W(k) = (m * m.transpose()) / weights_[k];
    edge_ok[k] = 1;
  }, kEdgesPerThread);
  std::vector<char> cycle_ok(num_cycles, 0);
  std::vector<Blocks> thread_blocks(num_threads_);
  mcb::ParallelFor(0, num_cycles, num_threads_, [&](int thread, int i) {
    const mcb::Cycle& cycle = (*basis_)[i];
    bool reuse = fluid_ && cycle_current_[i];
    for (size_t h = 0; reuse && h < cycle.size(); ++h) {
      reuse = !relinearized_[cycle[h].edge];
    }
    if (reuse) {
      // beta_i at `relative` is already in *beta (RunSqp's invariant).
      if (!beta->template segment<kDim>(kDim * i).allFinite()) return;
      cycle_ok[i] = 1;
      return;
    }
    cycle_current_[i] = 0;
    Blocks& blocks = thread_blocks[thread];
    Tangent cycle_residual;
    if (!LinearizeCycle<Traits>(cycle, relative, &cycle_residual, &blocks) ||
        !cycle_residual.allFinite()) {
      return;
    }
    beta->template segment<kDim>(kDim * i) = cycle_residual;
    const int first = system_->entry_begin(i);
    for (size_t h = 0; h < blocks.size(); ++h) {
      if (!blocks[h].allFinite()) return;
      system_->G(first + static_cast<int>(h)) = blocks[h];
    }
    cycle_current_[i] = 1;
    cycle_ok[i] = 1;
  }, kCyclesPerThread);
  *edge_cost = 0.0;
  for (const double cost : edge_costs) *edge_cost += cost;
  return std::all_of(edge_ok.begin(), edge_ok.end(),
                     [](char ok) { return ok != 0; }) &&
         std::all_of(cycle_ok.begin(), cycle_ok.end(),
                     [](char ok) { return ok != 0; });
}

template <typename Traits>
Eigen::VectorXd CycleBasedSolver<Traits>::CycleResiduals(
    const RelativePoses& relative) const {
  Eigen::VectorXd beta(kDim * basis_->size());
  for (size_t i = 0; i < basis_->size(); ++i) {
    beta.template segment<kDim>(kDim * i) =
        CycleProduct((*basis_)[i], relative).Log();
  }
  return beta;
}

template <typename Traits>
bool CycleBasedSolver<Traits>::EvaluateEdges(const RelativePoses& relative,
                                             EdgeCosts* edges) const {
  const int num_edges = static_cast<int>(relative.size());
  edges->residuals.resize(kDim * num_edges);
  std::vector<double> costs(num_edges), robust_costs(num_edges);
  std::vector<char> ok(num_edges, 0);
  mcb::ParallelFor(0, num_edges, num_threads_, [&](int, int k) {
    Tangent residual;
    if (!edges_[k]->Residual(relative[k], &residual)) return;
    edges->residuals.template segment<kDim>(kDim * k) = residual;
    costs[k] = residual.squaredNorm();
    robust_costs[k] = EvaluateLoss(loss_, costs[k], nullptr);
    ok[k] = 1;
  }, kEdgesPerThread);
  // Summed in edge order: the same for any number of threads.
  edges->cost = edges->robust_cost = 0.0;
  for (int k = 0; k < num_edges; ++k) {
    edges->cost += costs[k];
    edges->robust_cost += robust_costs[k];
  }
  const bool finite = std::all_of(ok.begin(), ok.end(),
                                  [](char o) { return o != 0; }) &&
                      std::isfinite(edges->robust_cost) &&
                      std::isfinite(edges->cost);
  if (!finite) {
    edges->cost = edges->robust_cost = std::numeric_limits<double>::infinity();
  }
  return finite;
}

template <typename Traits>
double CycleBasedSolver<Traits>::Merit(const RelativePoses& relative,
                                       double mu, Eigen::VectorXd* beta,
                                       EdgeCosts* edges) const {
  *beta = CycleResiduals(relative);
  EvaluateEdges(relative, edges);
  const double merit = edges->robust_cost + mu * SumBlockNorms(*beta);
  return std::isfinite(merit) ? merit
                              : std::numeric_limits<double>::infinity();
}

template <typename Traits>
typename CycleBasedSolver<Traits>::RelativePoses
CycleBasedSolver<Traits>::Retract(const RelativePoses& relative,
                                  const Eigen::VectorXd& xi, double alpha) {
  RelativePoses result(relative.size());
  for (size_t k = 0; k < relative.size(); ++k) {
    const Tangent step = alpha * xi.template segment<kDim>(kDim * k);
    result[k] = relative[k] * Group::Exp(step);
  }
  return result;
}

template <typename Traits>
Eigen::VectorXd CycleBasedSolver<Traits>::Projection(
    const Eigen::VectorXd& beta) const {
  return system_->MultiplyWGTranspose(system_->Solve(-beta));
}

template <typename Traits>
Eigen::VectorXd CycleBasedSolver<Traits>::RefineStep(
    const Eigen::VectorXd& beta, Eigen::VectorXd* xi,
    int max_refinements) const {
  // With a redescending loss the IRLS weights span 1e-12..1, so N = G W G^T
  // is ill-conditioned and the step from its Cholesky factor misses the
  // linearized constraints by ~1e-3 (manhattan with 5% wrong loop closures),
  // more than beta itself near convergence: the l1 merit then rises along xi
  // and the line search stalls. Each correction xi += -W G^T N^-1 e projects
  // the error e back out; kept only while e shrinks. Without a loss e is at
  // roundoff (~1e-14) and nothing is done.
  Eigen::VectorXd error = system_->MultiplyG(*xi) + beta;
  const double target = RefinementTarget(beta);
  double error_norm = MaxBlockNorm(error);
  for (int refinement = 0;
       refinement < max_refinements && error_norm > target; ++refinement) {
    Eigen::VectorXd refined = *xi + Projection(error);
    Eigen::VectorXd refined_error = system_->MultiplyG(refined) + beta;
    const double refined_norm = MaxBlockNorm(refined_error);
    if (!(refined_norm < error_norm)) break;
    xi->swap(refined);
    error.swap(refined_error);
    error_norm = refined_norm;
  }
  return error;
}

template <typename Traits>
typename CycleBasedSolver<Traits>::RelativePoses
CycleBasedSolver<Traits>::ComposeWorld(const RelativePoses& relative) const {
  // Tree edges in BFS order: parents first (spanning_tree.h).
  RelativePoses world(tree_.edges.size() + 1);
  world[0] = Traits::ToGroup(anchor_pose_);
  for (size_t e = 0; e < tree_.edges.size(); ++e) {
    const SpanningTree::TreeEdge& edge = tree_.edges[e];
    world[e + 1] = world[tree_edge_parent_slots_[e]] *
                   Oriented(relative[edge.constraint], edge.forward ? 1 : -1);
  }
  return world;
}

template <typename Traits>
typename CycleBasedSolver<Traits>::RelativePoses
CycleBasedSolver<Traits>::ImpliedRelativePoses(
    const RelativePoses& world) const {
  RelativePoses implied(constraints_.size());
  for (size_t k = 0; k < constraints_.size(); ++k) {
    const auto [begin, end] = constraint_slots_[k];
    implied[k] = world[begin].Inverse() * world[end];
  }
  return implied;
}

template <typename Traits>
void CycleBasedSolver<Traits>::WritePoses(const RelativePoses& world,
                                          Poses* poses) const {
  if (world.empty()) return;
  (*poses)[tree_.root_id] = Traits::ToPose(world[0]);
  for (size_t e = 0; e < tree_.edges.size(); ++e) {
    (*poses)[tree_.edges[e].child_id] = Traits::ToPose(world[e + 1]);
  }
}

template <typename Traits>
void CycleBasedSolver<Traits>::Record(int iteration, double cost,
                                      double robust_cost,
                                      const Eigen::VectorXd& beta,
                                      double step_norm, double step_size) {
  IterationSummary line;
  line.iteration = iteration;
  line.cost = cost;
  line.robust_cost = robust_cost;
  line.constraint_norm = MaxBlockNorm(beta);
  line.step_norm = step_norm;
  line.step_size = step_size;
  line.seconds = SecondsSince(start_);
  summary_->iterations_log.push_back(line);
  if (options_.iteration_callback) options_.iteration_callback(line);
}

template <typename Traits>
bool CycleBasedSolver<Traits>::Solve(bool start_from_measurements,
                                     Poses* poses,
                                     std::vector<Pose>* relative_poses) {
  CHECK(poses != nullptr);
  const int num_edges = static_cast<int>(constraints_.size());
  const auto anchor = poses->find(tree_.root_id);
  CHECK(anchor != poses->end()) << "no pose for the anchor " << tree_.root_id;

  // The variables: T_k from the measurements (CB) or from the given poses.
  RelativePoses relative(num_edges);
  for (int k = 0; k < num_edges; ++k) {
    const auto& c = constraints_[k];
    if (start_from_measurements) {
      relative[k] = Traits::Measurement(c);
    } else {
      const auto begin = poses->find(c.id_begin);
      const auto end = poses->find(c.id_end);
      CHECK(begin != poses->end() && end != poses->end())
          << "no initial pose for an endpoint of constraint " << k;
      relative[k] = Traits::ToGroup(begin->second).Inverse() *
                    Traits::ToGroup(end->second);
    }
  }
  return SolveFrom(std::move(relative), anchor->second,
                   start_from_measurements, poses, relative_poses);
}

template <typename Traits>
bool CycleBasedSolver<Traits>::SolveFrom(RelativePoses relative,
                                         const Pose& anchor_pose,
                                         bool robust_starts, Poses* poses,
                                         std::vector<Pose>* relative_poses) {
  CHECK(poses != nullptr);
  CHECK(summary_ != nullptr);
  const int num_edges = static_cast<int>(constraints_.size());
  CHECK_EQ(static_cast<int>(relative.size()), num_edges);
  summary_->method = options_.method;
  summary_->dimension = Traits::kDimension;
  summary_->num_vertices = static_cast<int>(tree_.vertex_ids.size());
  summary_->num_edges = num_edges;
  summary_->iterations = 0;
  anchor_pose_ = anchor_pose;
  if (!Setup()) {
    summary_->termination_type = TerminationType::INVALID_INPUT;
    return false;
  }
  std::vector<RelativePoses> starts;
  std::vector<int> num_restarted;
  if (loss_ != nullptr && robust_starts &&
      options_.robust_seed_confidence > 0.0) {
    const auto seed_start = Clock::now();
    const bool seeded = RobustStarts(relative, &starts, &num_restarted);
    summary_->AddStageTime("robust_seeding", SecondsSince(seed_start));
    if (!seeded) {
      summary_->termination_type = TerminationType::INVALID_INPUT;
      return false;
    }
  }
  const bool seeded_starts = !starts.empty();
  if (starts.empty()) {
    starts.push_back(std::move(relative));
    num_restarted.push_back(0);
  }

  // Several robust starts share the cycle basis and the symbolic analysis;
  // the run of the lowest F_rho (the objective minimized) among the usable
  // ones is kept. Without a loss there is one start: the plain CB.
  Run best;
  int best_index = -1;
  for (size_t i = 0; i < starts.size(); ++i) {
    Run run;
    run.relative = std::move(starts[i]);
    run.num_restarted = num_restarted[i];
    RunSqp(&run);
    const bool usable = run.termination != TerminationType::FAILURE;
    const bool best_usable = best.termination != TerminationType::FAILURE;
    if (best_index < 0 || (usable && !best_usable) ||
        (usable == best_usable && run.robust_cost < best.robust_cost)) {
      best = std::move(run);
      best_index = static_cast<int>(i);
    }
  }

  if (seeded_starts && !Rehabilitate(&best)) {
    summary_->termination_type = TerminationType::INVALID_INPUT;
    return false;
  }

  WritePoses(best.world, poses);
  if (relative_poses != nullptr) {
    relative_poses->resize(num_edges);
    for (int k = 0; k < num_edges; ++k) {
      (*relative_poses)[k] = Traits::ToPose(best.relative[k]);
    }
  }
  summary_->iterations = best.iterations;
  summary_->iterations_log = std::move(best.log);
  summary_->num_robust_restarts = best.num_restarted;
  summary_->num_rehabilitated = best.num_rehabilitated;
  summary_->num_robust_starts = static_cast<int>(starts.size());
  summary_->robust_start = best_index;
  summary_->initial_cost = best.initial_cost;
  summary_->initial_robust_cost = best.initial_robust_cost;
  summary_->final_cost = best.cost;
  summary_->final_robust_cost = best.robust_cost;
  summary_->max_constraint_residual = MaxBlockNorm(best.beta);
  summary_->termination_type = best.termination;
  summary_->message = best.message;
  return true;
}

template <typename Traits>
void CycleBasedSolver<Traits>::RunSqp(Run* run) {
  const int num_edges = static_cast<int>(constraints_.size());
  RelativePoses& relative = run->relative;
  summary_->iterations_log.clear();
  auto stage = Clock::now();
  double robust_cost = 0.0;
  // The edge terms at `relative`, when an evaluation there left them (the
  // edge-space cost, the accepted trial point of the line search): the
  // next linearization takes their residuals instead of evaluating again.
  EdgeCosts current;
  bool residuals_known = !recover_each_iteration_;
  double cost = IterateCost(relative, &robust_cost, &current);
  Eigen::VectorXd beta = CycleResiduals(relative);
  summary_->AddStageTime("recovery", SecondsSince(stage));
  run->initial_cost = cost;
  run->initial_robust_cost = robust_cost;
  Record(0, cost, robust_cost, beta, 0.0, 1.0);

  TerminationType termination = TerminationType::NO_CONVERGENCE;
  std::string message = "reached max_num_iterations";
  if (!std::isfinite(cost) || !beta.allFinite()) {
    termination = TerminationType::FAILURE;
    message = "the initial relative poses give non-finite values";
  }
  double mu = 0.0;
  bool factorized = false;
  Eigen::VectorXd& r = current.residuals;
  Eigen::VectorXd q;
  Blocks jacobians;
  for (int iteration = 1; termination == TerminationType::NO_CONVERGENCE &&
                          iteration <= options_.max_num_iterations;
       ++iteration) {
    stage = Clock::now();
    double edge_cost = 0.0;
    const bool finite =
        Linearize(relative, residuals_known, &r, &jacobians, &q, &beta,
                  &edge_cost);
    summary_->AddStageTime("linearization", SecondsSince(stage));
    if (!finite) {
      termination = TerminationType::FAILURE;
      message = "non-finite linearization at iteration " +
                std::to_string(iteration);
      break;
    }

    // The QP (5) as the minimum-norm problem (6): lambda = N^-1 (G q - beta),
    // xi = W G^T lambda - q (cycle_space_system.h).
    stage = Clock::now();
    Eigen::VectorXd lambda, xi, linearized_error;
    bool have_step = false;
    if (reuse_factor_ && iteration == 1) {
      // A persistent solver's last factor, bordered by the cycles added
      // since (CycleSpaceSystem::ExtendFactor; their blocks are this
      // linearization's), preconditions the first step.
      factorized = system_->ExtendFactor(kMaxBorderCycles);
    }
    if (reuse_factor_ && factorized) {
      lambda = system_->Solve(system_->MultiplyG(q) - beta);
      xi = system_->MultiplyWGTranspose(lambda) - q;
      linearized_error = RefineStep(beta, &xi, kMaxStaleRefinements);
      have_step = xi.allFinite() &&
                  MaxBlockNorm(linearized_error) <= RefinementTarget(beta);
      summary_->num_preconditioned_steps += have_step ? 1 : 0;
    }
    if (!have_step) {
      std::string error;
      ++summary_->num_factorizations;
      factorized = system_->Factorize(&error);
      if (!factorized) {
        summary_->AddStageTime("factorization", SecondsSince(stage));
        termination = TerminationType::FAILURE;
        message = error + " at iteration " + std::to_string(iteration);
        break;
      }
      lambda = system_->Solve(system_->MultiplyG(q) - beta);
      xi = system_->MultiplyWGTranspose(lambda) - q;
      linearized_error = RefineStep(beta, &xi);
    }
    summary_->AddStageTime("factorization", SecondsSince(stage));
    if (!xi.allFinite()) {
      termination = TerminationType::FAILURE;
      message = "non-finite step at iteration " + std::to_string(iteration);
      break;
    }
    const double xi_norm = xi.norm();

    stage = Clock::now();
    double step_size = 1.0;
    bool line_search_failed = false;
    RelativePoses next;
    Eigen::VectorXd next_beta;
    EdgeCosts next_edges;  // filled by the merit of the accepted point
    bool next_evaluated = false;
    if (!options_.globalization) {
      next = Retract(relative, xi, 1.0);
      next_beta = CycleResiduals(next);
    } else {
      // l1 merit on what is minimized, F_rho = sum_k rho(s_k): exact for mu
      // larger than the multipliers 2 lambda of the QP (KKT of (6) in the y
      // variables). With a loss, lambda comes from the reweighted system,
      // whose objective has F_rho's gradient 2 w_k J_k^T r_k at xi = 0, so the
      // bound needs no extra weight. The Armijo slope is that of the
      // linearized model, dF_rho + mu d(sum ||beta_i + alpha G_i xi||), i.e.
      // dF_rho - mu sum ||beta|| when G xi = -beta exactly (RefineStep).
      mu = std::max(mu, kPenaltyMargin * 2.0 * MaxBlockNorm(lambda));
      double slope = 0.0;
      for (int k = 0; k < num_edges; ++k) {
        slope += 2.0 * weights_[k] *
                 r.template segment<kDim>(kDim * k).dot(
                     jacobians[k] * xi.template segment<kDim>(kDim * k));
      }
      slope += mu * L1Slope(beta, linearized_error);
      const double merit = edge_cost + mu * SumBlockNorms(beta);
      bool accepted = false;
      double alpha = 1.0;
      for (int trial = 0; trial <= kMaxBacktracks && !accepted; ++trial) {
        RelativePoses candidate = Retract(relative, xi, alpha);
        Eigen::VectorXd candidate_beta;
        EdgeCosts candidate_edges;
        const double candidate_merit =
            Merit(candidate, mu, &candidate_beta, &candidate_edges);
        if (slope >= 0.0 ||
            candidate_merit <= merit + kArmijo * alpha * slope) {
          accepted = true;
        } else if (trial == 0 && candidate_beta.allFinite()) {
          // Second-order correction of the rejected full step: project back
          // onto the linearized constraints at the trial point.
          RelativePoses corrected =
              Retract(candidate, Projection(candidate_beta), 1.0);
          Eigen::VectorXd corrected_beta;
          EdgeCosts corrected_edges;
          if (Merit(corrected, mu, &corrected_beta, &corrected_edges) <=
              merit + kArmijo * slope) {
            candidate.swap(corrected);
            candidate_beta.swap(corrected_beta);
            std::swap(candidate_edges, corrected_edges);
            accepted = true;
          }
        }
        if (accepted || trial == kMaxBacktracks) {
          next.swap(candidate);
          next_beta.swap(candidate_beta);
          std::swap(next_edges, candidate_edges);
          next_evaluated = true;
          step_size = alpha;
        }
        alpha *= kBacktrack;
      }
      line_search_failed = !accepted;
    }
    summary_->AddStageTime("line_search", SecondsSince(stage));
    if (!next_beta.allFinite()) {
      termination = TerminationType::FAILURE;
      message = "non-finite cycle residuals at iteration " +
                std::to_string(iteration);
      break;
    }

    stage = Clock::now();
    double next_robust_cost = next_edges.robust_cost;
    // In the edge space the merit already has the iterate's cost.
    const double next_cost =
        next_evaluated && !recover_each_iteration_
            ? next_edges.cost
            : IterateCost(next, &next_robust_cost, &next_edges);
    summary_->AddStageTime("recovery", SecondsSince(stage));
    if (!std::isfinite(next_cost)) {
      termination = TerminationType::FAILURE;
      message = "non-finite cost at iteration " + std::to_string(iteration);
      break;
    }
    relative.swap(next);
    beta.swap(next_beta);
    r.swap(next_edges.residuals);  // r stays current.residuals
    residuals_known = next_evaluated || !recover_each_iteration_;
    cost = next_cost;
    robust_cost = next_robust_cost;
    run->iterations = iteration;
    Record(iteration, cost, robust_cost, beta, step_size * xi_norm, step_size);

    const bool closed = MaxBlockNorm(beta) < options_.constraint_tolerance;
    if (xi_norm < options_.step_tolerance && closed) {
      termination = TerminationType::CONVERGENCE;
      message = "step and constraint residual below their tolerances";
    } else if (options_.predicted_convergence && closed && step_size == 1.0 &&
               xi_norm * xi_norm < options_.step_tolerance) {
      termination = TerminationType::CONVERGENCE;
      message = "full step below sqrt(step_tolerance) and constraint "
                "residual below its tolerance (predicted convergence)";
    } else if (line_search_failed) {
      // The shortest step was taken; more iterations would repeat it.
      message = "the line search could not decrease the merit function at "
                "iteration " + std::to_string(iteration);
      break;
    }
  }

  // Close every cycle to ~1e-10: simplified Newton projections with the last
  // factorization; kept only while they improve the closure.
  const bool polish = options_.polish_constraints && factorized &&
                      termination != TerminationType::FAILURE;
  if (polish) {
    stage = Clock::now();
    for (int step = 0; step < kMaxPolishSteps; ++step) {
      const double closure = MaxBlockNorm(beta);
      if (closure < kPolishTolerance) break;
      const Eigen::VectorXd correction = Projection(beta);
      if (!correction.allFinite()) break;
      RelativePoses polished = Retract(relative, correction, 1.0);
      Eigen::VectorXd polished_beta = CycleResiduals(polished);
      if (!polished_beta.allFinite() ||
          MaxBlockNorm(polished_beta) >= closure) {
        break;
      }
      relative.swap(polished);
      beta.swap(polished_beta);
    }
    summary_->AddStageTime("recovery", SecondsSince(stage));
  }
  // The poses of the result, composed once; their f is the result's.
  stage = Clock::now();
  RelativePoses world = ComposeWorld(relative);
  EdgeCosts composed;
  EvaluateEdges(ImpliedRelativePoses(world), &composed);
  cost = composed.cost;
  robust_cost = composed.robust_cost;
  summary_->AddStageTime("recovery", SecondsSince(stage));

  run->world.swap(world);
  run->beta.swap(beta);
  run->cost = cost;
  run->robust_cost = robust_cost;
  run->termination = termination;
  run->message = message;
  run->log.swap(summary_->iterations_log);
}

}  // namespace

bool SolveCycleBased(const SolverOptions& options,
                     const VectorOfConstraints& constraints,
                     const SpanningTree& tree, bool start_from_measurements,
                     MapOfPoses* poses, SolverSummary* summary,
                     std::vector<Pose3d>* relative_poses) {
  return CycleBasedSolver<CycleTraits3d>(options, constraints, tree, summary)
      .Solve(start_from_measurements, poses, relative_poses);
}

bool SolveCycleBased(const SolverOptions& options,
                     const VectorOfConstraints2d& constraints,
                     const SpanningTree& tree, bool start_from_measurements,
                     MapOfPoses2d* poses, SolverSummary* summary,
                     std::vector<Pose2d>* relative_poses) {
  return CycleBasedSolver<CycleTraits2d>(options, constraints, tree, summary)
      .Solve(start_from_measurements, poses, relative_poses);
}

namespace {

template <typename Traits>
std::vector<typename Traits::Group> ToGroups(
    const std::vector<typename Traits::Pose>& relative_poses) {
  std::vector<typename Traits::Group> relative(relative_poses.size());
  for (size_t k = 0; k < relative.size(); ++k) {
    relative[k] = Traits::ToGroup(relative_poses[k]);
  }
  return relative;
}

template <typename Traits>
bool SolveOnBasis(const SolverOptions& options,
                  const typename Traits::Constraints& constraints,
                  const SpanningTree& tree,
                  const std::vector<mcb::Cycle>& cycles,
                  const typename Traits::Pose& anchor_pose,
                  std::vector<typename Traits::Pose>* relative_poses,
                  typename Traits::Poses* poses, SolverSummary* summary) {
  CHECK(relative_poses != nullptr);
  CHECK_EQ(relative_poses->size(), constraints.size());
  return CycleBasedSolver<Traits>(options, constraints, tree, summary, &cycles)
      .SolveFrom(ToGroups<Traits>(*relative_poses), anchor_pose,
                 /*robust_starts=*/false, poses, relative_poses);
}

}  // namespace

bool SolveCycleBasedOnBasis(const SolverOptions& options,
                            const VectorOfConstraints& constraints,
                            const SpanningTree& tree,
                            const std::vector<mcb::Cycle>& cycles,
                            const Pose3d& anchor_pose,
                            std::vector<Pose3d>* relative_poses,
                            MapOfPoses* poses, SolverSummary* summary) {
  return SolveOnBasis<CycleTraits3d>(options, constraints, tree, cycles,
                                     anchor_pose, relative_poses, poses,
                                     summary);
}

bool SolveCycleBasedOnBasis(const SolverOptions& options,
                            const VectorOfConstraints2d& constraints,
                            const SpanningTree& tree,
                            const std::vector<mcb::Cycle>& cycles,
                            const Pose2d& anchor_pose,
                            std::vector<Pose2d>* relative_poses,
                            MapOfPoses2d* poses, SolverSummary* summary) {
  return SolveOnBasis<CycleTraits2d>(options, constraints, tree, cycles,
                                     anchor_pose, relative_poses, poses,
                                     summary);
}

template <int kDimension>
struct PersistentCycleBasedSolver<kDimension>::Impl {
  using Traits =
      std::conditional_t<kDimension == 2, CycleTraits2d, CycleTraits3d>;
  Impl(const SolverOptions& o, double threshold, const Constraints& constraints,
       const SpanningTree& tree, const std::vector<mcb::Cycle>& cycles)
      : options(o),
        solver(options, constraints, tree, nullptr, &cycles, threshold) {}
  const SolverOptions options;  // solver refers to it
  CycleBasedSolver<Traits> solver;
};

template <int kDimension>
PersistentCycleBasedSolver<kDimension>::PersistentCycleBasedSolver(
    const SolverOptions& options, double relinearization_threshold,
    const Constraints& constraints, const SpanningTree& tree,
    const std::vector<mcb::Cycle>& cycles)
    : impl_(std::make_unique<Impl>(options, relinearization_threshold,
                                   constraints, tree, cycles)) {}

template <int kDimension>
PersistentCycleBasedSolver<kDimension>::~PersistentCycleBasedSolver() =
    default;

template <int kDimension>
bool PersistentCycleBasedSolver<kDimension>::Solve(
    bool cycles_rewritten, const Pose& anchor_pose,
    std::vector<Pose>* relative_poses, Poses* poses, SolverSummary* summary) {
  CHECK(relative_poses != nullptr);
  CHECK(summary != nullptr);
  impl_->solver.Restart(summary, cycles_rewritten);
  return impl_->solver.SolveFrom(
      ToGroups<typename Impl::Traits>(*relative_poses), anchor_pose,
      /*robust_starts=*/false, poses, relative_poses);
}

template <int kDimension>
const CycleSpaceSystem<kDimension == 2 ? 3 : 6>*
PersistentCycleBasedSolver<kDimension>::system() const {
  return impl_->solver.system();
}

template class PersistentCycleBasedSolver<2>;
template class PersistentCycleBasedSolver<3>;

}  // namespace cbpgo
