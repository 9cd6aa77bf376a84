// Method::kAuto: which of CB-MCB and VB-chordal to run on a graph, decided
// from its sizes before any heavy work (issue #12).
//
// CB's linear system has the size of the cycle space (nu = |E| - |V| + 1
// blocks, Sec. V), VB's that of the poses (|V| - 1 blocks, Sec. IV); the
// rest of either iteration is O(|E|). Measured on 2 cores (the 9 shared
// datasets and simulated 3000-pose graphs at cycle ratios 1-70%, 2D and 3D,
// 2026-12-17): CB-MCB is the faster wherever nu <= 1.2 |V| (up to 6.5x on
// sparse graphs, 1.1-1.3x at nu ~ |V|: sphere2500, city10000), the two are
// within 20% up to nu ~ 1.5 |V|, and VB-chordal is the faster beyond
// (smallGrid3D, nu = 1.38 |V|: 2.7x; simulated nu = 2.3 |V|: 1.3-1.7x). VB
// starts from the chordal relaxation (Sec. VIII): from the odometry it ends
// in local minima on MIT and torus3D.
//
// The start of CB (issue #12, Fig. 5's Monte Carlo on the 9 datasets,
// examples/benchmark/results/auto_monte_carlo.md): from the measurements CB
// and from the chordal relaxation each end in local minima on graphs the
// other solves, at high rotation noise (MIT at 0.20 rad: 0.45 and 0.50 of
// the graphs reach f*, neither a subset of the other). So when the rotation
// noise estimated from the odometry cycles (rotation_noise_estimate.h)
// exceeds kAutoTwoStartRotationNoise, CB runs from both and keeps the lower
// f: never above CB-MCB's f, at twice the cost, only on noisy graphs. The
// second start is skipped when the first converged within
// kAutoChordalStartIterations - 1 iterations: in that Monte Carlo (458 graphs
// with two starts) every graph the measurements missed took >= 10 iterations,
// and none that converged within 6 ended in another minimum than the chordal
// start's (one at 7 did, 0.15% above it); 243 of the 458 skip it.

#ifndef CBPGO_METHOD_CHOICE_H_
#define CBPGO_METHOD_CHOICE_H_

#include <string>

#include "cbpgo/solver.h"

namespace cbpgo {

// Above this nu / |V|, Method::kAuto runs VB.
inline constexpr double kAutoVertexBasedCycleRatio = 1.3;
// Above this estimated rotation noise (radians per edge and axis), CB also
// starts from the chordal relaxation: below 0.05 rad, the lowest Monte Carlo
// level where one start lost graphs the other solved (kitti_00: 0.64 from
// the measurements, 0.91 from chordal, 11 graphs), and above the estimates
// of the real datasets but MIT's and tinyGrid3D's (tiny graphs: 0.13 s,
// 1 ms) and torus3D's (0.048: twice the CB time there).
inline constexpr double kAutoTwoStartRotationNoise = 0.03;

// CB's start from the chordal relaxation runs only if the start from the
// measurements did not converge in fewer iterations than this (see above).
inline constexpr int kAutoChordalStartIterations = 7;

struct MethodChoice {
  Method method = Method::kCycleBasedMinimumBasis;
  Initialization initialization = Initialization::kDefault;
  // CB: solve again from the chordal relaxation and keep the lower f, unless
  // the first solve converged in < kAutoChordalStartIterations iterations.
  bool also_from_chordal = false;
  std::string reason;  // for the report and the JSON
};

// The method and initialization kAuto runs on a connected graph of
// `num_vertices` vertices and `num_edges` edges (priors count as edges to
// the world frame) whose rotation noise is estimated at `rotation_noise`
// radians (rotation_noise_estimate.h); `requested` is kept unless it is
// kDefault (VB then starts from the chordal relaxation) or kMeasurements
// with VB chosen. also_from_chordal only when CB starts from the
// measurements (kDefault or kMeasurements requested) and rotation_noise >
// kAutoTwoStartRotationNoise.
MethodChoice ChooseMethod(int num_vertices, int num_edges,
                          Initialization requested, double rotation_noise);

}  // namespace cbpgo

#endif  // CBPGO_METHOD_CHOICE_H_
