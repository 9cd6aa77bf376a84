// Small random pose graphs with a known ground truth, for the tests of the
// chordal initialization, the cycle linearization and the cycle-based solver:
// an odometry chain 0 -> 1 -> ... -> n-1 plus random loop closures (some
// reversed, one parallel pair), measurements Z = T_i^-1 T_j Exp(noise) and
// random symmetric positive definite information matrices with off-diagonal
// terms.

#ifndef CBPGO_TEST_RANDOM_POSE_GRAPH_H_
#define CBPGO_TEST_RANDOM_POSE_GRAPH_H_

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <utility>
#include <vector>

#include "Eigen/Core"
#include "cbpgo/geometry/conversions.h"
#include "cbpgo/types.h"

namespace cbpgo {
namespace testing {

struct RandomGraphOptions {
  int num_poses = 30;
  int num_loop_closures = 12;
  double translation_noise = 0.0;  // standard deviation per coordinate
  double rotation_noise = 0.0;     // radians, per coordinate
  double step = 1.0;               // odometry translation scale
  double turn = 0.3;               // odometry rotation scale (radians)
  unsigned seed = 1;
};

template <int kSize>
inline Eigen::Matrix<double, kSize, kSize> RandomInformation(
    std::mt19937* rng) {
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, kSize, kSize> a;
  for (int r = 0; r < kSize; ++r)
    for (int c = 0; c < kSize; ++c) a(r, c) = 0.3 * normal(*rng);
  return a * a.transpose() +
         Eigen::Matrix<double, kSize, kSize>::Identity();
}

template <int kSize>
inline Eigen::Matrix<double, kSize, 1> RandomVector(std::mt19937* rng,
                                                    double translation,
                                                    double rotation) {
  std::normal_distribution<double> normal;
  Eigen::Matrix<double, kSize, 1> v;
  const int rotation_begin = kSize == 6 ? 3 : 2;
  for (int r = 0; r < kSize; ++r) {
    v(r) = (r < rotation_begin ? translation : rotation) * normal(*rng);
  }
  return v;
}

// The (id_begin, id_end) pairs: the chain, then loop closures between random
// non-consecutive poses, every third one reversed, and one parallel edge.
inline std::vector<std::pair<int, int>> RandomTopology(
    const RandomGraphOptions& options, std::mt19937* rng) {
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i + 1 < options.num_poses; ++i) edges.emplace_back(i, i + 1);
  std::uniform_int_distribution<int> vertex(0, options.num_poses - 1);
  int added = 0;
  while (added < options.num_loop_closures) {
    int i = vertex(*rng);
    int j = vertex(*rng);
    if (std::abs(i - j) < 2) continue;
    if (added % 3 == 2) std::swap(i, j);
    edges.emplace_back(i, j);
    ++added;
  }
  if (options.num_poses > 1) edges.emplace_back(0, 1);  // parallel edge
  return edges;
}

inline void RandomPoseGraph(const RandomGraphOptions& options,
                            MapOfPoses* truth,
                            VectorOfConstraints* constraints) {
  std::mt19937 rng(options.seed);
  SE3<double> pose;
  truth->clear();
  for (int i = 0; i < options.num_poses; ++i) {
    (*truth)[i] = ToPose3d(pose);
    pose = pose * SE3<double>::Exp(
                      RandomVector<6>(&rng, options.step, options.turn));
  }
  constraints->clear();
  for (const auto& [i, j] : RandomTopology(options, &rng)) {
    Constraint3d c;
    c.id_begin = i;
    c.id_end = j;
    const SE3<double> z = ToSE3(truth->at(i)).Inverse() * ToSE3(truth->at(j)) *
                          SE3<double>::Exp(RandomVector<6>(
                              &rng, options.translation_noise,
                              options.rotation_noise));
    c.t_be = ToPose3d(z);
    c.information = RandomInformation<6>(&rng);
    constraints->push_back(c);
  }
}

inline void RandomPoseGraph(const RandomGraphOptions& options,
                            MapOfPoses2d* truth,
                            VectorOfConstraints2d* constraints) {
  std::mt19937 rng(options.seed);
  SE2<double> pose;
  truth->clear();
  for (int i = 0; i < options.num_poses; ++i) {
    (*truth)[i] = ToPose2d(pose);
    pose = pose * SE2<double>::Exp(
                      RandomVector<3>(&rng, options.step, options.turn));
  }
  constraints->clear();
  for (const auto& [i, j] : RandomTopology(options, &rng)) {
    Constraint2d c;
    c.id_begin = i;
    c.id_end = j;
    const SE2<double> z = ToSE2(truth->at(i)).Inverse() * ToSE2(truth->at(j)) *
                          SE2<double>::Exp(RandomVector<3>(
                              &rng, options.translation_noise,
                              options.rotation_noise));
    const Pose2d zp = ToPose2d(z);
    c.x = zp.x;
    c.y = zp.y;
    c.yaw_radians = zp.yaw_radians;
    c.information = RandomInformation<3>(&rng);
    constraints->push_back(c);
  }
}

// Largest rotation angle of T_a^-1 T_b over the vertices of `truth`.
inline double MaxRotationError(const MapOfPoses& a, const MapOfPoses& b) {
  double max_error = 0.0;
  for (const auto& [id, pose] : a) {
    max_error = std::max(
        max_error,
        (ToSE3(pose).Inverse() * ToSE3(b.at(id))).Log().tail<3>().norm());
  }
  return max_error;
}
inline double MaxRotationError(const MapOfPoses2d& a, const MapOfPoses2d& b) {
  double max_error = 0.0;
  for (const auto& [id, pose] : a) {
    max_error = std::max(
        max_error, std::abs((ToSE2(pose).Inverse() * ToSE2(b.at(id))).theta()));
  }
  return max_error;
}
// Largest translation distance between corresponding poses.
inline double MaxTranslationError(const MapOfPoses& a, const MapOfPoses& b) {
  double max_error = 0.0;
  for (const auto& [id, pose] : a) {
    max_error = std::max(max_error, (pose.p - b.at(id).p).norm());
  }
  return max_error;
}
inline double MaxTranslationError(const MapOfPoses2d& a,
                                  const MapOfPoses2d& b) {
  double max_error = 0.0;
  for (const auto& [id, pose] : a) {
    max_error = std::max(max_error, std::hypot(pose.x - b.at(id).x,
                                               pose.y - b.at(id).y));
  }
  return max_error;
}

}  // namespace testing
}  // namespace cbpgo

#endif  // CBPGO_TEST_RANDOM_POSE_GRAPH_H_
