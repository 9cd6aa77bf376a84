// The robust gate of the incremental solver: the chi-square of a new loop
// closure against the estimate's prediction of it, before it enters the
// cycle basis (issue #13 with issue #11's --robust).
//
// In the cycle space a loop closure a -> b adds one cycle C = P Z^-1, P the
// relative poses along a path a -> b, Z its measurement. At the estimate
// every old cycle is closed, so the new cycle's residual beta = Log(C) is the
// innovation, and its covariance given the old cycles is the Schur
// complement S = N_cc - N_c^T N^-1 N_c of the grown system N = G W G^T
// (Eq. (5)-(6); cycle_space_system.h), the block ExtendFactor() eliminates
// for a border cycle: W_k is edge k's covariance in its tangent, so N_cc is
// the cycle's covariance from its edges alone and the correction removes
// what the old cycles already tell about them. chi2 = beta^T S^-1 beta ~
// chi2(d) for a consistent loop closure; to first order it is the vertex-
// based innovation test of robust/innovation.h on the same estimate
// (test/incremental/loop_closure_gate_test.cc) and the rise of the optimal f
// when the loop closure joins. Its cost: kDim solves with the last factor.

#ifndef CBPGO_INCREMENTAL_LOOP_CLOSURE_GATE_H_
#define CBPGO_INCREMENTAL_LOOP_CLOSURE_GATE_H_

#include <vector>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/cycle_space_system.h"
#include "cbpgo/mcb/graph.h"

namespace cbpgo {

// chi2 of loop closure `c` (id_begin -> id_end) through `path`, the oriented
// edges of a path id_begin -> id_end over the edges of `constraints`, with
// their relative poses `relative` (one T_k per constraint), conditioned on
// the cycles of `system` (the last solve's, whose edges are the first
// system->num_edges() constraints; null: no cycle yet). An edge beyond the
// system's has joined since that solve at its measurement, where its W is
// Omega^-1 and no old cycle runs through it. +inf if it cannot be computed
// (not finite, S not positive definite).
template <typename Traits>
double LoopClosureChiSquare(
    const typename Traits::Constraint& c, const mcb::Path& path,
    const std::vector<typename Traits::Pose>& relative,
    const typename Traits::Constraints& constraints,
    const CycleSpaceSystem<Traits::kTangentSize>* system,
    double* spread = nullptr);

}  // namespace cbpgo

#endif  // CBPGO_INCREMENTAL_LOOP_CLOSURE_GATE_H_
