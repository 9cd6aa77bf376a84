// Vertex-based pose graph optimization (VB-PGO, Sec. IV of the paper) on
// Ceres: one variable per pose, the objective of Eq. (2),
//
//   min_{T_i} f = sum_k r_k^T Omega_k r_k,  r_k = Log(Z_k^-1 T_i^-1 T_j),
//
// with one PoseGraph3dErrorTerm / PoseGraph2dErrorTerm per edge, weighted by
// SqrtInformation (so Ceres' cost is exactly f / 2), the poses on
// SE3Manifold / SE2Manifold (right perturbations), and the anchor's pose held
// constant (Remark 2: the gauge freedom). The normal equations are solved by
// SPARSE_NORMAL_CHOLESKY with SuiteSparse (CHOLMOD).
//
// Minimizer (options.levenberg_marquardt):
//  - true: Ceres' trust region with Levenberg-Marquardt, default radii.
//  - false: Gauss-Newton, realised as the same trust region with the LM
//    damping made negligible: initial and maximum radius 1e16 (damping
//    1e-16 diag(J^T J)), so every step is the Gauss-Newton step. It keeps one
//    safeguard of the trust region: a step that does not decrease f is
//    rejected (iterate unchanged, logged with step_norm 0) and the damping
//    grows until a step is accepted. (Ceres' LINE_SEARCH minimizer offers only
//    gradient-based directions, not Gauss-Newton.)
//
// Stopping, as in Sec. IX: after every accepted step, the step norm
//   |dx| = sqrt(sum_i |Minus(T_i^new, T_i^old)|^2)
// (tangent vectors, absolute) is compared with options.step_tolerance; the
// run stops with CONVERGENCE when it is smaller, or with NO_CONVERGENCE after
// options.max_num_iterations. Ceres' own function / gradient / parameter
// tolerances are set to 1e-16 / 1e-16 / 0 so that this rule governs (Ceres
// stopping on them first — e.g. an exactly zero gradient — also counts as
// CONVERGENCE). FAILURE carries Ceres' message; the poses are then the last
// accepted iterate.
//
// The summary gets: iterations, iterations_log (iteration 0 = the initial
// poses; cost = f = 2 x Ceres' cost; seconds since SolveVertexBased started),
// initial_cost and final_cost (Objective() of the initial and final poses),
// termination_type, message, num_threads, and the stages "linearization"
// (Ceres' residual + Jacobian evaluation), "factorization" (linear solver)
// and "optimization" (Ceres' whole minimizer), appended to stage_seconds.
// options.iteration_callback is called for every log entry.
//
// Self-loops (id_begin == id_end) have a constant residual Log(Z^-1); they
// are not given to Ceres but their constant is included in every cost, as
// are edges between two held vertices and priors on a held vertex.
//
// Fixed vertices and priors (solver.h): every vertex of `fixed_ids` is a
// constant parameter block and keeps its input pose bit for bit; a prior is
// a unary PosePrior3dErrorTerm / 2d residual block (no anchor is added: the
// priors and the fixed vertices fix the gauge), and every cost is
// Objective(poses, constraints, priors).

#ifndef CBPGO_CERES_ADAPTER_VERTEX_BASED_SOLVER_H_
#define CBPGO_CERES_ADAPTER_VERTEX_BASED_SOLVER_H_

#include <set>

#include "cbpgo/solver.h"
#include "cbpgo/types.h"

namespace cbpgo {

// `*poses` must hold an initial pose for every vertex of `constraints`
// (including anchor_id); it receives the optimized poses. Returns false, with
// summary->termination_type = INVALID_INPUT and a message naming the
// constraint, if a vertex has no initial pose or an information matrix is not
// symmetric positive definite; `*poses` is then unchanged. Otherwise returns
// true (also without convergence; see summary->termination_type).
bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints& constraints, int anchor_id,
                      MapOfPoses* poses, SolverSummary* summary);
bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints2d& constraints, int anchor_id,
                      MapOfPoses2d* poses, SolverSummary* summary);
// With priors and the held vertices `fixed_ids` (the anchor overloads above
// are fixed_ids = {anchor_id}, no priors); as above, a vertex of a prior or
// of fixed_ids without an initial pose is rejected.
bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints& constraints,
                      const VectorOfPosePriors& priors,
                      const std::set<int>& fixed_ids, MapOfPoses* poses,
                      SolverSummary* summary);
bool SolveVertexBased(const SolverOptions& options,
                      const VectorOfConstraints2d& constraints,
                      const VectorOfPosePriors2d& priors,
                      const std::set<int>& fixed_ids, MapOfPoses2d* poses,
                      SolverSummary* summary);

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_VERTEX_BASED_SOLVER_H_
