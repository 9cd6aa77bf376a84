#include "cbpgo/rotation_noise_estimate.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "cbpgo/geometry/se2.h"
#include "cbpgo/spanning_tree.h"

namespace cbpgo {
namespace {

// Medians of chi2(1) and chi2(3).
constexpr double kMedianChiSquare1 = 0.454936423119572;
constexpr double kMedianChiSquare3 = 2.365973884375338;

// |Log| of the rotation of Z^-1 T_a^-1 T_b: the cycle's closure error.
double ClosureAngle(const Constraint2d& z, const Pose2d& a, const Pose2d& b) {
  return std::abs(WrapAngle(b.yaw_radians - a.yaw_radians - z.yaw_radians));
}
double ClosureAngle(const Constraint3d& z, const Pose3d& a, const Pose3d& b) {
  const Eigen::Quaterniond e = z.t_be.q.conjugate() * a.q.conjugate() * b.q;
  return 2.0 * std::atan2(e.vec().norm(), std::abs(e.w()));
}

template <typename Constraints, typename Poses>
RotationNoiseEstimate Estimate(const Constraints& constraints,
                               double median_chi_square) {
  RotationNoiseEstimate estimate;
  const SpanningTree tree = BuildSpanningTree(constraints);
  if (tree.vertex_ids.empty()) return estimate;
  Poses poses;
  ComposeAlongTree(tree, Measurements(constraints),
                   typename Poses::mapped_type(), &poses);
  // Parent and depth of every vertex of the root's component (BFS order:
  // parents come first), by tree.IndexOf (depth -1: not in it).
  // Vectors, not a hash map: the walks below take O(depth) steps each,
  // thousands on an odometry chain.
  const size_t num_vertices = tree.vertex_ids.size();
  std::vector<int> parent(num_vertices, -1), depth(num_vertices, -1);
  const int root = tree.IndexOf(tree.root_id);
  parent[root] = root;
  depth[root] = 0;
  std::vector<bool> in_tree(constraints.size(), false);
  for (const SpanningTree::TreeEdge& edge : tree.edges) {
    const int child = tree.IndexOf(edge.child_id);
    parent[child] = tree.IndexOf(edge.parent_id);
    depth[child] = depth[parent[child]] + 1;
    in_tree[edge.constraint] = true;
  }
  std::vector<int> loop_closures;
  for (size_t k = 0; k < constraints.size(); ++k) {
    if (!in_tree[k] && depth[tree.IndexOf(constraints[k].id_begin)] >= 0 &&
        depth[tree.IndexOf(constraints[k].id_end)] >= 0) {
      loop_closures.push_back(static_cast<int>(k));
    }
  }
  if (loop_closures.empty()) return estimate;
  const size_t count = std::min<size_t>(loop_closures.size(),
                                        kRotationNoiseMaxCycles);
  std::vector<double> normalized;  // theta^2 / L
  std::vector<double> lengths;
  for (size_t s = 0; s < count; ++s) {
    const auto& z = constraints[loop_closures[s * loop_closures.size() / count]];
    // L = the tree path between the ends (walked up to their common
    // ancestor) plus the loop closure itself.
    int a = tree.IndexOf(z.id_begin), b = tree.IndexOf(z.id_end), length = 1;
    while (a != b) {
      if (depth[a] >= depth[b]) {
        a = parent[a];
      } else {
        b = parent[b];
      }
      ++length;
    }
    const double theta =
        ClosureAngle(z, poses.at(z.id_begin), poses.at(z.id_end));
    normalized.push_back(theta * theta / length);
    lengths.push_back(length);
  }
  const auto median = [](std::vector<double>* values) {
    auto middle = values->begin() + values->size() / 2;
    std::nth_element(values->begin(), middle, values->end());
    return *middle;
  };
  estimate.num_cycles = static_cast<int>(count);
  estimate.median_cycle_length = median(&lengths);
  estimate.sigma = std::sqrt(median(&normalized) / median_chi_square);
  return estimate;
}

}  // namespace

RotationNoiseEstimate EstimateRotationNoise(
    const VectorOfConstraints& constraints) {
  return Estimate<VectorOfConstraints, MapOfPoses>(constraints,
                                                   kMedianChiSquare3);
}

RotationNoiseEstimate EstimateRotationNoise(
    const VectorOfConstraints2d& constraints) {
  return Estimate<VectorOfConstraints2d, MapOfPoses2d>(constraints,
                                                       kMedianChiSquare1);
}

}  // namespace cbpgo
