// Each loop closure against the odometry: the cycle it closes with the path
// between its ends in a spanning tree that prefers the odometry chain
// (spanning_tree.h), tested with the exactly propagated first-order
// covariance of that path. This is the fundamental cycle of the edge with
// respect to the tree (Sec. V of the paper) and needs no cycle basis.
//
// Propagation. Compose the tree poses T_v from the root. Perturbing tree
// edge e (Z_e = Z̄_e Exp(n_e)) moves every pose below it by the world-frame
// (left) perturbation Ad(T_end(e)) n_e, whichever way the edge points
// (T_end: the pose of its id_end). So with
//     M_v = sum over the tree edges e from the root to v of
//           Ad(T_end(e)) Omega_e^-1 Ad(T_end(e))^T
// the world-frame perturbations delta_a, delta_b of two poses differ by a
// Gaussian of covariance V = M_a + M_b - 2 M_lca(a, b), and the prediction
// P = T_a^-1 T_b of a loop closure a -> b has the right-perturbation
// covariance Ad(T_b^-1) V Ad(T_b^-1)^T. The chi-square follows from
// innovation.h. O(|V| log |V|) for the tree, O(log |V|) per loop closure.
//
// A wrong loop closure contradicts the odometry unless the drift between
// its ends is as large as its error; over long paths of a drifting
// trajectory it passes, so this test rejects but never accepts for sure.

#ifndef CBPGO_ROBUST_ODOMETRY_CYCLES_H_
#define CBPGO_ROBUST_ODOMETRY_CYCLES_H_

#include <string>
#include <vector>

#include "cbpgo/spanning_tree.h"
#include "cbpgo/types.h"

namespace cbpgo {

// chi2 of every constraint's odometry cycle (innovation.h; 0 for the tree's
// own edges; a self-loop is tested against its covariance alone) and, if
// `spreads` is not null, the PredictionSpread of each (0 for tree edges).
// `tree` spans the connected graph of `constraints`. False, with *error, if
// an information matrix is not positive definite.
bool OdometryCycleChiSquares(const VectorOfConstraints& constraints,
                             const SpanningTree& tree,
                             std::vector<double>* chi_squares,
                             std::string* error,
                             std::vector<double>* spreads = nullptr);
bool OdometryCycleChiSquares(const VectorOfConstraints2d& constraints,
                             const SpanningTree& tree,
                             std::vector<double>* chi_squares,
                             std::string* error,
                             std::vector<double>* spreads = nullptr);

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_ODOMETRY_CYCLES_H_
