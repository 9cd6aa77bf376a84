// How noisy the rotation measurements of a pose graph are, estimated from the
// measurements alone before any solve: the cycle-closure rotation errors of
// the odometry cycles (each loop closure with the path between its ends in
// the spanning tree that prefers the odometry chain, spanning_tree.h; the
// fundamental cycles of Sec. V). Method::kAuto uses it to decide whether CB
// also starts from the chordal relaxation (method_choice.h).
//
// Model. With Z_k = Z̄_k Exp(n_k) and rotation noise of standard deviation
// sigma per axis on every edge, the rotation error of a cycle of L edges,
// theta = |Log(R(C))| of its composed measurements C (Eq. (4)), is to first
// order the norm of a sum of L independent N(0, sigma^2 I_r) vectors (r = 1
// in 2D, 3 in 3D): theta^2 / L ~ sigma^2 chi2(r). Hence
//     sigma_hat = sqrt(median_k(theta_k^2 / L_k) / median(chi2(r))),
// the median so that a few wrong loop closures do not move it. It uses the
// errors, not the stated information (often wrong on real data: intel's is
// ~50x too pessimistic). On long cycles at high noise theta wraps at pi, so
// sigma_hat then underestimates: it is a lower bound there, not a fit.
//
// Cost: composing the tree, O(|V|), then one walk to the lowest common
// ancestor per cycle, at most kRotationNoiseMaxCycles cycles spread evenly
// over the loop closures in input order: O(|V| + 256 depth).

#ifndef CBPGO_ROTATION_NOISE_ESTIMATE_H_
#define CBPGO_ROTATION_NOISE_ESTIMATE_H_

#include "cbpgo/types.h"

namespace cbpgo {

inline constexpr int kRotationNoiseMaxCycles = 256;

struct RotationNoiseEstimate {
  // sigma_hat above, radians per edge and axis; 0 without a loop closure.
  double sigma = 0.0;
  int num_cycles = 0;            // odometry cycles used
  double median_cycle_length = 0.0;  // edges
};

// Uses the cycles of the spanning tree's component (the whole graph when it
// is connected); self-loops are cycles of one edge.
RotationNoiseEstimate EstimateRotationNoise(
    const VectorOfConstraints& constraints);
RotationNoiseEstimate EstimateRotationNoise(
    const VectorOfConstraints2d& constraints);

}  // namespace cbpgo

#endif  // CBPGO_ROTATION_NOISE_ESTIMATE_H_
