#include "cbpgo/ceres_adapter/pose_graph_cost_functions.h"

namespace cbpgo {

bool TangentJacobian(const ceres::CostFunction& cost_function,
                     const ceres::Manifold& manifold, const double* x,
                     double* residuals, Eigen::MatrixXd* jacobian) {
  CHECK(jacobian != nullptr);
  CHECK_EQ(cost_function.parameter_block_sizes().size(), 1u);
  CHECK_EQ(cost_function.parameter_block_sizes()[0], manifold.AmbientSize());
  using RowMajor =
      Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const int num_residuals = cost_function.num_residuals();
  // Ceres' Jacobians are row-major.
  RowMajor ambient(num_residuals, manifold.AmbientSize());
  double* jacobians[1] = {ambient.data()};
  const double* parameters[1] = {x};
  if (!cost_function.Evaluate(parameters, residuals, jacobians)) return false;
  RowMajor plus(manifold.AmbientSize(), manifold.TangentSize());
  if (!manifold.PlusJacobian(x, plus.data())) return false;
  *jacobian = ambient * plus;
  return true;
}

}  // namespace cbpgo
