// Marginal covariances of the poses at a solution, in the shape of
// ceres::Covariance:
//
//   cbpgo::CovarianceOptions options;
//   cbpgo::CovarianceSummary summary;
//   cbpgo::MapOfCovariances covariances;   // id -> 6x6 (3D), 3x3 in 2D
//   if (!cbpgo::ComputeCovariances(options, constraints, poses, {1, 5, 9},
//                                  &covariances, &summary)) {
//     LOG(ERROR) << summary.message;
//   }
//
// The math. At the poses T_i (the solution of any method: VB, CB-MCB or
// CB-FCB return the same optimum), the vertex-based problem of Eq. (2)
// (vertex_based_problem.h) is linearized in the right perturbations
// T_i * Exp(dx_i): with the Jacobian J of the weighted residuals S_k r_k, the
// information of the poses is H = J^T J = sum_k J_k^T Omega_k J_k (the
// Gauss-Newton Hessian of f / 2, i.e. the Fisher information when r_k has
// covariance Omega_k^-1), and the covariance is H^-1. This is exact to first
// order (the Laplace approximation at the optimum). The gauge is fixed as
// Solve fixes it: the anchor, the vertex of smallest id of the constraints,
// is held constant, so its covariance is zero and every other covariance is
// relative to it. Each covariance is the kDim x kDim block of H^-1 of one
// pose, in its tangent order (translation first: x, y, yaw in 2D; x, y, z,
// rotation x, y, z in 3D; types.h).
//
// The engine is ceres::Covariance with SPARSE_QR on SuiteSparseQR: only the
// requested diagonal blocks are computed, from the R factor of J, never the
// dense inverse. Cost (README, city10000, 2 threads): the factorization
// ~2.5 s, then kDim pairs of triangular solves per requested pose: 100 poses
// 4.9 s, all 10000 poses 375 s.
//
// Errors (false with summary->message): an id that is not a vertex of the
// graph, a vertex without a pose, an information matrix that is not
// symmetric positive definite, a disconnected graph (the relative pose of
// two components is unobservable), and a numerically rank-deficient J (e.g.
// a pose held only by an edge of information 1e-300): the covariance is then
// unbounded in some direction and nothing is returned.

#ifndef CBPGO_CERES_ADAPTER_MARGINAL_COVARIANCE_H_
#define CBPGO_CERES_ADAPTER_MARGINAL_COVARIANCE_H_

#include <string>
#include <vector>

#include "cbpgo/types.h"

namespace cbpgo {

struct CovarianceOptions {
  // Threads for ceres::Covariance; 0 = all cores.
  int num_threads = 0;

  bool IsValid(std::string* error) const;
};

struct CovarianceSummary {
  bool success = false;
  std::string message;  // why not, when success is false
  int num_vertices = 0;
  int num_requested = 0;  // covariances returned
  int anchor_id = 0;  // the pose held fixed (zero covariance); -1: FIX/priors
  double total_seconds = 0.0;
};

// The marginal covariance of every pose in `ids` (every vertex of the graph if
// `ids` is empty) into *covariances (cleared first), at `poses`, which must
// hold a pose for every vertex of `constraints`. Returns false with
// summary->message on an error (header comment); *covariances is then empty.
bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints& constraints,
                        const MapOfPoses& poses, const std::vector<int>& ids,
                        MapOfCovariances* covariances,
                        CovarianceSummary* summary);
bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints2d& constraints,
                        const MapOfPoses2d& poses, const std::vector<int>& ids,
                        MapOfCovariances2d* covariances,
                        CovarianceSummary* summary);
// With unary priors and fixed vertices (solver.h): the gauge is then theirs,
// as in Solve — the fixed vertices have zero covariance, and with priors
// only nothing is held (summary->anchor_id = -1); a part of the graph that
// neither reaches is rank deficient (an error).
bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints& constraints,
                        const VectorOfPosePriors& priors,
                        const std::vector<int>& fixed_ids,
                        const MapOfPoses& poses, const std::vector<int>& ids,
                        MapOfCovariances* covariances,
                        CovarianceSummary* summary);
bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints2d& constraints,
                        const VectorOfPosePriors2d& priors,
                        const std::vector<int>& fixed_ids,
                        const MapOfPoses2d& poses, const std::vector<int>& ids,
                        MapOfCovariances2d* covariances,
                        CovarianceSummary* summary);

}  // namespace cbpgo

#endif  // CBPGO_CERES_ADAPTER_MARGINAL_COVARIANCE_H_
