// The vertex-based least-squares problem of Eq. (2) as a ceres::Problem, built
// once for the vertex-based solver (vertex_based_solver.h) and the marginal
// covariances (marginal_covariance.h):
//
//   one parameter block per vertex (Manifold::kAmbientSize doubles, SE2/SE3
//   manifold, right perturbations), in id order, in one contiguous array;
//   one residual block per edge: PoseGraph{2,3}dErrorTerm weighted by
//   SqrtInformation, and one per prior: PosePrior{2,3}dErrorTerm, so Ceres'
//   cost is exactly f / 2 and J^T J is the information
//   sum_k J_k^T Omega_k J_k (the Gauss-Newton Hessian of f / 2);
//   the fixed vertices' blocks constant: the anchor alone (Remark 2: the
//   gauge freedom), or the FIX set.
//
// Terms that do not depend on the variables — self-loops (Ceres forbids a
// block twice in one term), edges between two fixed vertices, priors on a
// fixed vertex — are not given to Ceres; constant_edges() and
// constant_priors() list them for the caller to add their constant cost.

#ifndef CBPGO_CERES_ADAPTER_VERTEX_BASED_PROBLEM_H_
#define CBPGO_CERES_ADAPTER_VERTEX_BASED_PROBLEM_H_

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "cbpgo/ceres_adapter/se2_manifold.h"
#include "cbpgo/ceres_adapter/se3_manifold.h"
#include "cbpgo/types.h"
#include "ceres/loss_function.h"
#include "ceres/problem.h"

namespace cbpgo {

template <typename Poses>
struct VertexBasedTraits;

template <>
struct VertexBasedTraits<MapOfPoses> {
  using Constraints = VectorOfConstraints;
  using Priors = VectorOfPosePriors;
  using Manifold = SE3Manifold;
};

template <>
struct VertexBasedTraits<MapOfPoses2d> {
  using Constraints = VectorOfConstraints2d;
  using Priors = VectorOfPosePriors2d;
  using Manifold = SE2Manifold;
};

template <typename Poses>
class VertexBasedProblem {
 public:
  using Constraints = typename VertexBasedTraits<Poses>::Constraints;
  using Priors = typename VertexBasedTraits<Poses>::Priors;
  using Manifold = typename VertexBasedTraits<Poses>::Manifold;
  static constexpr int kAmbient = Manifold::kAmbientSize;

  // Builds the problem from `poses` (which must hold every vertex of
  // `constraints`, `priors` and `fixed_ids`) with `loss` on every residual
  // (null: the squared loss; not owned, must outlive the problem), the
  // blocks of `fixed_ids` constant. Null, with *error naming the vertex or
  // the term, if a vertex has no pose or an information matrix is not
  // symmetric positive definite.
  static std::unique_ptr<VertexBasedProblem> Create(
      const Constraints& constraints, const Priors& priors,
      const std::set<int>& fixed_ids, const Poses& poses,
      const ceres::LossFunction* loss, std::string* error);
  // No priors, the anchor alone fixed.
  static std::unique_ptr<VertexBasedProblem> Create(
      const Constraints& constraints, const Poses& poses, int anchor_id,
      const ceres::LossFunction* loss, std::string* error);

  ceres::Problem& problem() { return *problem_; }
  const Manifold& manifold() const { return manifold_; }
  // The parameter blocks, kAmbient doubles per vertex in id order.
  const std::vector<double>& parameters() const { return parameters_; }
  // The block of vertex `id` (CHECK: a vertex of the problem).
  double* Block(int id);
  bool HasVertex(int id) const { return block_of_.count(id) != 0; }
  // The terms that do not depend on the variables, not in the Ceres problem.
  const Constraints& constant_edges() const { return constant_edges_; }
  const Priors& constant_priors() const { return constant_priors_; }
  // The current poses of every vertex but the fixed ones (which keep their
  // input bits: packing may round them), read from the parameter blocks.
  void GetPoses(Poses* poses) const;

 private:
  VertexBasedProblem() = default;

  // Declared before problem_: destroyed after it (the problem uses it).
  Manifold manifold_;
  std::map<int, int> block_of_;
  std::vector<double> parameters_;
  std::set<int> fixed_ids_;
  Constraints constant_edges_;
  Priors constant_priors_;
  std::unique_ptr<ceres::Problem> problem_;
};

extern template class VertexBasedProblem<MapOfPoses>;
extern template class VertexBasedProblem<MapOfPoses2d>;

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_VERTEX_BASED_PROBLEM_H_
