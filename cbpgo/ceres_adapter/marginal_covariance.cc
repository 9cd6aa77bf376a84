#include "cbpgo/ceres_adapter/marginal_covariance.h"

#include <algorithm>
#include <chrono>
#include <memory>
#include <set>
#include <utility>

#include "cbpgo/ceres_adapter/vertex_based_problem.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/spanning_tree.h"
#include "ceres/covariance.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

template <typename Poses, typename Constraints, typename Priors,
          typename Covariances>
bool ComputeCovariancesImpl(const CovarianceOptions& options,
                            const Constraints& constraints,
                            const Priors& priors,
                            const std::vector<int>& fixed_ids,
                            const Poses& poses, const std::vector<int>& ids,
                            Covariances* covariances,
                            CovarianceSummary* summary) {
  using Problem = VertexBasedProblem<Poses>;
  using Matrix = typename Covariances::mapped_type;
  CHECK(covariances != nullptr);
  CHECK(summary != nullptr);
  const auto start = std::chrono::steady_clock::now();
  *summary = CovarianceSummary();
  covariances->clear();
  const auto fail = [&](const std::string& message) {
    summary->message = message;
    summary->total_seconds = std::chrono::duration<double>(
                                 std::chrono::steady_clock::now() - start)
                                 .count();
    covariances->clear();
    return false;
  };
  std::string error;
  if (!options.IsValid(&error)) return fail("invalid options: " + error);
  if (constraints.empty()) return fail("the pose graph has no constraints");

  // The vertices are those of the constraints (and of the priors and fixed
  // ids); the gauge is Solve's: the fixed vertices, else the priors (nothing
  // held), else the anchor, the smallest id (the root of the spanning tree).
  const bool grounded = !priors.empty() || !fixed_ids.empty();
  std::vector<int> extra_ids(fixed_ids);
  for (const auto& prior : priors) extra_ids.push_back(prior.id);
  const SpanningTree tree =
      BuildSpanningTree(EdgeEndpoints(constraints), extra_ids);
  summary->num_vertices = static_cast<int>(tree.vertex_ids.size());
  summary->anchor_id = grounded ? -1 : tree.root_id;
  // With priors or fixed vertices a component without either is caught by
  // the rank test below.
  if (!grounded && !tree.IsConnected()) {
    return fail("the graph is disconnected (" +
                std::to_string(tree.component_sizes.size()) +
                " connected components): the poses of one component are "
                "unobservable relative to the anchor's");
  }
  std::vector<int> requested = ids.empty() ? tree.vertex_ids : ids;
  for (const int id : requested) {
    if (!std::binary_search(tree.vertex_ids.begin(), tree.vertex_ids.end(),
                            id)) {
      return fail("vertex " + std::to_string(id) +
                  " is not in the graph (no constraint has it)");
    }
  }
  const std::set<int> held =
      grounded ? std::set<int>(fixed_ids.begin(), fixed_ids.end())
               : std::set<int>{tree.root_id};
  const std::unique_ptr<Problem> vb =
      Problem::Create(constraints, priors, held, poses, /*loss=*/nullptr,
                      &error);
  if (vb == nullptr) return fail(error);

  ceres::Covariance::Options covariance_options;
  // SPARSE_QR on SuiteSparseQR: sparse, only the requested blocks, and it
  // detects numerical rank deficiency (Ceres 2.1 on Debian 12 has it;
  // DENSE_SVD would be O(n^3)).
  covariance_options.algorithm_type = ceres::SPARSE_QR;
  covariance_options.sparse_linear_algebra_library_type = ceres::SUITE_SPARSE;
  covariance_options.num_threads = mcb::ResolveNumThreads(options.num_threads);
  covariance_options.apply_loss_function = false;
  ceres::Covariance covariance(covariance_options);
  std::vector<std::pair<const double*, const double*>> blocks;
  blocks.reserve(requested.size());
  for (const int id : requested) {
    const double* block = vb->Block(id);
    // Held vertices are constant: Ceres skips them, their covariance is 0.
    if (held.count(id) == 0) blocks.emplace_back(block, block);
  }
  if (!blocks.empty() && !covariance.Compute(blocks, &vb->problem())) {
    return fail(
        "the information matrix J^T J of the poses is numerically rank "
        "deficient (ceres::Covariance, SPARSE_QR): some direction of the "
        "poses is unconstrained by the edges (e.g. an edge of negligible "
        "information), so its covariance is unbounded");
  }
  for (const int id : requested) {
    Matrix matrix = Matrix::Zero();
    if (held.count(id) == 0) {
      // Row-major from Ceres; the blocks are symmetric.
      Eigen::Matrix<double, Matrix::RowsAtCompileTime,
                    Matrix::ColsAtCompileTime, Eigen::RowMajor>
          row_major;
      const double* block = vb->Block(id);
      if (!covariance.GetCovarianceBlockInTangentSpace(block, block,
                                                       row_major.data())) {
        return fail("ceres::Covariance did not return the block of vertex " +
                    std::to_string(id));
      }
      // Symmetric to the last bit (Ceres' block is to roundoff).
      matrix = 0.5 * (row_major + row_major.transpose());
    }
    if (!matrix.allFinite()) {
      return fail("the covariance of vertex " + std::to_string(id) +
                  " is not finite");
    }
    (*covariances)[id] = matrix;
  }
  summary->num_requested = static_cast<int>(covariances->size());
  summary->success = true;
  summary->total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
          .count();
  return true;
}

}  // namespace

bool CovarianceOptions::IsValid(std::string* error) const {
  if (num_threads < 0) {
    *error = "num_threads must be >= 0 (0 = all cores)";
    return false;
  }
  return true;
}

bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints& constraints,
                        const MapOfPoses& poses, const std::vector<int>& ids,
                        MapOfCovariances* covariances,
                        CovarianceSummary* summary) {
  return ComputeCovariancesImpl(options, constraints, VectorOfPosePriors(), {},
                                poses, ids, covariances, summary);
}

bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints2d& constraints,
                        const MapOfPoses2d& poses, const std::vector<int>& ids,
                        MapOfCovariances2d* covariances,
                        CovarianceSummary* summary) {
  return ComputeCovariancesImpl(options, constraints, VectorOfPosePriors2d(),
                                {}, poses, ids, covariances, summary);
}

bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints& constraints,
                        const VectorOfPosePriors& priors,
                        const std::vector<int>& fixed_ids,
                        const MapOfPoses& poses, const std::vector<int>& ids,
                        MapOfCovariances* covariances,
                        CovarianceSummary* summary) {
  return ComputeCovariancesImpl(options, constraints, priors, fixed_ids, poses,
                                ids, covariances, summary);
}

bool ComputeCovariances(const CovarianceOptions& options,
                        const VectorOfConstraints2d& constraints,
                        const VectorOfPosePriors2d& priors,
                        const std::vector<int>& fixed_ids,
                        const MapOfPoses2d& poses, const std::vector<int>& ids,
                        MapOfCovariances2d* covariances,
                        CovarianceSummary* summary) {
  return ComputeCovariancesImpl(options, constraints, priors, fixed_ids, poses,
                                ids, covariances, summary);
}

}  // namespace cbpgo
