// cbpgo: sparse pose graph optimization in the cycle space.
//
// The pose and constraint types of the Ceres pose-graph examples
// (ceres-solver/examples/slam/pose_graph_{2,3}d/types.h), with the same field
// names, so code written against those examples compiles after replacing the
// namespace.
//
// Conventions, stated once for the whole library:
//  - A constraint (edge) k from pose i = id_begin to pose j = id_end measures
//    the relative pose Z_k = T_i^-1 T_j, expressed in the frame of pose i.
//  - Tangent vectors are ordered translation first, rotation second:
//    [rho_x, rho_y, rho_z, phi_x, phi_y, phi_z] in 3D and [rho_x, rho_y, theta]
//    in 2D. This is the ordering of g2o's information matrices.
//  - Perturbations act on the right: T [+] xi = T * Exp(xi).
//  - The objective is f = sum_k r_k^T Omega_k r_k with
//    r_k = Log(Z_k^-1 T_i^-1 T_j), the exact SE(2)/SE(3) logarithm, and no
//    factor 1/2 (Eq. (2) of the paper). See objective.h.
//  - Quaternions are Eigen::Quaterniond, stored (x, y, z, w) in memory.
//  - A unary prior on pose i with measurement Z has the residual
//    r = Log(Z^-1 T_i) (g2o's EDGE_SE2_PRIOR / EDGE_SE3_PRIOR with a zero
//    offset) and adds r^T Omega r to f.

#ifndef CBPGO_TYPES_H_
#define CBPGO_TYPES_H_

#include <map>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "Eigen/StdVector"

namespace cbpgo {

// ---------------------------------------------------------------------------
// 2D (SE(2)).

struct Pose2d {
  double x = 0.0;
  double y = 0.0;
  double yaw_radians = 0.0;
};

// The relative pose of id_end in the frame of id_begin, and its information
// matrix (inverse covariance) in the order (x, y, yaw).
struct Constraint2d {
  int id_begin = 0;
  int id_end = 0;

  double x = 0.0;
  double y = 0.0;
  double yaw_radians = 0.0;

  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

// A measurement of the pose of `id` in the world frame, and its information
// matrix in the order (x, y, yaw).
struct PosePrior2d {
  int id = 0;

  double x = 0.0;
  double y = 0.0;
  double yaw_radians = 0.0;

  Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
};

using MapOfPoses2d = std::map<int, Pose2d>;
using VectorOfConstraints2d = std::vector<Constraint2d>;
using VectorOfPosePriors2d = std::vector<PosePrior2d>;

// ---------------------------------------------------------------------------
// 3D (SE(3)).

struct Pose3d {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

// The relative pose of id_end in the frame of id_begin, and its information
// matrix in the order (x, y, z, rotation x, y, z): translation first.
struct Constraint3d {
  int id_begin = 0;
  int id_end = 0;

  Pose3d t_be;

  Eigen::Matrix<double, 6, 6> information =
      Eigen::Matrix<double, 6, 6>::Identity();

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

// A measurement of the pose of `id` in the world frame, and its information
// matrix in the order (x, y, z, rotation x, y, z).
struct PosePrior3d {
  int id = 0;

  Pose3d t_w;  // world <- id

  Eigen::Matrix<double, 6, 6> information =
      Eigen::Matrix<double, 6, 6>::Identity();

  EIGEN_MAKE_ALIGNED_OPERATOR_NEW
};

using MapOfPoses =
    std::map<int, Pose3d, std::less<int>,
             Eigen::aligned_allocator<std::pair<const int, Pose3d>>>;
using VectorOfConstraints =
    std::vector<Constraint3d, Eigen::aligned_allocator<Constraint3d>>;
using VectorOfPosePriors =
    std::vector<PosePrior3d, Eigen::aligned_allocator<PosePrior3d>>;

// ---------------------------------------------------------------------------
// Marginal covariances of poses (ceres_adapter/marginal_covariance.h), in the
// right-perturbation tangent of each pose (translation first), by vertex id.

using MapOfCovariances2d =
    std::map<int, Eigen::Matrix3d, std::less<int>,
             Eigen::aligned_allocator<std::pair<const int, Eigen::Matrix3d>>>;
using MapOfCovariances = std::map<
    int, Eigen::Matrix<double, 6, 6>, std::less<int>,
    Eigen::aligned_allocator<
        std::pair<const int, Eigen::Matrix<double, 6, 6>>>>;

}  // namespace cbpgo

#endif  // CBPGO_TYPES_H_
