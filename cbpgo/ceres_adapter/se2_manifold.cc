#include "cbpgo/ceres_adapter/se2_manifold.h"

namespace cbpgo {

using RowMajor33 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

bool SE2Manifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMajor33> j(jacobian);
  j.setIdentity();
  j.block<2, 2>(0, 0) = SE2<double>::RotationMatrix(x[2]);
  return true;
}

bool SE2Manifold::MinusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<RowMajor33> j(jacobian);
  j.setIdentity();
  j.block<2, 2>(0, 0) = SE2<double>::RotationMatrix(x[2]).transpose();
  return true;
}

void SE2Manifold::FromGroup(const SE2<double>& g, double* x) {
  x[0] = g.translation().x();
  x[1] = g.translation().y();
  x[2] = g.theta();
}

void SE2Manifold::Pack(const Pose2d& pose, double* x) {
  x[0] = pose.x;
  x[1] = pose.y;
  x[2] = pose.yaw_radians;
}

Pose2d SE2Manifold::Unpack(const double* x) { return Pose2d{x[0], x[1], x[2]}; }

}  // namespace cbpgo
