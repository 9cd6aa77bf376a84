#include "cbpgo/rotation_noise_estimate.h"

#include <cmath>

#include "cbpgo/simulation.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

template <typename Graph>
Graph SimulateGraph(int dimension, double rotation_noise, double cycle_ratio,
                    uint64_t seed) {
  SimulationOptions options;
  options.dimension = dimension;
  options.num_poses = 2000;
  options.cycle_ratio = cycle_ratio;
  options.rotation_noise = rotation_noise;
  options.seed = seed;
  Graph graph;
  std::string error;
  EXPECT_TRUE(Simulate(options, &graph, &error)) << error;
  return graph;
}

TEST(EstimateRotationNoise, ExactMeasurementsGiveZero) {
  const auto graph = SimulateGraph<SimulatedGraph2d>(2, 0.0, 0.1, 1);
  const RotationNoiseEstimate estimate =
      EstimateRotationNoise(graph.constraints);
  EXPECT_GT(estimate.num_cycles, 0);
  EXPECT_LT(estimate.sigma, 1e-9);
}

TEST(EstimateRotationNoise, NoLoopClosureGivesNoCycle) {
  VectorOfConstraints2d chain(3);
  for (int k = 0; k < 3; ++k) {
    chain[k].id_begin = k;
    chain[k].id_end = k + 1;
    chain[k].yaw_radians = 0.3;
  }
  const RotationNoiseEstimate estimate = EstimateRotationNoise(chain);
  EXPECT_EQ(estimate.num_cycles, 0);
  EXPECT_EQ(estimate.sigma, 0.0);
}

// On a dense graph (many loop closures, so the samples overlap less) the
// estimate follows the simulated sigma, in 2D and 3D, within the spread of
// a median of <= 256 samples, while sqrt(L) sigma stays under ~1 rad (the
// 3D graph's median odometry cycle has ~460 edges: at 0.1 rad its errors
// wrap at pi and the estimate falls to ~0.06, the header's lower bound).
TEST(EstimateRotationNoise, FollowsTheSimulatedSigmaOnDenseGraphs) {
  for (const double sigma : {0.01, 0.05}) {
    const auto graph2d = SimulateGraph<SimulatedGraph2d>(2, sigma, 0.3, 7);
    const auto graph3d = SimulateGraph<SimulatedGraph3d>(3, sigma, 0.3, 7);
    const RotationNoiseEstimate e2 = EstimateRotationNoise(graph2d.constraints);
    const RotationNoiseEstimate e3 = EstimateRotationNoise(graph3d.constraints);
    EXPECT_EQ(e2.num_cycles, kRotationNoiseMaxCycles);
    EXPECT_NEAR(e2.sigma, sigma, 0.3 * sigma)
        << "2D, median cycle length " << e2.median_cycle_length;
    EXPECT_NEAR(e3.sigma, sigma, 0.3 * sigma)
        << "3D, median cycle length " << e3.median_cycle_length;
  }
}

// On a sparse graph the odometry cycles are long and overlap, so they are
// few independent samples: the estimate is rough but still scales with
// sigma (the same draws scaled, seed fixed) and keeps its order of
// magnitude.
TEST(EstimateRotationNoise, ScalesWithSigmaOnSparseGraphs) {
  const double low = EstimateRotationNoise(
                         SimulateGraph<SimulatedGraph2d>(2, 0.01, 0.05, 7)
                             .constraints)
                         .sigma;
  const double high = EstimateRotationNoise(
                          SimulateGraph<SimulatedGraph2d>(2, 0.02, 0.05, 7)
                              .constraints)
                          .sigma;
  EXPECT_NEAR(high / low, 2.0, 1e-6);
  EXPECT_GT(low, 0.01 / 3);
  EXPECT_LT(low, 0.01 * 3);
}

}  // namespace
}  // namespace cbpgo
