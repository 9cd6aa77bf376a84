// Wrong loop closures for the outlier tests (cycle-consistency report, robust
// losses): loop closures (|id_end - id_begin| != 1) replaced by random
// relative poses far from the truth, keeping their information matrices.

#ifndef CBPGO_TEST_OUTLIERS_H_
#define CBPGO_TEST_OUTLIERS_H_

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "Eigen/Geometry"
#include "cbpgo/simulation.h"
#include "cbpgo/types.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace testing {

// A random relative pose far from the identity, to replace a measurement:
// translation uniform in [-10, 10] m per axis, rotation uniform.
inline void RandomizeMeasurement(std::mt19937* rng, Constraint2d* c) {
  std::uniform_real_distribution<double> position(-10.0, 10.0);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  c->x = position(*rng);
  c->y = position(*rng);
  c->yaw_radians = angle(*rng);
}

inline void RandomizeMeasurement(std::mt19937* rng, Constraint3d* c) {
  std::uniform_real_distribution<double> position(-10.0, 10.0);
  std::normal_distribution<double> normal;  // uniform on the 3-sphere
  c->t_be.p = Eigen::Vector3d(position(*rng), position(*rng), position(*rng));
  c->t_be.q =
      Eigen::Quaterniond(normal(*rng), normal(*rng), normal(*rng), normal(*rng))
          .normalized();
}

// Replaces `fraction` (at least one) of the loop closures (|i - j| != 1) by
// random relative poses; returns their indices.
template <typename Constraints>
std::set<int> CorruptLoopClosures(double fraction, unsigned seed,
                                  Constraints* constraints) {
  std::mt19937 rng(seed);
  std::vector<int> loop_closures;
  for (size_t k = 0; k < constraints->size(); ++k) {
    const auto& c = (*constraints)[k];
    if (std::abs(c.id_end - c.id_begin) != 1) loop_closures.push_back(k);
  }
  std::shuffle(loop_closures.begin(), loop_closures.end(), rng);
  const int count =
      std::max(1, static_cast<int>(fraction * loop_closures.size()));
  std::set<int> corrupted;
  for (int n = 0; n < count; ++n) {
    RandomizeMeasurement(&rng, &(*constraints)[loop_closures[n]]);
    corrupted.insert(loop_closures[n]);
  }
  return corrupted;
}

// The simulated graph of the outlier tests (2000 poses on a grid walk, cycle
// ratio 0.1, noise 0.05 m / 0.01 rad as its information says) with 5% of its
// loop closures made wrong; returns their indices.
template <typename Simulated>
std::set<int> SimulateWithWrongLoopClosures(int dimension, unsigned seed,
                                            Simulated* graph) {
  SimulationOptions simulation;
  simulation.dimension = dimension;
  simulation.num_poses = 2000;
  simulation.cycle_ratio = 0.1;
  simulation.translation_noise = 0.05;
  simulation.rotation_noise = 0.01;
  simulation.seed = seed;
  std::string error;
  EXPECT_TRUE(Simulate(simulation, graph, &error)) << error;
  return CorruptLoopClosures(0.05, seed, &graph->constraints);
}

}  // namespace testing
}  // namespace cbpgo

#endif  // CBPGO_TEST_OUTLIERS_H_
