// A spanning tree of a pose graph that prefers the odometry chain, and the
// poses composed along it.
//
// The tree gives the initial poses of files without VERTEX lines, the check
// that a graph is connected, and the map from relative poses (the variables of
// the cycle-based solver, Sec. V-C of the paper) back to absolute poses:
// composing the relative poses of the tree edges from a root pose gives every
// pose of the root's connected component.
//
// Construction is Kruskal-like with unit weights: first the odometry edges
// (|id_end - id_begin| == 1) in input order, then all other edges in input
// order; an edge enters the tree iff it joins two components. Nothing assumes
// that every edge i -> i+1 exists: a broken odometry chain is bridged by loop
// closures. Of parallel edges only the first can enter; self-loops never do.

#ifndef CBPGO_SPANNING_TREE_H_
#define CBPGO_SPANNING_TREE_H_

#include <cstdint>
#include <utility>
#include <vector>

#include "cbpgo/types.h"

namespace cbpgo {

// |a - b| of two vertex ids, in 64 bits: ids span int's range (the
// incremental solver's ground is INT_MIN).
int64_t IdDistance(int a, int b);
// The odometry rule above: IdDistance(id_begin, id_end) == 1.
bool IsOdometry(int id_begin, int id_end);

struct SpanningTree {
  struct TreeEdge {
    int constraint;  // index into the input edges / constraints
    int parent_id;
    int child_id;
    bool forward;  // true iff parent_id == id_begin of the constraint
  };

  // The smallest vertex id (negative ids are vertices too); -1 when there
  // are no vertices (vertex_ids empty: test that, not the id).
  int root_id = -1;
  // The tree of the root's connected component, in BFS order from the root:
  // every parent appears (as root or as a child) before its children. It has
  // component_sizes[k] - 1 edges where k is the root's component; when the
  // graph is connected, |V| - 1 edges spanning every vertex.
  std::vector<TreeEdge> edges;
  // All vertex ids, sorted ascending, without duplicates.
  std::vector<int> vertex_ids;
  // Vertex counts of the connected components, sorted descending; size() == 1
  // iff the graph is connected (empty when there are no vertices).
  std::vector<int> component_sizes;

  bool IsConnected() const { return component_sizes.size() == 1; }
  // The position of vertex `id` in vertex_ids (CHECKs that it is there): the
  // index the algorithms on a tree keep their per-vertex arrays by.
  int IndexOf(int id) const;
};

// (id_begin, id_end) of each constraint, in order: the `edges` of
// BuildSpanningTree, and the file-order edge list of the MCB tools.
std::vector<std::pair<int, int>> EdgeEndpoints(
    const VectorOfConstraints& constraints);
std::vector<std::pair<int, int>> EdgeEndpoints(
    const VectorOfConstraints2d& constraints);

// `edges[k]` = (id_begin, id_end) of constraint k. The vertices are the edge
// endpoints plus `extra_vertex_ids` (e.g. VERTEX lines without an edge).
SpanningTree BuildSpanningTree(const std::vector<std::pair<int, int>>& edges,
                               const std::vector<int>& extra_vertex_ids = {});
SpanningTree BuildSpanningTree(const VectorOfConstraints& constraints);
SpanningTree BuildSpanningTree(const VectorOfConstraints2d& constraints);

// Composes poses from `root_pose` (at tree.root_id) along the tree:
// T_child = T_parent * Z_k for a forward edge, T_parent * Z_k^-1 otherwise,
// where relative_poses[k] = Z_k is the relative pose of constraint k
// (id_begin -> id_end). Writes (overwrites) the pose of every vertex of the
// root's component into *poses; other entries are left as they are.
// The products are those of geometry/se2.h and se3.h: quaternions normalized
// after each product, 2D angles wrapped to (-pi, pi]. CHECKs that
// relative_poses covers every tree edge.
void ComposeAlongTree(const SpanningTree& tree,
                      const std::vector<Pose3d>& relative_poses,
                      const Pose3d& root_pose, MapOfPoses* poses);
void ComposeAlongTree(const SpanningTree& tree,
                      const std::vector<Pose2d>& relative_poses,
                      const Pose2d& root_pose, MapOfPoses2d* poses);

// The measured relative poses: Constraint3d::t_be, or (x, y, yaw_radians) of
// a Constraint2d, one per constraint, in order.
std::vector<Pose3d> Measurements(const VectorOfConstraints& constraints);
std::vector<Pose2d> Measurements(const VectorOfConstraints2d& constraints);

}  // namespace cbpgo

#endif  // CBPGO_SPANNING_TREE_H_
