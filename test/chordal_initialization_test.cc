#include "cbpgo/chordal_initialization.h"

#include <cstdio>
#include <string>
#include <type_traits>

#include "cbpgo/geometry/conversions.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/random_pose_graph.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

using testing::MaxRotationError;
using testing::MaxTranslationError;
using testing::RandomGraphOptions;
using testing::RandomPoseGraph;

template <typename Poses, typename Constraints>
Poses Chordal(const Constraints& constraints,
              const typename Poses::mapped_type& anchor) {
  const SpanningTree tree = BuildSpanningTree(constraints);
  Poses poses;
  std::string error;
  EXPECT_TRUE(ChordalInitialization(constraints, tree, anchor, &poses, &error))
      << error;
  EXPECT_EQ(poses.size(), tree.vertex_ids.size());
  return poses;
}

TEST(ChordalInitialization, NoiseFree3dGivesTheTruth) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    RandomGraphOptions options;
    options.seed = seed;
    options.turn = 1.0;  // rotations far from identity, up to ~pi
    MapOfPoses truth;
    VectorOfConstraints constraints;
    RandomPoseGraph(options, &truth, &constraints);
    const MapOfPoses poses = Chordal<MapOfPoses>(constraints, truth.at(0));
    EXPECT_LT(MaxRotationError(poses, truth), 1e-9);
    EXPECT_LT(MaxTranslationError(poses, truth), 1e-8);
    EXPECT_LT(Objective(poses, constraints), 1e-14);
  }
}

TEST(ChordalInitialization, NoiseFree2dGivesTheTruth) {
  for (unsigned seed = 1; seed <= 5; ++seed) {
    RandomGraphOptions options;
    options.seed = seed;
    options.turn = 1.0;
    MapOfPoses2d truth;
    VectorOfConstraints2d constraints;
    RandomPoseGraph(options, &truth, &constraints);
    const MapOfPoses2d poses =
        Chordal<MapOfPoses2d>(constraints, truth.at(0));
    EXPECT_LT(MaxRotationError(poses, truth), 1e-9);
    EXPECT_LT(MaxTranslationError(poses, truth), 1e-8);
    EXPECT_LT(Objective(poses, constraints), 1e-14);
  }
}

TEST(ChordalInitialization, AnchorKeepsItsPose) {
  RandomGraphOptions options;
  MapOfPoses truth;
  VectorOfConstraints constraints;
  RandomPoseGraph(options, &truth, &constraints);
  Pose3d anchor;
  anchor.p = Eigen::Vector3d(1e4, -2e4, 3.0);  // large translation
  anchor.q = Eigen::Quaterniond(Eigen::AngleAxisd(
      3.14159, Eigen::Vector3d(1, 2, 3).normalized()));  // near pi
  const MapOfPoses poses = Chordal<MapOfPoses>(constraints, anchor);
  EXPECT_EQ(poses.at(0).p, anchor.p);
  EXPECT_EQ(poses.at(0).q.coeffs(), anchor.q.coeffs());
  // Noise-free: the truth moved rigidly onto the anchor.
  const SE3<double> shift = ToSE3(anchor) * ToSE3(truth.at(0)).Inverse();
  MapOfPoses moved;
  for (const auto& [id, pose] : truth) {
    moved[id] = ToPose3d(shift * ToSE3(pose));
  }
  EXPECT_LT(MaxRotationError(poses, moved), 1e-9);
  EXPECT_LT(MaxTranslationError(poses, moved), 1e-6);
}

// With noise: rotations close to the truth, and the translations exactly
// optimal for the chordal rotations (the gradient of f in the translations
// vanishes, so no coordinate move lowers f).
template <typename Poses, typename Constraints>
void CheckNoisy(const Poses& truth, const Constraints& constraints,
                double max_rotation_error) {
  Poses poses = Chordal<Poses>(constraints, truth.at(0));
  EXPECT_LT(MaxRotationError(poses, truth), max_rotation_error);
  const double f = Objective(poses, constraints);
  const double h = 1e-4;
  for (int id = 1; id < static_cast<int>(poses.size()); id += 7) {
    for (int axis = 0; axis < 2; ++axis) {
      double derivative;
      double curvature;
      Poses moved = poses;
      auto shift = [&](double delta) {
        if constexpr (std::is_same_v<Poses, MapOfPoses>) {
          moved[id].p(axis) = poses.at(id).p(axis) + delta;
        } else {
          (axis == 0 ? moved[id].x : moved[id].y) =
              (axis == 0 ? poses.at(id).x : poses.at(id).y) + delta;
        }
        return Objective(moved, constraints);
      };
      const double plus = shift(h);
      const double minus = shift(-h);
      derivative = (plus - minus) / (2 * h);
      curvature = (plus - 2 * f + minus) / (h * h);
      EXPECT_LT(std::abs(derivative), 1e-4 * std::max(1.0, curvature))
          << "vertex " << id << " axis " << axis;
    }
  }
}

TEST(ChordalInitialization, Noisy3dRotationsCloseAndTranslationsOptimal) {
  RandomGraphOptions options;
  options.num_poses = 60;
  options.num_loop_closures = 30;
  options.translation_noise = 0.05;
  options.rotation_noise = 0.01;
  MapOfPoses truth;
  VectorOfConstraints constraints;
  RandomPoseGraph(options, &truth, &constraints);
  CheckNoisy(truth, constraints, 0.1);
}

TEST(ChordalInitialization, Noisy2dRotationsCloseAndTranslationsOptimal) {
  RandomGraphOptions options;
  options.num_poses = 60;
  options.num_loop_closures = 30;
  options.translation_noise = 0.05;
  options.rotation_noise = 0.01;
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  RandomPoseGraph(options, &truth, &constraints);
  CheckNoisy(truth, constraints, 0.1);
}

TEST(ChordalInitialization, SingleEdge) {
  VectorOfConstraints2d constraints(1);
  constraints[0].id_begin = 5;
  constraints[0].id_end = 3;
  constraints[0].x = 1.0;
  constraints[0].yaw_radians = 3.0;
  const MapOfPoses2d poses = Chordal<MapOfPoses2d>(constraints, Pose2d());
  EXPECT_NEAR(Objective(poses, constraints), 0.0, 1e-20);
}

// Every dataset: a finite starting point at or above f*, and (rotations from a
// global relaxation, not a chain) never worse than composing the odometry.
template <typename Graph>
void CheckDataset(const std::string& name, double f_star) {
  Graph graph;
  std::string error;
  bool ok;
  if constexpr (std::is_same_v<Graph, PoseGraph3d>) {
    ok = ReadPoseGraph3d(testing::DatasetPath(name), &graph, &error);
  } else {
    ok = ReadPoseGraph2d(testing::DatasetPath(name), &graph, &error);
  }
  ASSERT_TRUE(ok) << error;
  const SpanningTree tree = BuildSpanningTree(graph.constraints);
  decltype(graph.poses) chordal, odometry;
  typename decltype(graph.poses)::mapped_type anchor;
  ASSERT_TRUE(
      ChordalInitialization(graph.constraints, tree, anchor, &chordal, &error))
      << error;
  ComposeAlongTree(tree, Measurements(graph.constraints), anchor, &odometry);
  const double f_chordal = Objective(chordal, graph.constraints);
  const double f_odometry = Objective(odometry, graph.constraints);
  std::printf("%s: f chordal %.6f, odometry %.6f, f* %.6f\n", name.c_str(),
              f_chordal, f_odometry, f_star);
  EXPECT_GE(f_chordal, f_star * (1 - 1e-6));
  EXPECT_LE(f_chordal, f_odometry);
}

#define CBPGO_CHORDAL_DATASET(test, file, type, f_star) \
  TEST(ChordalInitializationDataset, test) {            \
    CBPGO_REQUIRE_DATASET(file);                        \
    CheckDataset<type>(file, f_star);                   \
  }

CBPGO_CHORDAL_DATASET(MIT, "MIT.g2o", PoseGraph2d, 41.20694705)
CBPGO_CHORDAL_DATASET(Intel, "intel.g2o", PoseGraph2d, 45.00423309)
CBPGO_CHORDAL_DATASET(Kitti00, "kitti_00.g2o", PoseGraph2d, 98.32213823)
CBPGO_CHORDAL_DATASET(Manhattan, "manhattan.g2o", PoseGraph2d, 3549.041070)
CBPGO_CHORDAL_DATASET(City10000, "city10000.g2o", PoseGraph2d, 511.98750)
CBPGO_CHORDAL_DATASET(TinyGrid3D, "tinyGrid3D.g2o", PoseGraph3d,
                      18.62781893)
CBPGO_CHORDAL_DATASET(SmallGrid3D, "smallGrid3D.g2o", PoseGraph3d,
                      1035.850665)
CBPGO_CHORDAL_DATASET(Sphere2500, "sphere2500.g2o", PoseGraph3d,
                      1351.401926)
CBPGO_CHORDAL_DATASET(Torus3D, "torus3D.g2o", PoseGraph3d, 24235.27376)

}  // namespace
}  // namespace cbpgo
