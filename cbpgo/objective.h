// The objective of pose graph optimization, Eq. (2) of the paper — the one
// number every method (VB, CB-MCB, CB-FCB) reports, computed the same way:
//
//   f = sum_k r_k^T Omega_k r_k,   r_k = Log(Z_k^-1 T_i^-1 T_j),
//
// for edge k from vertex i = id_begin to j = id_end with measurement Z_k and
// information matrix Omega_k; Log is the exact SE(3) / SE(2) logarithm of
// cbpgo/geometry (tangent order translation first, rotation second), and
// there is no factor 1/2 (Ceres' cost is f / 2 with the weighting of
// ceres_adapter/pose_graph_cost_functions.h). A unary prior on vertex i with
// measurement Z adds r^T Omega r with r = Log(Z^-1 T_i) (types.h).

#ifndef CBPGO_OBJECTIVE_H_
#define CBPGO_OBJECTIVE_H_

#include <vector>

#include "Eigen/Core"
#include "cbpgo/geometry/se2.h"
#include "cbpgo/geometry/se3.h"
#include "cbpgo/types.h"

namespace cbpgo {

// r = Log(Z^-1 T), the residual of a constraint at the relative pose
// T = T_begin^-1 T_end (the CB edge residual eta_k of Appendix A-A).
Eigen::Matrix<double, 6, 1> RelativePoseResidual(
    const SE3<double>& relative_pose, const Constraint3d& constraint);
Eigen::Vector3d RelativePoseResidual(const SE2<double>& relative_pose,
                                     const Constraint2d& constraint);

// r = Log(Z^-1 T_begin^-1 T_end).
Eigen::Matrix<double, 6, 1> EdgeResidual(const Pose3d& pose_begin,
                                         const Pose3d& pose_end,
                                         const Constraint3d& constraint);
Eigen::Vector3d EdgeResidual(const Pose2d& pose_begin, const Pose2d& pose_end,
                             const Constraint2d& constraint);

// f = sum_k r_k^T Omega_k r_k over all constraints. Every id_begin / id_end
// must be a key of `poses` (CHECK-fails otherwise: a programmer error).
double Objective(const MapOfPoses& poses,
                 const VectorOfConstraints& constraints);
double Objective(const MapOfPoses2d& poses,
                 const VectorOfConstraints2d& constraints);

// r = Log(Z^-1 T), the residual of a prior at the pose T of its vertex.
Eigen::Matrix<double, 6, 1> PriorResidual(const Pose3d& pose,
                                          const PosePrior3d& prior);
Eigen::Vector3d PriorResidual(const Pose2d& pose, const PosePrior2d& prior);

// f with the prior terms: Objective(poses, constraints) plus
// sum_p r_p^T Omega_p r_p over the priors (CHECK: every prior's id in poses).
double Objective(const MapOfPoses& poses,
                 const VectorOfConstraints& constraints,
                 const VectorOfPosePriors& priors);
double Objective(const MapOfPoses2d& poses,
                 const VectorOfConstraints2d& constraints,
                 const VectorOfPosePriors2d& priors);

// The edge-space cost of CB-PGO, Eq. (4): sum_k r_k^T Omega_k r_k with
// r_k = Log(Z_k^-1 T_k), where relative_poses[k] = T_k is the estimate of
// constraint k (CHECK: one per constraint). Equals Objective() when
// T_k = T_i^-1 T_j for all k.
double RelativePoseObjective(const VectorOfConstraints& constraints,
                             const std::vector<SE3<double>>& relative_poses);
double RelativePoseObjective(const VectorOfConstraints2d& constraints,
                             const std::vector<SE2<double>>& relative_poses);

}  // namespace cbpgo

#endif  // CBPGO_OBJECTIVE_H_
