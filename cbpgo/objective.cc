#include "cbpgo/objective.h"

#include "cbpgo/geometry/conversions.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

template <typename Map>
const typename Map::mapped_type& PoseOrDie(const Map& poses, int id) {
  const auto it = poses.find(id);
  CHECK(it != poses.end()) << "Objective: no pose for vertex " << id;
  return it->second;
}

// sum_k r_k^T Omega_k r_k with r_k = residual_of(k): Eq. (2) / Eq. (4).
template <typename Constraints, typename ResidualOf>
double SumOfSquaredMahalanobis(const Constraints& constraints,
                               const ResidualOf& residual_of) {
  double f = 0.0;
  for (size_t k = 0; k < constraints.size(); ++k) {
    const auto r = residual_of(k);
    f += r.dot(constraints[k].information * r);
  }
  return f;
}

}  // namespace

Eigen::Matrix<double, 6, 1> RelativePoseResidual(
    const SE3<double>& relative_pose, const Constraint3d& constraint) {
  return (MeasurementSE3(constraint).Inverse() * relative_pose).Log();
}

Eigen::Vector3d RelativePoseResidual(const SE2<double>& relative_pose,
                                     const Constraint2d& constraint) {
  return (MeasurementSE2(constraint).Inverse() * relative_pose).Log();
}

Eigen::Matrix<double, 6, 1> EdgeResidual(const Pose3d& pose_begin,
                                         const Pose3d& pose_end,
                                         const Constraint3d& constraint) {
  return RelativePoseResidual(ToSE3(pose_begin).Inverse() * ToSE3(pose_end),
                              constraint);
}

Eigen::Vector3d EdgeResidual(const Pose2d& pose_begin, const Pose2d& pose_end,
                             const Constraint2d& constraint) {
  return RelativePoseResidual(ToSE2(pose_begin).Inverse() * ToSE2(pose_end),
                              constraint);
}

double Objective(const MapOfPoses& poses,
                 const VectorOfConstraints& constraints) {
  return SumOfSquaredMahalanobis(constraints, [&](size_t k) {
    const Constraint3d& c = constraints[k];
    return EdgeResidual(PoseOrDie(poses, c.id_begin),
                        PoseOrDie(poses, c.id_end), c);
  });
}

double Objective(const MapOfPoses2d& poses,
                 const VectorOfConstraints2d& constraints) {
  return SumOfSquaredMahalanobis(constraints, [&](size_t k) {
    const Constraint2d& c = constraints[k];
    return EdgeResidual(PoseOrDie(poses, c.id_begin),
                        PoseOrDie(poses, c.id_end), c);
  });
}

Eigen::Matrix<double, 6, 1> PriorResidual(const Pose3d& pose,
                                          const PosePrior3d& prior) {
  return (MeasurementSE3(prior).Inverse() * ToSE3(pose)).Log();
}

Eigen::Vector3d PriorResidual(const Pose2d& pose, const PosePrior2d& prior) {
  return (MeasurementSE2(prior).Inverse() * ToSE2(pose)).Log();
}

double Objective(const MapOfPoses& poses,
                 const VectorOfConstraints& constraints,
                 const VectorOfPosePriors& priors) {
  return Objective(poses, constraints) +
         SumOfSquaredMahalanobis(priors, [&](size_t p) {
           return PriorResidual(PoseOrDie(poses, priors[p].id), priors[p]);
         });
}

double Objective(const MapOfPoses2d& poses,
                 const VectorOfConstraints2d& constraints,
                 const VectorOfPosePriors2d& priors) {
  return Objective(poses, constraints) +
         SumOfSquaredMahalanobis(priors, [&](size_t p) {
           return PriorResidual(PoseOrDie(poses, priors[p].id), priors[p]);
         });
}

double RelativePoseObjective(const VectorOfConstraints& constraints,
                             const std::vector<SE3<double>>& relative_poses) {
  CHECK_EQ(constraints.size(), relative_poses.size());
  return SumOfSquaredMahalanobis(constraints, [&](size_t k) {
    return RelativePoseResidual(relative_poses[k], constraints[k]);
  });
}

double RelativePoseObjective(const VectorOfConstraints2d& constraints,
                             const std::vector<SE2<double>>& relative_poses) {
  CHECK_EQ(constraints.size(), relative_poses.size());
  return SumOfSquaredMahalanobis(constraints, [&](size_t k) {
    return RelativePoseResidual(relative_poses[k], constraints[k]);
  });
}

}  // namespace cbpgo
