// Conversions between the Ceres-example types of cbpgo/types.h and the Lie
// groups of se2.h / se3.h, and the measurement Z_k of a constraint or prior.

#ifndef CBPGO_GEOMETRY_CONVERSIONS_H_
#define CBPGO_GEOMETRY_CONVERSIONS_H_

#include "cbpgo/geometry/se2.h"
#include "cbpgo/geometry/se3.h"
#include "cbpgo/types.h"

namespace cbpgo {

// Pose3d{p, q} <-> SE3 (q is normalized).
inline SE3<double> ToSE3(const Pose3d& pose) {
  return SE3<double>(pose.q, pose.p);
}
inline Pose3d ToPose3d(const SE3<double>& transform) {
  Pose3d pose;
  pose.p = transform.translation();
  pose.q = transform.rotation();
  return pose;
}

// Pose2d{x, y, yaw} <-> SE2 (yaw is wrapped to (-pi, pi]).
inline SE2<double> ToSE2(const Pose2d& pose) {
  return SE2<double>(pose.yaw_radians, Eigen::Vector2d(pose.x, pose.y));
}
inline Pose2d ToPose2d(const SE2<double>& transform) {
  Pose2d pose;
  pose.x = transform.translation().x();
  pose.y = transform.translation().y();
  pose.yaw_radians = transform.theta();
  return pose;
}

// The measured relative pose Z_k = T_begin^-1 T_end of a constraint.
inline SE3<double> MeasurementSE3(const Constraint3d& constraint) {
  return ToSE3(constraint.t_be);
}
inline SE2<double> MeasurementSE2(const Constraint2d& constraint) {
  return SE2<double>(constraint.yaw_radians,
                     Eigen::Vector2d(constraint.x, constraint.y));
}

// The measured pose Z of a prior (world <- id).
inline SE3<double> MeasurementSE3(const PosePrior3d& prior) {
  return ToSE3(prior.t_w);
}
inline SE2<double> MeasurementSE2(const PosePrior2d& prior) {
  return SE2<double>(prior.yaw_radians, Eigen::Vector2d(prior.x, prior.y));
}

}  // namespace cbpgo

#endif  // CBPGO_GEOMETRY_CONVERSIONS_H_
