#include "cbpgo/robust/odometry_cycles.h"

#include <algorithm>
#include <cmath>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/robust/innovation.h"
#include "glog/logging.h"

namespace cbpgo {

template <typename Traits>
bool OdometryPropagation<Traits>::Build(
    const typename Traits::Constraints& constraints, const SpanningTree& tree,
    std::string* error) {
  CHECK(tree.IsConnected());
  const int num_edges = static_cast<int>(constraints.size());
  vertex_ids_ = tree.vertex_ids;
  const int num_vertices = static_cast<int>(vertex_ids_.size());

  covariances_.resize(num_edges);
  for (int k = 0; k < num_edges; ++k) {
    if (!ConstraintCovariance(constraints[k], k, &covariances_[k], error)) {
      return false;
    }
  }

  // Poses from an identity root (the tests are invariant to the root pose),
  // accumulated covariances M_v and the tree's parents and depths, in BFS
  // order (parents first).
  poses_.assign(num_vertices, Group());
  m_.assign(num_vertices, Matrix::Zero());
  parent_.assign(num_vertices, -1);
  depth_.assign(num_vertices, 0);
  is_tree_edge_.assign(num_edges, 0);
  const int root = Index(tree.root_id);
  parent_[root] = root;
  for (const SpanningTree::TreeEdge& edge : tree.edges) {
    const int p = Index(edge.parent_id);
    const int c = Index(edge.child_id);
    const Group z = Traits::Measurement(constraints[edge.constraint]);
    poses_[c] = poses_[p] * (edge.forward ? z : z.Inverse());
    const Matrix ad = poses_[edge.forward ? c : p].Adjoint();
    m_[c] = m_[p] + ad * covariances_[edge.constraint] * ad.transpose();
    parent_[c] = p;
    depth_[c] = depth_[p] + 1;
    is_tree_edge_[edge.constraint] = 1;
  }

  // Binary lifting for the lowest common ancestor.
  int levels = 1;
  while ((1 << levels) < num_vertices) ++levels;
  up_.assign(levels, parent_);
  for (int l = 1; l < levels; ++l) {
    for (int v = 0; v < num_vertices; ++v) up_[l][v] = up_[l - 1][up_[l - 1][v]];
  }
  return true;
}

template <typename Traits>
int OdometryPropagation<Traits>::Index(int id) const {
  return static_cast<int>(
      std::lower_bound(vertex_ids_.begin(), vertex_ids_.end(), id) -
      vertex_ids_.begin());
}

template <typename Traits>
int OdometryPropagation<Traits>::Ancestor(int a, int b) const {
  const int levels = static_cast<int>(up_.size());
  if (depth_[a] < depth_[b]) std::swap(a, b);
  for (int l = levels - 1; l >= 0; --l) {
    if (depth_[a] - (1 << l) >= depth_[b]) a = up_[l][a];
  }
  if (a == b) return a;
  for (int l = levels - 1; l >= 0; --l) {
    if (up_[l][a] != up_[l][b]) {
      a = up_[l][a];
      b = up_[l][b];
    }
  }
  return parent_[a];
}

template class OdometryPropagation<CycleTraits2d>;
template class OdometryPropagation<CycleTraits3d>;

namespace {

template <typename Traits>
bool ChiSquares(
    const typename Traits::Constraints& constraints, const SpanningTree& tree,
    std::vector<double>* chi_squares, std::string* error,
    std::vector<double>* spreads,
    std::vector<typename Traits::Jacobian,
                Eigen::aligned_allocator<typename Traits::Jacobian>>*
        predictions) {
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;
  CHECK(chi_squares != nullptr);
  OdometryPropagation<Traits> odometry;
  if (!odometry.Build(constraints, tree, error)) return false;
  const int num_edges = static_cast<int>(constraints.size());
  chi_squares->assign(num_edges, 0.0);
  if (spreads != nullptr) spreads->assign(num_edges, 0.0);
  if (predictions != nullptr) predictions->assign(num_edges, Matrix::Zero());
  for (int k = 0; k < num_edges; ++k) {
    if (odometry.IsTreeEdge(k)) continue;
    const int a = odometry.Index(constraints[k].id_begin);
    const int b = odometry.Index(constraints[k].id_end);
    const Matrix v = odometry.CrossCovariance(a, a) +
                     odometry.CrossCovariance(b, b) -
                     2.0 * odometry.CrossCovariance(a, b);
    const Group inverse_b = odometry.Pose(b).Inverse();
    const Matrix ad = inverse_b.Adjoint();
    const Matrix prediction_covariance = ad * v * ad.transpose();
    (*chi_squares)[k] = InnovationChiSquare(
        Traits::Measurement(constraints[k]), odometry.Covariance(k),
        odometry.Pose(a).Inverse() * odometry.Pose(b), prediction_covariance);
    if (spreads != nullptr) {
      (*spreads)[k] =
          PredictionSpread(odometry.Covariance(k), prediction_covariance);
    }
    if (predictions != nullptr) (*predictions)[k] = prediction_covariance;
  }
  return true;
}

}  // namespace

bool OdometryCycleChiSquares(const VectorOfConstraints& constraints,
                             const SpanningTree& tree,
                             std::vector<double>* chi_squares,
                             std::string* error, std::vector<double>* spreads,
                             std::vector<Eigen::Matrix<double, 6, 6>,
                                         Eigen::aligned_allocator<
                                             Eigen::Matrix<double, 6, 6>>>*
                                 predictions) {
  return ChiSquares<CycleTraits3d>(constraints, tree, chi_squares, error,
                                   spreads, predictions);
}

bool OdometryCycleChiSquares(const VectorOfConstraints2d& constraints,
                             const SpanningTree& tree,
                             std::vector<double>* chi_squares,
                             std::string* error, std::vector<double>* spreads,
                             std::vector<Eigen::Matrix3d,
                                         Eigen::aligned_allocator<
                                             Eigen::Matrix3d>>* predictions) {
  return ChiSquares<CycleTraits2d>(constraints, tree, chi_squares, error,
                                   spreads, predictions);
}

}  // namespace cbpgo
