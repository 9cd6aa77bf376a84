#include "cbpgo/ceres_adapter/se3_manifold.h"

#include "cbpgo/geometry/so3.h"

namespace cbpgo {

using RowMajor76 = Eigen::Matrix<double, 7, 6, Eigen::RowMajor>;
using RowMajor67 = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;

bool SE3Manifold::PlusJacobian(const double* x, double* jacobian) const {
  // d/d delta of x * Exp(delta) at 0: q (x) [phi/2, 1] and t + R rho.
  const Eigen::Vector3d v(x[0], x[1], x[2]);
  const double w = x[3];
  const Eigen::Quaterniond q(w, v.x(), v.y(), v.z());
  Eigen::Map<RowMajor76> j(jacobian);
  j.setZero();
  j.block<3, 3>(0, 3) = 0.5 * (w * Eigen::Matrix3d::Identity() + Hat(v));
  j.block<1, 3>(3, 3) = -0.5 * v.transpose();
  j.block<3, 3>(4, 0) = q.normalized().toRotationMatrix();
  return true;
}

bool SE3Manifold::MinusJacobian(const double* x, double* jacobian) const {
  // d/dy of Log(x^-1 y) at y = x: phi ~= 2 vec(q_x^-1 (x) q_y) and
  // rho ~= R^T (t_y - t_x).
  const Eigen::Vector3d v(x[0], x[1], x[2]);
  const double w = x[3];
  const Eigen::Quaterniond q(w, v.x(), v.y(), v.z());
  Eigen::Map<RowMajor67> j(jacobian);
  j.setZero();
  j.block<3, 3>(3, 0) = 2.0 * (w * Eigen::Matrix3d::Identity() - Hat(v));
  j.block<3, 1>(3, 3) = -2.0 * v;
  j.block<3, 3>(0, 4) = q.normalized().toRotationMatrix().transpose();
  return true;
}

namespace {

void Write(const Eigen::Quaterniond& q, const Eigen::Vector3d& t, double* x) {
  for (int i = 0; i < 4; ++i) x[i] = q.coeffs()[i];  // x, y, z, w
  for (int i = 0; i < 3; ++i) x[4 + i] = t[i];
}

}  // namespace

void SE3Manifold::FromGroup(const SE3<double>& g, double* x) {
  Write(g.rotation(), g.translation(), x);
}

void SE3Manifold::Pack(const Pose3d& pose, double* x) {
  Write(pose.q, pose.p, x);
}

Pose3d SE3Manifold::Unpack(const double* x) {
  Pose3d pose;
  pose.q = Eigen::Quaterniond(x[3], x[0], x[1], x[2]);
  pose.p = Eigen::Map<const Eigen::Vector3d>(x + 4);
  return pose;
}

}  // namespace cbpgo
