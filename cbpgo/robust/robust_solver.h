// The robust back end (SolverOptions::robust): a pose graph whose loop
// closures may be wrong, as a place-recognition front end gives them, solved
// so that the false ones are left out and the true ones kept.
//
// The pipeline, for either method (CB-MCB or VB):
//  1. Odometry trusted: the edges of the spanning tree that prefers the
//     odometry chain (spanning_tree.h) are known inliers; every other edge
//     is a loop closure to decide.
//  2. Odometry cycles (odometry_cycles.h): a loop closure whose cycle with
//     the tree fails the chi-square test at RobustOptions::
//     odometry_confidence contradicts the odometry and is rejected. No
//     cycle basis is needed; the test accounts for drift, so only clear
//     contradictions fail, and wrong loop closures whose error hides in the
//     drift of a long path pass on.
//  3. Robust solve of the tree and the passing loop closures with the
//     Geman-McClure loss of scale RobustOptions::loss_scale (or
//     SolverOptions::loss_function); a loop closure with s = r^T Omega r >
//     a^2 at its result is rejected.
//  4. The clean graph (tree and kept loop closures) is solved again without
//     a loss from that result: the rejected edges' long cycles no longer
//     fill the cycle basis, and the result is the optimum of the kept set.
//  5. Second chance: a rejected loop closure whose innovation at the clean
//     solution is consistent with the posterior covariance of its relative
//     pose (relative_pose_covariance.h, chi-square at
//     RobustOptions::posterior_confidence) is consistent with the other
//     edges, whatever its own stated information: it is accepted again and
//     the clean graph re-solved (at most max_posterior_rounds times).
// SolverSummary::edge_decisions says, per edge, what was decided and why;
// rejected_edges lists the rejected ones. final_cost is the shared objective
// f of the result on the whole input graph.

#ifndef CBPGO_ROBUST_ROBUST_SOLVER_H_
#define CBPGO_ROBUST_ROBUST_SOLVER_H_

#include "cbpgo/solver.h"
#include "cbpgo/types.h"

namespace cbpgo {

// Solve() with options.robust.enabled: the same contract as Solve().
bool SolveRobust(const SolverOptions& options,
                 const VectorOfConstraints& constraints, MapOfPoses* poses,
                 SolverSummary* summary, MapOfPoses* initial_poses);
bool SolveRobust(const SolverOptions& options,
                 const VectorOfConstraints2d& constraints, MapOfPoses2d* poses,
                 SolverSummary* summary, MapOfPoses2d* initial_poses);

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_ROBUST_SOLVER_H_
