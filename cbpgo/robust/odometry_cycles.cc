#include "cbpgo/robust/odometry_cycles.h"

#include <algorithm>
#include <cmath>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/robust/innovation.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

template <typename Traits>
bool ChiSquares(const typename Traits::Constraints& constraints,
                const SpanningTree& tree, std::vector<double>* chi_squares,
                std::string* error, std::vector<double>* spreads) {
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;
  using Matrices = std::vector<Matrix, Eigen::aligned_allocator<Matrix>>;
  CHECK(chi_squares != nullptr);
  CHECK(tree.IsConnected());
  const int num_edges = static_cast<int>(constraints.size());
  const int num_vertices = static_cast<int>(tree.vertex_ids.size());
  auto index_of = [&tree](int id) {
    return static_cast<int>(
        std::lower_bound(tree.vertex_ids.begin(), tree.vertex_ids.end(), id) -
        tree.vertex_ids.begin());
  };

  Matrices covariances(num_edges);
  for (int k = 0; k < num_edges; ++k) {
    if (!ConstraintCovariance(constraints[k], k, &covariances[k], error)) {
      return false;
    }
  }

  // Poses from an identity root (the test is invariant to the root pose),
  // accumulated covariances M_v and the tree's parents and depths, in BFS
  // order (parents first).
  std::vector<Group> poses(num_vertices);
  Matrices m(num_vertices, Matrix::Zero());
  std::vector<int> parent(num_vertices, -1), depth(num_vertices, 0);
  std::vector<char> is_tree_edge(num_edges, 0);
  const int root = index_of(tree.root_id);
  parent[root] = root;
  for (const SpanningTree::TreeEdge& edge : tree.edges) {
    const int p = index_of(edge.parent_id);
    const int c = index_of(edge.child_id);
    const Group z = Traits::Measurement(constraints[edge.constraint]);
    poses[c] = poses[p] * (edge.forward ? z : z.Inverse());
    const Matrix ad = poses[edge.forward ? c : p].Adjoint();
    m[c] = m[p] + ad * covariances[edge.constraint] * ad.transpose();
    parent[c] = p;
    depth[c] = depth[p] + 1;
    is_tree_edge[edge.constraint] = 1;
  }

  // Binary lifting for the lowest common ancestor.
  int levels = 1;
  while ((1 << levels) < num_vertices) ++levels;
  std::vector<std::vector<int>> up(levels, parent);
  for (int l = 1; l < levels; ++l) {
    for (int v = 0; v < num_vertices; ++v) up[l][v] = up[l - 1][up[l - 1][v]];
  }
  auto lca = [&](int a, int b) {
    if (depth[a] < depth[b]) std::swap(a, b);
    for (int l = levels - 1; l >= 0; --l) {
      if (depth[a] - (1 << l) >= depth[b]) a = up[l][a];
    }
    if (a == b) return a;
    for (int l = levels - 1; l >= 0; --l) {
      if (up[l][a] != up[l][b]) {
        a = up[l][a];
        b = up[l][b];
      }
    }
    return parent[a];
  };

  chi_squares->assign(num_edges, 0.0);
  if (spreads != nullptr) spreads->assign(num_edges, 0.0);
  for (int k = 0; k < num_edges; ++k) {
    if (is_tree_edge[k]) continue;
    const int a = index_of(constraints[k].id_begin);
    const int b = index_of(constraints[k].id_end);
    const Matrix v = m[a] + m[b] - 2.0 * m[lca(a, b)];
    const Group inverse_b = poses[b].Inverse();
    const Matrix ad = inverse_b.Adjoint();
    const Matrix prediction_covariance = ad * v * ad.transpose();
    (*chi_squares)[k] = InnovationChiSquare(
        Traits::Measurement(constraints[k]), covariances[k],
        poses[a].Inverse() * poses[b], prediction_covariance);
    if (spreads != nullptr) {
      (*spreads)[k] = PredictionSpread(covariances[k], prediction_covariance);
    }
  }
  return true;
}

}  // namespace

bool OdometryCycleChiSquares(const VectorOfConstraints& constraints,
                             const SpanningTree& tree,
                             std::vector<double>* chi_squares,
                             std::string* error, std::vector<double>* spreads) {
  return ChiSquares<CycleTraits3d>(constraints, tree, chi_squares, error,
                                   spreads);
}

bool OdometryCycleChiSquares(const VectorOfConstraints2d& constraints,
                             const SpanningTree& tree,
                             std::vector<double>* chi_squares,
                             std::string* error, std::vector<double>* spreads) {
  return ChiSquares<CycleTraits2d>(constraints, tree, chi_squares, error,
                                   spreads);
}

}  // namespace cbpgo
