// Fixed vertices and unary priors as one ground vertex (issue #14).
//
// All fixed vertices are one known frame, and so is the world frame of the
// priors: contracting them into one ground vertex g with T_g = I gives a pose
// graph of the free vertices and g, with the same objective f (objective.h)
// term by term, which every method solves with g as its anchor. Per term:
//  - an edge i -> j between free vertices: unchanged;
//  - an edge f -> j from a fixed vertex: g -> j with Z' = T_f Z (the same
//    residual, Omega unchanged);
//  - an edge i -> f into a fixed vertex: reversed, g -> i with
//    Z' = T_f Z^-1. The reversed residual is -Ad(Z) r (Log(Z X^-1) =
//    -Ad(Z) Log(Z^-1 X)), so Omega' = Ad(Z)^-T Omega Ad(Z)^-1 keeps
//    r^T Omega r exactly;
//  - an edge between fixed vertices (or a self-loop on one): a constant, the
//    self-loop g -> g with Z' = T_j^-1 T_i Z, whose residual Log(Z'^-1) is
//    the edge's;
//  - a prior on a free vertex i: g -> i with Z' = Z, Omega unchanged;
//  - a prior on a fixed vertex f: the self-loop g -> g with Z' = T_f^-1 Z.
// Several terms between g and one vertex are parallel edges, and priors on a
// trajectory close cycles through g as loop closures do. A graph that falls
// apart without its fixed vertices stays connected through g.

#ifndef CBPGO_GROUND_CONTRACTION_H_
#define CBPGO_GROUND_CONTRACTION_H_

#include <string>
#include <vector>

#include "cbpgo/types.h"

namespace cbpgo {

template <typename Constraints>
struct GroundedGraph {
  // The ground is vertex 0, the smallest id (so the anchor of every method,
  // spanning_tree.h); vertex id of the input is vertex id + kIdShift here,
  // so that no ground edge looks like odometry (|id_end - id_begin| == 1).
  static constexpr int kGroundId = 0;
  static constexpr int kIdShift = 2;
  // One edge per input constraint, in order, then one per prior, in order:
  // index constraints.size() + p is prior p.
  Constraints constraints;
  std::vector<int> fixed_ids;  // input ids, sorted, no duplicates
};
using GroundedGraph3d = GroundedGraph<VectorOfConstraints>;
using GroundedGraph2d = GroundedGraph<VectorOfConstraints2d>;

// Contracts `fixed_ids` (each must have a pose in `poses`: the pose it is
// held at) and the world frame of `priors` into the ground vertex. Returns
// false with *error if a fixed id has no pose, or an id is negative or too
// large to be shifted.
bool ContractToGround(const VectorOfConstraints& constraints,
                      const VectorOfPosePriors& priors,
                      const std::vector<int>& fixed_ids,
                      const MapOfPoses& poses, GroundedGraph3d* grounded,
                      std::string* error);
bool ContractToGround(const VectorOfConstraints2d& constraints,
                      const VectorOfPosePriors2d& priors,
                      const std::vector<int>& fixed_ids,
                      const MapOfPoses2d& poses, GroundedGraph2d* grounded,
                      std::string* error);

// One term of the contraction, as listed above, with the ground at
// `ground_id`: constraint c with the poses its fixed endpoints are held at
// (nullptr: a free endpoint, whose id is kept), or a prior on a vertex held
// at *fixed (nullptr: free, the edge ground -> prior.id). The incremental
// solver contracts its terms one by one as they arrive.
Constraint3d ContractTerm(const Constraint3d& c, const Pose3d* begin_fixed,
                          const Pose3d* end_fixed, int ground_id);
Constraint2d ContractTerm(const Constraint2d& c, const Pose2d* begin_fixed,
                          const Pose2d* end_fixed, int ground_id);
Constraint3d ContractTerm(const PosePrior3d& prior, const Pose3d* fixed,
                          int ground_id);
Constraint2d ContractTerm(const PosePrior2d& prior, const Pose2d* fixed,
                          int ground_id);

// The poses of the grounded graph: those of `poses` without the fixed
// vertices, ids shifted, and the ground at the identity.
template <typename Constraints, typename Poses>
Poses ToGrounded(const GroundedGraph<Constraints>& grounded,
                 const Poses& poses) {
  using Graph = GroundedGraph<Constraints>;
  Poses result;
  for (const auto& [id, pose] : poses) result[id + Graph::kIdShift] = pose;
  for (const int id : grounded.fixed_ids) result.erase(id + Graph::kIdShift);
  result[Graph::kGroundId] = typename Poses::mapped_type();
  return result;
}

// Back: input ids, no ground, every fixed vertex at its pose in `fixed`.
template <typename Constraints, typename Poses>
Poses FromGrounded(const GroundedGraph<Constraints>& grounded,
                   const Poses& poses, const Poses& fixed) {
  using Graph = GroundedGraph<Constraints>;
  Poses result;
  for (const auto& [id, pose] : poses) {
    if (id != Graph::kGroundId) result[id - Graph::kIdShift] = pose;
  }
  for (const int id : grounded.fixed_ids) result[id] = fixed.at(id);
  return result;
}

}  // namespace cbpgo

#endif  // CBPGO_GROUND_CONTRACTION_H_
