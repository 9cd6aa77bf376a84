// The vertex-based least-squares problem of Eq. (2) as a ceres::Problem, built
// once for the vertex-based solver (vertex_based_solver.h) and the marginal
// covariances (marginal_covariance.h):
//
//   one parameter block per vertex (Manifold::kAmbientSize doubles, SE2/SE3
//   manifold, right perturbations), in id order, in one contiguous array;
//   one residual block per edge: PoseGraph{2,3}dErrorTerm weighted by
//   SqrtInformation, so Ceres' cost is exactly f / 2 and J^T J is the
//   information sum_k J_k^T Omega_k J_k (the Gauss-Newton Hessian of f / 2);
//   the anchor's block constant (Remark 2: the gauge freedom).
//
// Self-loops (id_begin == id_end) do not depend on the poses; Ceres forbids a
// block twice in one term, so they are not given to Ceres and are listed in
// self_loops() for the caller to add their constant cost.

#ifndef CBPGO_CERES_ADAPTER_VERTEX_BASED_PROBLEM_H_
#define CBPGO_CERES_ADAPTER_VERTEX_BASED_PROBLEM_H_

#include <map>
#include <memory>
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
  using Manifold = SE3Manifold;
};

template <>
struct VertexBasedTraits<MapOfPoses2d> {
  using Constraints = VectorOfConstraints2d;
  using Manifold = SE2Manifold;
};

template <typename Poses>
class VertexBasedProblem {
 public:
  using Constraints = typename VertexBasedTraits<Poses>::Constraints;
  using Manifold = typename VertexBasedTraits<Poses>::Manifold;
  static constexpr int kAmbient = Manifold::kAmbientSize;

  // Builds the problem from `poses` (which must hold every vertex of
  // `constraints` and anchor_id) with `loss` on every residual (null: the
  // squared loss; not owned, must outlive the problem). Null, with *error
  // naming the vertex or the constraint, if a vertex has no pose or an
  // information matrix is not symmetric positive definite.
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
  // The constraints that are self-loops, not in the Ceres problem.
  const Constraints& self_loops() const { return self_loops_; }
  // The current poses of every vertex, read from the parameter blocks.
  void GetPoses(Poses* poses) const;

 private:
  VertexBasedProblem() = default;

  // Declared before problem_: destroyed after it (the problem uses it).
  Manifold manifold_;
  std::map<int, int> block_of_;
  std::vector<double> parameters_;
  Constraints self_loops_;
  std::unique_ptr<ceres::Problem> problem_;
};

extern template class VertexBasedProblem<MapOfPoses>;
extern template class VertexBasedProblem<MapOfPoses2d>;

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_VERTEX_BASED_PROBLEM_H_
