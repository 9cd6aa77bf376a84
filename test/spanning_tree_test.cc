#include "cbpgo/spanning_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

using Edges = std::vector<std::pair<int, int>>;

// Component sizes by brute force (repeated BFS over the whole multigraph).
std::vector<int> BruteForceComponentSizes(const Edges& edges,
                                          const std::set<int>& vertices,
                                          int root, int* root_size) {
  std::map<int, std::vector<int>> adjacency;
  for (const auto& [a, b] : edges) {
    adjacency[a].push_back(b);
    adjacency[b].push_back(a);
  }
  std::set<int> seen;
  std::vector<int> sizes;
  for (const int start : vertices) {
    if (seen.count(start)) continue;
    std::vector<int> stack = {start};
    seen.insert(start);
    int size = 0;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      ++size;
      for (const int w : adjacency[v]) {
        if (seen.insert(w).second) stack.push_back(w);
      }
    }
    if (start == root) *root_size = size;
    sizes.push_back(size);
  }
  std::sort(sizes.rbegin(), sizes.rend());
  return sizes;
}

// Checks every documented invariant of `tree` built from (edges, extra).
void ExpectTreeInvariants(const SpanningTree& tree, const Edges& edges,
                          const std::vector<int>& extra = {}) {
  std::set<int> vertices(extra.begin(), extra.end());
  for (const auto& [a, b] : edges) {
    vertices.insert(a);
    vertices.insert(b);
  }
  ASSERT_EQ(tree.vertex_ids,
            std::vector<int>(vertices.begin(), vertices.end()));
  if (vertices.empty()) {
    EXPECT_EQ(tree.root_id, -1);
    EXPECT_TRUE(tree.edges.empty());
    EXPECT_TRUE(tree.component_sizes.empty());
    return;
  }
  EXPECT_EQ(tree.root_id, *vertices.begin());
  // BFS order: the parent is reached before, the child is new (acyclic).
  std::set<int> reached = {tree.root_id};
  std::set<int> used;
  for (const SpanningTree::TreeEdge& edge : tree.edges) {
    ASSERT_GE(edge.constraint, 0);
    ASSERT_LT(edge.constraint, static_cast<int>(edges.size()));
    EXPECT_TRUE(used.insert(edge.constraint).second);
    const auto& [a, b] = edges[edge.constraint];
    EXPECT_EQ(edge.forward, edge.parent_id == a);
    EXPECT_EQ(edge.forward ? b : a, edge.child_id);
    EXPECT_EQ(edge.forward ? a : b, edge.parent_id);
    EXPECT_TRUE(reached.count(edge.parent_id)) << "parent after child";
    EXPECT_TRUE(reached.insert(edge.child_id).second) << "cycle in the tree";
  }
  int root_size = 0;
  EXPECT_EQ(
      tree.component_sizes,
      BruteForceComponentSizes(edges, vertices, tree.root_id, &root_size));
  // Spanning: the tree reaches the whole component of the root.
  EXPECT_EQ(static_cast<int>(reached.size()), root_size);
  EXPECT_EQ(tree.edges.size() + 1, reached.size());
  EXPECT_EQ(tree.IsConnected(), root_size == static_cast<int>(vertices.size()));
}

std::set<int> TreeConstraints(const SpanningTree& tree) {
  std::set<int> result;
  for (const auto& edge : tree.edges) result.insert(edge.constraint);
  return result;
}

TEST(SpanningTree, PrefersOdometryOverEarlierLoopClosures) {
  // Loop closures first in the input; the chain 0-1-2-3-4 must still win.
  const Edges edges = {{0, 4}, {1, 3}, {0, 2}, {0, 1}, {1, 2}, {2, 3}, {3, 4}};
  const SpanningTree tree = BuildSpanningTree(edges);
  ExpectTreeInvariants(tree, edges);
  EXPECT_EQ(TreeConstraints(tree), (std::set<int>{3, 4, 5, 6}));
  EXPECT_TRUE(tree.IsConnected());
}

TEST(SpanningTree, ReversedEdgesAreBackwardTreeEdges) {
  const Edges edges = {{1, 0}, {2, 1}, {0, 2}};
  const SpanningTree tree = BuildSpanningTree(edges);
  ExpectTreeInvariants(tree, edges);
  ASSERT_EQ(tree.edges.size(), 2u);
  EXPECT_EQ(tree.edges[0].constraint, 0);
  EXPECT_EQ(tree.edges[0].parent_id, 0);
  EXPECT_EQ(tree.edges[0].child_id, 1);
  EXPECT_FALSE(tree.edges[0].forward);
  EXPECT_EQ(tree.edges[1].constraint, 1);
  EXPECT_FALSE(tree.edges[1].forward);
}

TEST(SpanningTree, BridgesMissingOdometryWithLoopClosures) {
  // 0-1, 2-3 and 5-6 exist; 1-2, 3-4 and 4-5 are missing.
  const Edges edges = {{0, 1}, {2, 3}, {5, 6}, {6, 4}, {0, 3}, {1, 2 + 4}};
  const SpanningTree tree = BuildSpanningTree(edges);
  ExpectTreeInvariants(tree, edges);
  EXPECT_TRUE(tree.IsConnected());
  EXPECT_EQ(tree.edges.size(), 6u);
  const std::set<int> used = TreeConstraints(tree);
  EXPECT_TRUE(used.count(0) && used.count(1) && used.count(2));
}

TEST(SpanningTree, ParallelEdgesAndSelfLoopsEnterAtMostOnce) {
  const Edges edges = {{0, 1}, {1, 0}, {0, 1}, {1, 1}, {1, 2}, {2, 1}};
  const SpanningTree tree = BuildSpanningTree(edges);
  ExpectTreeInvariants(tree, edges);
  EXPECT_EQ(TreeConstraints(tree), (std::set<int>{0, 4}));
}

TEST(SpanningTree, DisconnectedInputAndExtraVertices) {
  // Components {3, 4, 5}, {10, 11}, {7} (extra) and {20} (extra).
  const Edges edges = {{10, 11}, {4, 5}, {3, 4}};
  const std::vector<int> extra = {20, 7, 3};
  const SpanningTree tree = BuildSpanningTree(edges, extra);
  ExpectTreeInvariants(tree, edges, extra);
  EXPECT_EQ(tree.root_id, 3);
  EXPECT_EQ(tree.component_sizes, (std::vector<int>{3, 2, 1, 1}));
  EXPECT_FALSE(tree.IsConnected());
  EXPECT_EQ(tree.edges.size(), 2u);
  EXPECT_EQ(tree.vertex_ids, (std::vector<int>{3, 4, 5, 7, 10, 11, 20}));
}

TEST(SpanningTree, IndexOfIsThePositionInVertexIds) {
  const SpanningTree tree = BuildSpanningTree(Edges{{10, 11}, {4, 5}}, {20, 7});
  for (size_t i = 0; i < tree.vertex_ids.size(); ++i) {
    EXPECT_EQ(tree.IndexOf(tree.vertex_ids[i]), static_cast<int>(i));
  }
  EXPECT_DEATH(tree.IndexOf(6), "vertex 6 not in the tree");
}

TEST(SpanningTree, RootIsSmallestIdEvenIfIsolated) {
  const Edges edges = {{5, 6}};
  const SpanningTree tree = BuildSpanningTree(edges, {2});
  ExpectTreeInvariants(tree, edges, {2});
  EXPECT_EQ(tree.root_id, 2);
  EXPECT_TRUE(tree.edges.empty());
  EXPECT_EQ(tree.component_sizes, (std::vector<int>{2, 1}));
}

TEST(SpanningTree, Empty) {
  const SpanningTree tree = BuildSpanningTree(Edges{});
  ExpectTreeInvariants(tree, {});
}

TEST(SpanningTree, RandomMultigraphsSatisfyInvariantsAndPreferOdometry) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 300; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 30);
    const int m = static_cast<int>(rng() % (2 * n + 1));
    // Sparse, shuffled ids; some random odometry-like pairs.
    std::vector<int> ids(n);
    for (int i = 0; i < n; ++i) ids[i] = 3 * i + static_cast<int>(rng() % 2);
    Edges edges;
    for (int k = 0; k < m; ++k) {
      if (rng() % 3 == 0) {
        const int a = static_cast<int>(rng() % (3 * n));
        edges.emplace_back(a, rng() % 2 ? a + 1 : a - 1 + (a == 0) * 2);
      } else {
        edges.emplace_back(ids[rng() % n], ids[rng() % n]);
      }
    }
    std::vector<int> extra;
    if (rng() % 2) extra.push_back(ids[rng() % n]);
    const SpanningTree tree = BuildSpanningTree(edges, extra);
    SCOPED_TRACE(trial);
    ExpectTreeInvariants(tree, edges, extra);
    // Odometry edges form a forest up to parallels; each first occurrence
    // joins two components when its turn comes, so it is in the tree if its
    // component is the root's.
    std::set<std::pair<int, int>> seen_odometry;
    std::set<int> in_tree = TreeConstraints(tree);
    std::set<int> reached = {tree.root_id};
    for (const auto& e : tree.edges) reached.insert(e.child_id);
    for (int k = 0; k < m; ++k) {
      const auto [a, b] = edges[k];
      if (std::abs(a - b) != 1) continue;
      const auto key = std::minmax(a, b);
      if (!seen_odometry.insert(key).second) continue;
      if (reached.count(a)) {
        EXPECT_TRUE(in_tree.count(k)) << a << "-" << b;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Composition.

Eigen::Quaterniond RandomQuaternion(std::mt19937_64* rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(*rng), normal(*rng), normal(*rng), normal(*rng));
  return q.normalized();
}

Pose3d Between(const Pose3d& a, const Pose3d& b) {
  Pose3d z;
  z.q = (a.q.conjugate() * b.q).normalized();
  z.p = a.q.conjugate() * (b.p - a.p);
  return z;
}

// Negative ids are vertices like any: a root below zero (the incremental
// solver's ground is INT_MIN) still composes every pose. It once meant "no
// vertex", and the robust pipeline then found no pose to start from.
TEST(ComposeAlongTree, NegativeIdsAreVertices) {
  VectorOfConstraints2d constraints;
  for (const auto& [a, b] : Edges{{std::numeric_limits<int>::min(), -3},
                                  {-3, -2},
                                  {-2, 0},
                                  {0, 4}}) {
    Constraint2d c;
    c.id_begin = a;
    c.id_end = b;
    c.x = 1.0;
    constraints.push_back(c);
  }
  const SpanningTree tree = BuildSpanningTree(constraints);
  EXPECT_EQ(tree.root_id, std::numeric_limits<int>::min());
  MapOfPoses2d poses;
  ComposeAlongTree(tree, Measurements(constraints), Pose2d(), &poses);
  ASSERT_EQ(poses.size(), 5u);
  EXPECT_DOUBLE_EQ(poses.at(4).x, 4.0);
}

TEST(ComposeAlongTree, NoiseFreeMeasurementsReproduceTruth3d) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int n = 60;
  MapOfPoses truth;
  for (int i = 0; i < n; ++i) {
    Pose3d pose;
    const double scale = i % 7 == 0 ? 1e6 : 10.0;  // large translations
    pose.p = scale * Eigen::Vector3d(uniform(rng), uniform(rng), uniform(rng));
    if (i % 5 == 1) {
      // Rotation by (nearly) pi about a random axis.
      const Eigen::Vector3d axis = RandomQuaternion(&rng).vec().normalized();
      pose.q = Eigen::AngleAxisd(M_PI - 1e-9 * (i % 2), axis);
    } else if (i % 5 == 2) {
      pose.q = Eigen::AngleAxisd(1e-8, Eigen::Vector3d::UnitY());
    } else {
      pose.q = RandomQuaternion(&rng);
    }
    truth[2 * i + 1] = pose;  // ids 1, 3, 5, ...: no odometry at all
  }
  VectorOfConstraints constraints;
  for (int k = 0; k < 3 * n; ++k) {
    const int i = 2 * static_cast<int>(rng() % n) + 1;
    const int j =
        k < n - 1 ? 2 * (k + 1) + 1 : 2 * static_cast<int>(rng() % n) + 1;
    const int begin = k < n - 1 ? 2 * k + 1 : i;
    if (begin == j) continue;
    Constraint3d c;
    // Half of the edges reversed.
    c.id_begin = rng() % 2 ? begin : j;
    c.id_end = c.id_begin == begin ? j : begin;
    c.t_be = Between(truth.at(c.id_begin), truth.at(c.id_end));
    constraints.push_back(c);
  }
  const SpanningTree tree = BuildSpanningTree(constraints);
  ASSERT_TRUE(tree.IsConnected());
  ASSERT_EQ(tree.edges.size(), static_cast<size_t>(n - 1));
  MapOfPoses poses;
  poses[1000] = Pose3d();  // an unrelated entry is left alone
  ComposeAlongTree(tree, Measurements(constraints), truth.at(tree.root_id),
                   &poses);
  ASSERT_EQ(poses.size(), truth.size() + 1);
  for (const auto& [id, expected] : truth) {
    const Pose3d& actual = poses.at(id);
    EXPECT_LT((actual.p - expected.p).norm(), 1e-8 * (1 + expected.p.norm()))
        << id;
    EXPECT_NEAR(std::abs(actual.q.dot(expected.q)), 1.0, 1e-12) << id;
    EXPECT_NEAR(actual.q.norm(), 1.0, 1e-15);
  }
}

double AngleDifference(double a, double b) {
  return std::remainder(a - b, 2.0 * M_PI);
}

TEST(ComposeAlongTree, NoiseFreeMeasurementsReproduceTruth2d) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  const int n = 80;
  MapOfPoses2d truth;
  for (int i = 0; i < n; ++i) {
    const double scale = i % 9 == 0 ? 1e6 : 5.0;
    Pose2d pose;
    pose.x = scale * uniform(rng);
    pose.y = scale * uniform(rng);
    pose.yaw_radians =
        i % 4 == 0 ? M_PI - 1e-12 : (i % 4 == 1 ? 1e-8 : 3 * uniform(rng));
    truth[i] = pose;
  }
  VectorOfConstraints2d constraints;
  auto add = [&](int a, int b) {
    const Pose2d& ta = truth.at(a);
    const Pose2d& tb = truth.at(b);
    const double c = std::cos(ta.yaw_radians), s = std::sin(ta.yaw_radians);
    Constraint2d z;
    z.id_begin = a;
    z.id_end = b;
    z.x = c * (tb.x - ta.x) + s * (tb.y - ta.y);
    z.y = -s * (tb.x - ta.x) + c * (tb.y - ta.y);
    z.yaw_radians = AngleDifference(tb.yaw_radians, ta.yaw_radians);
    constraints.push_back(z);
  };
  for (int i = 0; i + 1 < n; ++i) {
    if (i % 10 == 4) continue;  // broken odometry
    if (i % 3 == 0)
      add(i + 1, i);
    else
      add(i, i + 1);
  }
  for (int k = 0; k < n; ++k) {
    const int a = static_cast<int>(rng() % n), b = static_cast<int>(rng() % n);
    if (a != b) add(a, b);
  }
  for (int i = 4; i + 1 < n; i += 10) add(i, i + 1 + (i + 2 < n));
  const SpanningTree tree = BuildSpanningTree(constraints);
  ASSERT_TRUE(tree.IsConnected());
  MapOfPoses2d poses;
  ComposeAlongTree(tree, Measurements(constraints), truth.at(0), &poses);
  ASSERT_EQ(poses.size(), truth.size());
  for (const auto& [id, expected] : truth) {
    const Pose2d& actual = poses.at(id);
    const double tolerance = 1e-8 * (1 + std::hypot(expected.x, expected.y));
    EXPECT_NEAR(actual.x, expected.x, tolerance) << id;
    EXPECT_NEAR(actual.y, expected.y, tolerance) << id;
    EXPECT_NEAR(AngleDifference(actual.yaw_radians, expected.yaw_radians), 0.0,
                1e-10)
        << id;
    EXPECT_GT(actual.yaw_radians, -M_PI);
    EXPECT_LE(actual.yaw_radians, M_PI);
  }
}

TEST(ComposeAlongTree, OnlyTheRootComponentIsWritten) {
  VectorOfConstraints2d constraints(2);
  constraints[0].id_begin = 0;
  constraints[0].id_end = 1;
  constraints[0].x = 1.0;
  constraints[1].id_begin = 5;
  constraints[1].id_end = 6;
  const SpanningTree tree = BuildSpanningTree(constraints);
  MapOfPoses2d poses;
  Pose2d root;
  root.yaw_radians = M_PI / 2;
  ComposeAlongTree(tree, Measurements(constraints), root, &poses);
  ASSERT_EQ(poses.size(), 2u);
  EXPECT_NEAR(poses.at(1).x, 0.0, 1e-15);
  EXPECT_NEAR(poses.at(1).y, 1.0, 1e-15);
}

TEST(SpanningTree, DatasetsAreConnectedAndTreesUseTheOdometry) {
  for (const char* name : {"MIT.g2o", "kitti_00.g2o", "manhattan.g2o",
                           "city10000.g2o", "sphere2500.g2o", "torus3D.g2o"}) {
    SCOPED_TRACE(name);
    CBPGO_REQUIRE_DATASET(name);
    PoseGraphFile file;
    std::string error;
    ASSERT_TRUE(ReadPoseGraphFile(testing::DatasetPath(name), &file, &error))
        << error;
    const Edges edges = EdgeEndpoints(file);
    const SpanningTree tree = BuildSpanningTree(edges);
    ExpectTreeInvariants(tree, edges);
    EXPECT_TRUE(tree.IsConnected());
    int odometry = 0;
    for (const auto& e : tree.edges) {
      odometry += std::abs(e.parent_id - e.child_id) == 1;
    }
    // These files have the full chain i -> i+1.
    EXPECT_EQ(odometry + 1, static_cast<int>(tree.vertex_ids.size()));
  }
}

}  // namespace
}  // namespace cbpgo
