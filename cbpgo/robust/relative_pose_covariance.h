// Covariances of relative poses T_a^-1 T_b at a solution of a pose graph,
// from its vertex-based Gauss-Newton information matrix (Sec. IV of the
// paper): at an optimum the cycle-based and the vertex-based problems
// describe the same estimate, so this is exact to first order for both.
//
// H = sum_k A_k^T Omega_k A_k over the poses other than the anchor (held
// fixed: the gauge), with the right-perturbation Jacobians of
// r_k = Log(Z_k^-1 T_i^-1 T_j):  dr/dxi_j = J_r(r)^-1,
// dr/dxi_i = -J_r(r)^-1 Ad(T_j^-1 T_i). A relative pose moves by
// eps = xi_b - Ad(T_b^-1 T_a) xi_a = U xi, so Cov(eps) = U H^-1 U^T =
// Y^T Y with Y = L^-1 P U^T from the sparse Cholesky factor P H P^T = L L^T
// (nested dissection): one sparse forward solve per query, or, for pairs
// joined by an edge of the factorized graph, blocks of H^-1 on the pattern
// of L (the selected inverse, Takahashi's recurrences) read directly.

#ifndef CBPGO_ROBUST_RELATIVE_POSE_COVARIANCE_H_
#define CBPGO_ROBUST_RELATIVE_POSE_COVARIANCE_H_

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "cbpgo/ceres_adapter/cycle_linearization.h"

namespace cbpgo {

template <typename Traits>
class RelativePoseCovariance {
 public:
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;

  // `num_threads`: at most that many threads (0: the hardware's) in
  // CHOLMOD's factorization of H.
  explicit RelativePoseCovariance(int num_threads = 1);
  ~RelativePoseCovariance();

  // Builds and factorizes H at `poses` (every endpoint present) with
  // `anchor_id` fixed. Called again with the same poses, anchor and edges
  // (other values), it reuses the ordering and symbolic analysis. False, with *error, if an information matrix is not
  // positive definite or H is not (e.g. a disconnected graph).
  // With `gauss_newton_step`, also the Gauss-Newton step xi = -H^-1 g of
  // f at `poses` (for Retract()); with `costs`, f there and the minimum of
  // its Gauss-Newton model, f + g^T xi (f itself without a step).
  struct GaussNewtonCosts {
    double cost = 0.0;
    double model_cost = 0.0;
  };
  bool Compute(const typename Traits::Constraints& constraints,
               const typename Traits::Poses& poses, int anchor_id,
               std::string* error,
               Eigen::VectorXd* gauss_newton_step = nullptr,
               GaussNewtonCosts* costs = nullptr);
  // T_i <- T_i Exp(xi_i) for every pose but the anchor; `step` from
  // Compute() on the same poses.
  void Retract(const Eigen::VectorXd& step,
               typename Traits::Poses* poses) const;
  // Cov(eps) of T_a^-1 T_b Exp(eps) at the poses given to Compute(); both
  // ids must be among them. Uses a workspace of the object: not safe to call
  // from several threads at once.
  Matrix Covariance(int id_a, int id_b) const;
  // Covariance() of every (id_a, id_b) pair, on `num_threads` threads (0:
  // the hardware's); not safe to call concurrently with the other queries.
  void Covariances(
      const std::vector<std::pair<int, int>>& pairs, int num_threads,
      std::vector<Matrix, Eigen::aligned_allocator<Matrix>>* covariances) const;
  // The joint covariance of the relative poses of up to kMaxJointPairs
  // pairs: (n d) x (n d), Covariance() of each on the diagonal and their
  // cross-covariances off it (one forward solve with n d right-hand sides).
  // Not safe to call from several threads at once, as Covariance().
  static constexpr int kMaxJointPairs = 8;
  Eigen::MatrixXd JointCovariance(
      const std::vector<std::pair<int, int>>& pairs) const;
  // JointCovariance() of each group, on `num_threads` threads (0: the
  // hardware's); not safe to call concurrently with the other queries.
  void JointCovariances(
      const std::vector<std::vector<std::pair<int, int>>>& groups,
      int num_threads, std::vector<Eigen::MatrixXd>* joints) const;

 private:
  struct Factor;
  int num_threads_;
  std::unique_ptr<Factor> factor_;
};

using RelativePoseCovariance3d = RelativePoseCovariance<CycleTraits3d>;
using RelativePoseCovariance2d = RelativePoseCovariance<CycleTraits2d>;

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_RELATIVE_POSE_COVARIANCE_H_
