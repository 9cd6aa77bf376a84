#include "cbpgo/spanning_tree.h"

#include <algorithm>
#include <cstdlib>
#include <numeric>

#include "cbpgo/geometry/conversions.h"
#include "glog/logging.h"

namespace cbpgo {
namespace {

// Disjoint sets over vertex indices, with path halving and union by size.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n), size_(n, 1) {
    std::iota(parent_.begin(), parent_.end(), 0);
  }
  int Find(int v) {
    while (parent_[v] != v) {
      parent_[v] = parent_[parent_[v]];
      v = parent_[v];
    }
    return v;
  }
  // Returns false if a and b were already in one set.
  bool Union(int a, int b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    if (size_[a] < size_[b]) std::swap(a, b);
    parent_[b] = a;
    size_[a] += size_[b];
    return true;
  }
  int Size(int v) { return size_[Find(v)]; }

 private:
  std::vector<int> parent_;
  std::vector<int> size_;
};


SE3<double> ToLieGroup(const Pose3d& pose) { return ToSE3(pose); }
SE2<double> ToLieGroup(const Pose2d& pose) { return ToSE2(pose); }
Pose3d FromLieGroup(const SE3<double>& transform) {
  return ToPose3d(transform);
}
Pose2d FromLieGroup(const SE2<double>& transform) {
  return ToPose2d(transform);
}

template <typename Constraints>
std::vector<std::pair<int, int>> EndpointsOf(const Constraints& constraints) {
  std::vector<std::pair<int, int>> edges;
  edges.reserve(constraints.size());
  for (const auto& constraint : constraints) {
    edges.emplace_back(constraint.id_begin, constraint.id_end);
  }
  return edges;
}

}  // namespace

int64_t IdDistance(int a, int b) {
  return std::llabs(static_cast<long long>(a) - b);
}

bool IsOdometry(int id_begin, int id_end) {
  return IdDistance(id_begin, id_end) == 1;
}

std::vector<std::pair<int, int>> EdgeEndpoints(
    const VectorOfConstraints& constraints) {
  return EndpointsOf(constraints);
}

std::vector<std::pair<int, int>> EdgeEndpoints(
    const VectorOfConstraints2d& constraints) {
  return EndpointsOf(constraints);
}

int SpanningTree::IndexOf(int id) const {
  const auto it = std::lower_bound(vertex_ids.begin(), vertex_ids.end(), id);
  CHECK(it != vertex_ids.end() && *it == id) << "vertex " << id
                                             << " not in the tree";
  return static_cast<int>(it - vertex_ids.begin());
}

SpanningTree BuildSpanningTree(const std::vector<std::pair<int, int>>& edges,
                               const std::vector<int>& extra_vertex_ids) {
  SpanningTree tree;
  std::vector<int>& ids = tree.vertex_ids;
  ids = extra_vertex_ids;
  for (const auto& [a, b] : edges) {
    ids.push_back(a);
    ids.push_back(b);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  if (ids.empty()) return tree;
  const int n = static_cast<int>(ids.size());

  // Kruskal with odometry first: the odometry chain is the tree a SLAM front
  // end would compose, and its fundamental cycles stay local.
  struct Adjacent {
    int constraint;
    int neighbor;  // vertex index
  };
  std::vector<std::vector<Adjacent>> adjacency(n);
  DisjointSets sets(n);
  for (const bool odometry_pass : {true, false}) {
    for (size_t k = 0; k < edges.size(); ++k) {
      const bool odometry = IsOdometry(edges[k].first, edges[k].second);
      if (odometry != odometry_pass) continue;
      const int a = tree.IndexOf(edges[k].first);
      const int b = tree.IndexOf(edges[k].second);
      if (!sets.Union(a, b)) continue;
      adjacency[a].push_back({static_cast<int>(k), b});
      adjacency[b].push_back({static_cast<int>(k), a});
    }
  }

  for (int v = 0; v < n; ++v) {
    if (sets.Find(v) == v) tree.component_sizes.push_back(sets.Size(v));
  }
  std::sort(tree.component_sizes.begin(), tree.component_sizes.end(),
            std::greater<int>());

  // BFS from the smallest id orders the edges parent-before-child, so that
  // ComposeAlongTree is a single pass.
  tree.root_id = ids[0];
  std::vector<bool> visited(n, false);
  std::vector<int> queue = {0};
  visited[0] = true;
  for (size_t head = 0; head < queue.size(); ++head) {
    const int v = queue[head];
    for (const Adjacent& adjacent : adjacency[v]) {
      if (visited[adjacent.neighbor]) continue;
      visited[adjacent.neighbor] = true;
      queue.push_back(adjacent.neighbor);
      const int parent_id = ids[v];
      tree.edges.push_back({adjacent.constraint, parent_id,
                            ids[adjacent.neighbor],
                            edges[adjacent.constraint].first == parent_id});
    }
  }
  return tree;
}

SpanningTree BuildSpanningTree(const VectorOfConstraints& constraints) {
  return BuildSpanningTree(EdgeEndpoints(constraints));
}

SpanningTree BuildSpanningTree(const VectorOfConstraints2d& constraints) {
  return BuildSpanningTree(EdgeEndpoints(constraints));
}

namespace {

// One pass in BFS order: each parent is composed before its children.
template <typename Pose, typename Poses>
void Compose(const SpanningTree& tree, const std::vector<Pose>& relative_poses,
             const Pose& root_pose, Poses* poses) {
  CHECK(poses != nullptr);
  // No vertex (root_id is then -1; a negative id is a vertex like any).
  if (tree.vertex_ids.empty()) return;
  (*poses)[tree.root_id] = root_pose;
  for (const SpanningTree::TreeEdge& edge : tree.edges) {
    CHECK_GE(edge.constraint, 0);
    CHECK_LT(edge.constraint, static_cast<int>(relative_poses.size()));
    const auto z = ToLieGroup(relative_poses[edge.constraint]);
    const auto parent = ToLieGroup(poses->at(edge.parent_id));
    (*poses)[edge.child_id] =
        FromLieGroup(edge.forward ? parent * z : parent * z.Inverse());
  }
}

}  // namespace

void ComposeAlongTree(const SpanningTree& tree,
                      const std::vector<Pose3d>& relative_poses,
                      const Pose3d& root_pose, MapOfPoses* poses) {
  Compose(tree, relative_poses, root_pose, poses);
}

void ComposeAlongTree(const SpanningTree& tree,
                      const std::vector<Pose2d>& relative_poses,
                      const Pose2d& root_pose, MapOfPoses2d* poses) {
  Compose(tree, relative_poses, root_pose, poses);
}

std::vector<Pose3d> Measurements(const VectorOfConstraints& constraints) {
  std::vector<Pose3d> measurements;
  measurements.reserve(constraints.size());
  for (const Constraint3d& constraint : constraints) {
    measurements.push_back(constraint.t_be);
  }
  return measurements;
}

std::vector<Pose2d> Measurements(const VectorOfConstraints2d& constraints) {
  std::vector<Pose2d> measurements;
  measurements.reserve(constraints.size());
  for (const Constraint2d& constraint : constraints) {
    Pose2d z;
    z.x = constraint.x;
    z.y = constraint.y;
    z.yaw_radians = constraint.yaw_radians;
    measurements.push_back(z);
  }
  return measurements;
}

}  // namespace cbpgo
