// The robust back end (SolverOptions::robust): a pose graph whose loop
// closures may be wrong, as a place-recognition front end gives them, solved
// so that the false ones are left out and the true ones kept.
//
// The pipeline, for either method (CB-MCB or VB):
//  1. Odometry trusted: the edges of the spanning tree that prefers the
//     odometry chain (spanning_tree.h) are known inliers; every other edge
//     is a loop closure to decide. The estimate starts at the odometry.
//  2. Rounds of acceptance, sharpest prediction first. Every undecided loop
//     closure is tested against the current estimate: its innovation and
//     the covariance of its predicted relative pose, first the odometry
//     cycle's exactly propagated one (odometry_cycles.h), then the posterior
//     of the accepted graph (relative_pose_covariance.h). One that fails the
//     chi-square test at RobustOptions::confidence is rejected for this
//     round, and so is one that passes only beyond the threshold of
//     RobustOptions::corroboration_confidence unless another loop closure
//     in play corroborates it (pairwise_consistency.h); of those that
//     pass, round r of RobustOptions::max_rounds
//     accepts the ones whose prediction is sharp enough (PredictionSpread
//     <= sharp_spread spread_growth^r; the last round takes every passing
//     one). Gauss-Newton on the accepted graph updates the estimate (in 3D
//     from the chordal initialization of the accepted graph when the
//     estimate is far from it); a
//     round that makes the graph's variance factor jump is undone and
//     retried with its sharper half; an accepted loop closure the others
//     now contradict leaves (data snooping), and the next round re-tests
//     every loop closure not accepted. Accepting true loop closures tightens
//     the posterior everywhere they close loops, so a wrong loop closure whose
//     error first hid in the odometry's drift meets a sharp prediction and
//     fails, while a true one whose stated information is over-confident is
//     judged against the uncertainty of the rest of the graph, not its own.
//  3. The clean graph (tree and accepted loop closures) is solved by the
//     requested method from that estimate; the rejected edges' long cycles
//     never enter the cycle basis. Last tests at its optimum against the
//     band of tail_reach.h (how far the accepted loop closures' own
//     leave-one-out chi2 reach): an accepted one beyond it leaves, a
//     rejected one within it joins (beyond the test's threshold, only if an
//     accepted one corroborates it), and the clean graph is solved again;
//     finally, if a dropped loop closure had bent the estimate and the
//     result fails the global chi-square test, also from the method's own
//     start, keeping the lower f.
//     With SolverOptions::loss_function set, the last solve uses it (an
//     accepted edge it rejects, rho' < 1/4, is reported rejected).
// SolverSummary::edge_decisions says, per edge, what was decided and why;
// rejected_edges lists the rejected ones; final_cost is the shared objective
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
