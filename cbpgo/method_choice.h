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

#ifndef CBPGO_METHOD_CHOICE_H_
#define CBPGO_METHOD_CHOICE_H_

#include <string>

#include "cbpgo/solver.h"

namespace cbpgo {

// Above this nu / |V|, Method::kAuto runs VB.
inline constexpr double kAutoVertexBasedCycleRatio = 1.3;

struct MethodChoice {
  Method method = Method::kCycleBasedMinimumBasis;
  Initialization initialization = Initialization::kDefault;
  std::string reason;  // for the report and the JSON
};

// The method and initialization kAuto runs on a connected graph of
// `num_vertices` vertices and `num_edges` edges (priors count as edges to
// the world frame); `requested` is kept unless it is kDefault (VB then
// starts from the chordal relaxation) or kMeasurements with VB chosen.
MethodChoice ChooseMethod(int num_vertices, int num_edges,
                          Initialization requested);

}  // namespace cbpgo

#endif  // CBPGO_METHOD_CHOICE_H_
