// Small graphs for the robust tests: random measurements and information
// matrices on a tree with branches, and false loop closures appended to a
// simulated graph as in the robust benchmark (endpoints uniform, relative
// pose ~ N(0, 0.3 m), N(0, 10 deg), information of the first loop closure).

#ifndef CBPGO_TEST_ROBUST_ROBUST_TEST_GRAPHS_H_
#define CBPGO_TEST_ROBUST_ROBUST_TEST_GRAPHS_H_

#include <cmath>
#include <cstdlib>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "Eigen/Geometry"
#include "cbpgo/types.h"

namespace cbpgo {
namespace testing {

template <int N>
Eigen::Matrix<double, N, N> RandomInformation(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Eigen::Matrix<double, N, N> a;
  for (int i = 0; i < N; ++i) {
    for (int j = 0; j < N; ++j) a(i, j) = u(*rng);
  }
  return a * a.transpose() + 0.5 * Eigen::Matrix<double, N, N>::Identity();
}

inline void RandomMeasurement(std::mt19937* rng, double t, double r,
                              Constraint2d* c) {
  std::normal_distribution<double> n;
  c->x = t * n(*rng);
  c->y = t * n(*rng);
  c->yaw_radians = r * n(*rng);
}

inline void RandomMeasurement(std::mt19937* rng, double t, double r,
                              Constraint3d* c) {
  std::normal_distribution<double> n;
  c->t_be.p = t * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  const Eigen::Vector3d axis_angle = r * Eigen::Vector3d(n(*rng), n(*rng), n(*rng));
  c->t_be.q = Eigen::Quaterniond(
      Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()));
}

// Edges (i, j) with random measurements (1 m, 0.3 rad) and information.
template <typename Constraints>
Constraints RandomGraph(const std::vector<std::pair<int, int>>& edges,
                        unsigned seed) {
  using Constraint = typename Constraints::value_type;
  constexpr int kDim = decltype(Constraint::information)::RowsAtCompileTime;
  std::mt19937 rng(seed);
  Constraints constraints;
  for (const auto& [i, j] : edges) {
    Constraint c;
    c.id_begin = i;
    c.id_end = j;
    RandomMeasurement(&rng, 1.0, 0.3, &c);
    c.information = RandomInformation<kDim>(&rng);
    constraints.push_back(c);
  }
  return constraints;
}

// sum_k J_k Omega_k^-1 J_k^T over the edges k with involved(k), J_k the
// central-difference Jacobian of error(k, h) (a tangent, with edge k's
// measurement perturbed on the right by h; error(-1, 0) unperturbed): the
// first-order covariance of `error` that the brute-force checks compare to.
template <typename Traits, typename Involved, typename Error>
typename Traits::Jacobian NumericCovariance(
    const typename Traits::Constraints& graph, Involved involved,
    Error error) {
  using Tangent = typename Traits::Tangent;
  using Matrix = typename Traits::Jacobian;
  constexpr int kDim = Traits::kTangentSize;
  Matrix covariance = Matrix::Zero();
  for (int k = 0; k < static_cast<int>(graph.size()); ++k) {
    if (!involved(k)) continue;
    Matrix jacobian;
    for (int d = 0; d < kDim; ++d) {
      Tangent h = Tangent::Zero();
      h(d) = 1e-6;
      jacobian.col(d) = (error(k, h) - error(k, -h)) / 2e-6;
    }
    covariance +=
        jacobian * graph[k].information.inverse() * jacobian.transpose();
  }
  return covariance;
}

// Appends `count` false loop closures between uniform vertices v1 < v2 of
// 0 .. num_vertices - 1 (never v2 = v1 + 1); returns their indices.
template <typename Constraints>
std::set<int> AppendFalseLoopClosures(int count, int num_vertices,
                                      unsigned seed, Constraints* constraints) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vertex(0, num_vertices - 1);
  auto information = constraints->front().information;
  for (const auto& c : *constraints) {
    if (std::abs(c.id_end - c.id_begin) != 1) {
      information = c.information;
      break;
    }
  }
  std::set<int> added;
  while (static_cast<int>(added.size()) < count) {
    int v1 = vertex(rng), v2 = vertex(rng);
    if (v1 > v2) std::swap(v1, v2);
    if (v2 <= v1 + 1) continue;
    typename Constraints::value_type c;
    c.id_begin = v1;
    c.id_end = v2;
    RandomMeasurement(&rng, 0.3, 10.0 * M_PI / 180.0, &c);
    c.information = information;
    added.insert(static_cast<int>(constraints->size()));
    constraints->push_back(c);
  }
  return added;
}

}  // namespace testing
}  // namespace cbpgo

#endif  // CBPGO_TEST_ROBUST_ROBUST_TEST_GRAPHS_H_
