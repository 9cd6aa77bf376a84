// Chordal initialization of a pose graph (Sec. VIII of the paper, after
// Carlone et al., "Initialization techniques for 3D SLAM", ICRA 2015).
//
// Two linear least-squares problems, each solved by one sparse Cholesky
// factorization (CHOLMOD; one symbolic analysis for both):
//
// 1. Rotations, by the chordal relaxation. With the orthogonality of R_i
//    dropped, minimize over the entries of every rotation
//        sum_k w_k ||R_j - R_i R~_k||_F^2,     R_anchor fixed,
//    where constraint k goes from i = id_begin to j = id_end and R~_k is the
//    rotation of its measurement. In 3D the unknowns are the 9 entries of
//    R_i; in 2D the 2 entries (cos, sin) of its first column (2D rotations
//    commute, so the 4-entry problem is the 2-entry one counted twice). Each
//    solution is projected back onto SO(3) by an SVD (U diag(1, 1, det(UV^T))
//    V^T), or onto SO(2) by normalizing (cos, sin).
//    Weight: w_k = trace(Omega_rr) / 3 in 3D (the mean eigenvalue of the
//    rotation block of the information matrix), w_k = Omega_thth in 2D.
//
// 2. Translations, with the rotations of step 1 fixed. The residual of
//    constraint k, r_k = [rho_k; phi_k] = Log(Z_k^-1 T_i^-1 T_j), has a
//    constant rotation part phi_k and a translation part that is exactly
//    linear in the translations: rho_k = V(phi_k)^-1 R~_k^T (R_i^T (t_j - t_i)
//    - t~_k). So the objective f = sum_k r_k^T Omega_k r_k (objective.h),
//    full information matrix including the translation-rotation coupling,
//    is a convex quadratic in the translations, minimized exactly. The
//    objective after initialization is therefore the lowest f reachable with
//    the chordal rotations (Sec. VIII: "we re-estimate the translational part
//    as well").
//
// The anchor keeps `anchor_pose` exactly. `tree` supplies the vertex set and
// the anchor (tree.root_id); the graph must be connected.

#ifndef CBPGO_CHORDAL_INITIALIZATION_H_
#define CBPGO_CHORDAL_INITIALIZATION_H_

#include <string>

#include "cbpgo/spanning_tree.h"
#include "cbpgo/types.h"

namespace cbpgo {

// Writes a pose for every vertex of `tree` into *poses (other entries are
// left alone). Returns false with *error if a linear system cannot be solved
// (a disconnected graph, or information matrices that make it singular) or
// produces non-finite values; *poses is then unchanged. The factorizations
// run OpenMP teams of at most `num_threads` (0: the hardware's).
bool ChordalInitialization(const VectorOfConstraints& constraints,
                           const SpanningTree& tree, const Pose3d& anchor_pose,
                           MapOfPoses* poses, std::string* error,
                           int num_threads = 1);
bool ChordalInitialization(const VectorOfConstraints2d& constraints,
                           const SpanningTree& tree, const Pose2d& anchor_pose,
                           MapOfPoses2d* poses, std::string* error,
                           int num_threads = 1);

}  // namespace cbpgo

#endif  // CBPGO_CHORDAL_INITIALIZATION_H_
