// Each loop closure against the odometry: the cycle it closes with the path
// between its ends in a spanning tree that prefers the odometry chain
// (spanning_tree.h), tested with the exactly propagated first-order
// covariance of that path. This is the fundamental cycle of the edge with
// respect to the tree (Sec. V of the paper) and needs no cycle basis.
//
// Propagation. Compose the tree poses T_v from the root. Perturbing tree
// edge e (Z_e = Z̄_e Exp(n_e)) moves every pose below it by the world-frame
// (left) perturbation Ad(T_end(e)) n_e, whichever way the edge points
// (T_end: the pose of its id_end). So with
//     M_v = sum over the tree edges e from the root to v of
//           Ad(T_end(e)) Omega_e^-1 Ad(T_end(e))^T
// the world-frame perturbations delta_a, delta_b of two poses differ by a
// Gaussian of covariance V = M_a + M_b - 2 M_lca(a, b), and the prediction
// P = T_a^-1 T_b of a loop closure a -> b has the right-perturbation
// covariance Ad(T_b^-1) V Ad(T_b^-1)^T. The chi-square follows from
// innovation.h. O(|V| log |V|) for the tree, O(log |V|) per loop closure.
//
// A wrong loop closure contradicts the odometry unless the drift between
// its ends is as large as its error; over long paths of a drifting
// trajectory it passes, so this test rejects but never accepts for sure.

#ifndef CBPGO_ROBUST_ODOMETRY_CYCLES_H_
#define CBPGO_ROBUST_ODOMETRY_CYCLES_H_

#include <string>
#include <vector>

#include "Eigen/Core"
#include "cbpgo/spanning_tree.h"
#include "cbpgo/types.h"

namespace cbpgo {

// The propagation above for any two vertices: the tree poses T_v (root at
// the identity) and Cov(delta_u, delta_v) = M_lca(u, v) of their world-frame
// perturbations, so that tests over other paths of the tree
// (pairwise_consistency.h) share it. Instantiated for CycleTraits2d and
// CycleTraits3d (cycle_linearization.h).
template <typename Traits>
class OdometryPropagation {
 public:
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;

  // `tree` spans the connected graph of `constraints`. False, with *error,
  // if an information matrix is not positive definite.
  bool Build(const typename Traits::Constraints& constraints,
             const SpanningTree& tree, std::string* error);

  // The tree's index of vertex `id` (one of its vertex_ids).
  int Index(int id) const;
  // T_v of the vertex of index v.
  const Group& Pose(int v) const { return poses_[v]; }
  // Cov(delta_u, delta_v) = M_lca(u, v) for vertex indices u and v.
  const Matrix& CrossCovariance(int u, int v) const {
    return m_[Ancestor(u, v)];
  }
  // Omega_k^-1 of constraint k.
  const Matrix& Covariance(int k) const { return covariances_[k]; }
  bool IsTreeEdge(int k) const { return is_tree_edge_[k] != 0; }

 private:
  int Ancestor(int a, int b) const;  // the lowest common one

  std::vector<int> vertex_ids_;
  std::vector<Group, Eigen::aligned_allocator<Group>> poses_;
  std::vector<Matrix, Eigen::aligned_allocator<Matrix>> m_, covariances_;
  std::vector<int> parent_, depth_;
  std::vector<std::vector<int>> up_;  // binary lifting: up_[l][v]
  std::vector<char> is_tree_edge_;
};

// chi2 of every constraint's odometry cycle (innovation.h; 0 for the tree's
// own edges; a self-loop is tested against its covariance alone) and, if
// `spreads` is not null, the PredictionSpread of each (0 for tree edges),
// and if `predictions` is not null, each one's prediction covariance (0 for
// tree edges).
// `tree` spans the connected graph of `constraints`. False, with *error, if
// an information matrix is not positive definite.
bool OdometryCycleChiSquares(
    const VectorOfConstraints& constraints, const SpanningTree& tree,
    std::vector<double>* chi_squares, std::string* error,
    std::vector<double>* spreads = nullptr,
    std::vector<Eigen::Matrix<double, 6, 6>,
                Eigen::aligned_allocator<Eigen::Matrix<double, 6, 6>>>*
        predictions = nullptr);
bool OdometryCycleChiSquares(
    const VectorOfConstraints2d& constraints, const SpanningTree& tree,
    std::vector<double>* chi_squares, std::string* error,
    std::vector<double>* spreads = nullptr,
    std::vector<Eigen::Matrix3d, Eigen::aligned_allocator<Eigen::Matrix3d>>*
        predictions = nullptr);

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_ODOMETRY_CYCLES_H_
