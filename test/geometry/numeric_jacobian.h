// Central finite differences for the geometry tests.

#ifndef CBPGO_TEST_GEOMETRY_NUMERIC_JACOBIAN_H_
#define CBPGO_TEST_GEOMETRY_NUMERIC_JACOBIAN_H_

#include "Eigen/Core"

namespace cbpgo {
namespace testing {

// d f / d x at x by central differences with step h: O(h^2) truncation,
// O(eps / h) rounding, i.e. ~1e-10 for h = 1e-5 and smooth f.
template <int kOut, int kIn, typename Function>
Eigen::Matrix<double, kOut, kIn> NumericJacobian(
    const Function& f, const Eigen::Matrix<double, kIn, 1>& x,
    double h = 1e-5) {
  Eigen::Matrix<double, kOut, kIn> jacobian;
  for (int i = 0; i < kIn; ++i) {
    Eigen::Matrix<double, kIn, 1> plus = x;
    Eigen::Matrix<double, kIn, 1> minus = x;
    plus(i) += h;
    minus(i) -= h;
    jacobian.col(i) = (f(plus) - f(minus)) / (2.0 * h);
  }
  return jacobian;
}

}  // namespace testing
}  // namespace cbpgo

#endif  // CBPGO_TEST_GEOMETRY_NUMERIC_JACOBIAN_H_
