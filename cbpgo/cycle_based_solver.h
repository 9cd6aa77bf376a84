// The cycle-based (CB) pose graph solver: SQP in the space of relative poses
// (Sec. V, VII-B/C of the paper).
//
// Variables: one relative pose T_k per edge (constraint) k. Problem (4):
//     min sum_k ||Log(Z_k^-1 T_k)||^2_{Omega_k}
//     s.t. C_i = prod_{(k, s) in cycle i} T_k^s = I  for every basis cycle i,
// over a minimum cycle basis (Method::kCycleBasedMinimumBasis) or the
// fundamental basis of a BFS tree (kCycleBasedFundamentalBasis) of the
// constraint multigraph (edge index = constraint index; parallel edges are
// cycles of length 2). Its minimizers are those of the vertex-based problem
// (2): composing the relative poses along any path gives the poses.
//
// Each iteration linearizes the edges and the cycles (cycle_linearization.h),
// solves the equality-constrained QP (5) as the minimum-norm problem (6)
// (cycle_space_system.h; the fill-reducing ordering and the symbolic
// factorization are computed once) and updates T_k <- T_k Exp(alpha xi_k).
//
// Step length alpha (SolverOptions::globalization): with it, a backtracking
// line search on the l1 merit function phi = F + mu sum_i ||beta_i||
// (F = sum_k ||S_k eta_k||^2, or F_rho with a loss; beta_i = Log(C_i)),
// mu > 2 max_i ||lambda_i|| from the QP multipliers and never decreased,
// Armijo on the directional derivative; a second-order correction step is tried before backtracking
// (the Maratos effect). Without it, full steps (the paper's pure SQP). On
// the nine benchmark files the line search accepts every full step (the two
// settings give identical iterates), so it costs only the merit evaluations;
// on very noisy random graphs (1 rad of noise, 6 seeds) it shortened some
// steps and converged in all 6, pure SQP failed to converge within 100
// iterations in 2 (cycle_based_solver_test.cc tests one of them).
//
// Robust loss (SolverOptions::loss_function): iteratively reweighted least
// squares inside the SQP. At each iterate every edge gets the weight
// w_k = rho'(s_k), s_k = ||r_k||^2 = eta_k^T Omega_k eta_k, i.e. Omega_k is
// replaced by w_k Omega_k in the QP (5) and W_k of Eq. (6) by W_k / w_k
// (w_k floored at 1e-12, for Tukey); the symbolic factorization is unchanged.
// First-order correct: the QP has the gradient of F_rho = sum_k rho(s_k) and
// drops the rho'' term of its Hessian (as Ceres' corrector would keep it),
// which keeps the QP convex for any loss. The line search's merit uses
// F = F_rho, the multipliers come from the reweighted QP, and the stopping
// rule is unchanged. The weights make G W G^T ill-conditioned, so the QP
// step is refined (at most 3 corrections with the same factor) until it
// meets G xi = -beta to 1e-3 ||beta||; otherwise the l1 merit can rise along
// it near convergence and the line search stalls. Without a loss, w_k = 1:
// the iterates are the non-robust ones exactly.
//
// Robust start (SolverOptions::robust_seed_confidence, from the measurements
// only): there every r_k = 0, so w_k = 1 and the first step would be the
// non-robust one, spreading each wrong loop closure's error over its cycles.
// Instead edges named by the cycle-consistency report (cycle_consistency.h)
// restart at T_i^-1 T_j of poses composed along a spanning tree without
// them; a wrong one then has a large residual and a small weight from the
// first iteration. Two starts: (0) the report's suspects, (1) also every
// loop closure on a flagged cycle (it catches wrong loop closures the
// suspects' set cover misses). Both are solved with the shared cycle basis
// and symbolic factorization (about twice one robust solve) and the one of
// the lower F_rho, the objective minimized, is kept (SolverSummary::
// robust_start; iteration_callback sees every start's iterations, the
// summary's log is the kept one's). Measured on graphs with 5% random loop
// closures (test/outlier_rejection_test.cc, docs/hardening.md): plain IRLS
// from the measurements ended 5-290x above the inlier optimum's objective on
// 4 of 6 graphs; with the two starts robust CB is within 1% on every tested graph
// and outlier draw but one (manhattan, draw 8: both end with one stiff inlier
// loop closure rejected, 25x). Rehabilitation: the edges the kept run rejects
// (rho' < 1/4) that the cycle-consistency report does not suspect, with the
// accepted edges at the run's relative poses, restart at their measurements
// and the SQP runs once more from that run; the rerun is kept if its F_rho is
// lower (manhattan draw 8: 1.006). At most three robust solves in all.
//
// Stopping: converged when the SQP step ||xi|| < options.step_tolerance and
// max_i ||beta_i|| < options.constraint_tolerance; at most
// options.max_num_iterations iterations. Then, with
// options.polish_constraints, simplified Newton projections
// xi = -W G^T (G W G^T)^-1 beta with the last factorization until every
// cycle closes to 1e-10 (at most 10 of them).
//
// Reported cost: the objective f (objective.h) of the poses composed from the
// relative poses along the spanning tree from the anchor (Sec. IX), and their
// robust cost F_rho; the poses written to *poses at the end are composed the
// same way.

#ifndef CBPGO_CYCLE_BASED_SOLVER_H_
#define CBPGO_CYCLE_BASED_SOLVER_H_

#include <memory>
#include <type_traits>
#include <vector>

#include "cbpgo/mcb/graph.h"
#include "cbpgo/solver.h"
#include "cbpgo/spanning_tree.h"
#include "cbpgo/types.h"

namespace cbpgo {

// `tree` is a spanning tree of the (connected) graph of `constraints`.
// *poses holds an initial pose for every vertex; the anchor tree.root_id keeps
// its pose. The relative poses start at the measurements if
// `start_from_measurements` (the paper's CB), else at T_i^-1 T_j of *poses.
// Returns false, with summary->message, if the cycle basis cannot be computed
// (e.g. its memory cap) or an information matrix is not positive definite;
// *poses is then unchanged. Otherwise returns true and writes every pose;
// summary->termination_type says whether it converged (FAILURE: non-finite
// values or a failed factorization; the poses are the last finite iterate).
// If `relative_poses` is not null it receives the final T_k, one per
// constraint (after polishing, T_i^-1 T_j of the returned poses up to the
// cycle closure).
bool SolveCycleBased(const SolverOptions& options,
                     const VectorOfConstraints& constraints,
                     const SpanningTree& tree, bool start_from_measurements,
                     MapOfPoses* poses, SolverSummary* summary,
                     std::vector<Pose3d>* relative_poses = nullptr);
bool SolveCycleBased(const SolverOptions& options,
                     const VectorOfConstraints2d& constraints,
                     const SpanningTree& tree, bool start_from_measurements,
                     MapOfPoses2d* poses, SolverSummary* summary,
                     std::vector<Pose2d>* relative_poses = nullptr);

// The same SQP on a given cycle basis and from given relative poses: for the
// incremental solver (incremental/incremental_solver.h), which keeps its own
// basis up to date and warm-starts from its last solution. `cycles` must be a
// cycle basis of the graph of `constraints` (edge = constraint index; Sec.
// V-E: any basis gives the same minimizers, a short one a sparse system);
// *relative_poses holds the start T_k, one per constraint, and receives the
// result; *poses receives every pose of the tree, composed from
// `anchor_pose` at tree.root_id. No robust starts (a loss_function still
// reweights). Returns as SolveCycleBased.
bool SolveCycleBasedOnBasis(const SolverOptions& options,
                            const VectorOfConstraints& constraints,
                            const SpanningTree& tree,
                            const std::vector<mcb::Cycle>& cycles,
                            const Pose3d& anchor_pose,
                            std::vector<Pose3d>* relative_poses,
                            MapOfPoses* poses, SolverSummary* summary);
bool SolveCycleBasedOnBasis(const SolverOptions& options,
                            const VectorOfConstraints2d& constraints,
                            const SpanningTree& tree,
                            const std::vector<mcb::Cycle>& cycles,
                            const Pose2d& anchor_pose,
                            std::vector<Pose2d>* relative_poses,
                            MapOfPoses2d* poses, SolverSummary* summary);

// SolveCycleBasedOnBasis kept alive between solves of a graph that only
// grows: the incremental solver's SQP. What one solve sets up is kept for
// the next: the edge terms (one per constraint, built once), the blocks W_k
// and G_ih of the cycle-space system (cycle_space_system.h; a new cycle is
// linearized, the old ones keep theirs until relinearized), and, with
// relinearization_threshold > 0 (and no loss_function), the linearization of
// every edge whose relative pose T_k has not moved more than the threshold
// (||Log(T_lin^-1 T_k)||) since it was last linearized — iSAM2's fluid
// relinearization in the edge space. The residuals r_k and beta_i, the
// merit function and the stopping rule always use the current T_k: a reused
// Jacobian only makes the QP step inexact, and a fixed point is a KKT point
// up to O(threshold * |lambda|). With threshold 0 every solve gives exactly
// SolveCycleBasedOnBasis' iterates.
//
// `constraints`, `tree` and `cycles` are referenced, not copied, and must
// outlive this object; between solves constraints and cycles may only be
// appended, except that Solve()'s `cycles_rewritten` says old cycles changed
// (a repair or a rebuild of the basis), which relinearizes every cycle.
template <int kDim>
class CycleSpaceSystem;

template <int kDimension>
class PersistentCycleBasedSolver {
 public:
  using Pose = std::conditional_t<kDimension == 2, Pose2d, Pose3d>;
  using Poses = std::conditional_t<kDimension == 2, MapOfPoses2d, MapOfPoses>;
  using Constraints = std::conditional_t<kDimension == 2,
                                         VectorOfConstraints2d,
                                         VectorOfConstraints>;

  PersistentCycleBasedSolver(const SolverOptions& options,
                             double relinearization_threshold,
                             const Constraints& constraints,
                             const SpanningTree& tree,
                             const std::vector<mcb::Cycle>& cycles);
  ~PersistentCycleBasedSolver();

  // As SolveCycleBasedOnBasis on the current graph.
  bool Solve(bool cycles_rewritten, const Pose& anchor_pose,
             std::vector<Pose>* relative_poses, Poses* poses,
             SolverSummary* summary);

  // The cycle-space system of the last Solve() (its G, W and factor; null
  // before the first): the robust gate conditions a candidate cycle on it
  // (CycleSpaceSystem::ConditionalCovariance).
  const CycleSpaceSystem<kDimension == 2 ? 3 : 6>* system() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

extern template class PersistentCycleBasedSolver<2>;
extern template class PersistentCycleBasedSolver<3>;

}  // namespace cbpgo

#endif  // CBPGO_CYCLE_BASED_SOLVER_H_
