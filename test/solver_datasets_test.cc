// cbpgo::Solve on the standard g2o benchmarks against the reference optima of
// ../shared/datasets/REFERENCE.md (measured with independent tools).

#include <string>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

struct Dataset {
  const char* file;
  int dimension;
  int vertices;
  int edges;
  double f_star;
  // VB from odometry stops in a local minimum here (REFERENCE.md).
  bool vb_local_minimum;
};

const Dataset kDatasets[] = {
    {"MIT.g2o", 2, 808, 827, 41.20694705, true},
    {"intel.g2o", 2, 1728, 2512, 45.00423309, false},
    {"kitti_00.g2o", 2, 4541, 4677, 98.32213823, false},
    {"manhattan.g2o", 2, 3500, 5453, 3549.041070, false},
    {"city10000.g2o", 2, 10000, 20687, 511.98750, false},
    {"tinyGrid3D.g2o", 3, 9, 11, 18.62781893, false},
    {"smallGrid3D.g2o", 3, 125, 297, 1035.850665, false},
    {"sphere2500.g2o", 3, 2500, 4949, 1351.401926, false},
    {"torus3D.g2o", 3, 5000, 9048, 24235.27376, true},
};

// Names the dataset in test output instead of dumping its bytes.
void PrintTo(const Dataset& dataset, std::ostream* out) { *out << dataset.file; }

class SolverDatasetTest
    : public ::testing::TestWithParam<std::tuple<Dataset, Method>> {};

TEST_P(SolverDatasetTest, ReachesTheReferenceOptimum) {
  const auto& [dataset, method] = GetParam();
  CBPGO_REQUIRE_DATASET(dataset.file);
  const std::string path = testing::DatasetPath(dataset.file);
  SolverOptions options;
  options.method = method;
  SolverSummary summary;
  std::string error;
  double objective = 0.0;
  if (dataset.dimension == 2) {
    PoseGraph2d graph;
    ASSERT_TRUE(ReadPoseGraph2d(path, &graph, &error)) << error;
    MapOfPoses2d poses = graph.poses;
    ASSERT_TRUE(Solve(options, graph.constraints, &poses, &summary))
        << summary.message;
    objective = Objective(poses, graph.constraints);
  } else {
    PoseGraph3d graph;
    ASSERT_TRUE(ReadPoseGraph3d(path, &graph, &error)) << error;
    MapOfPoses poses = graph.poses;
    ASSERT_TRUE(Solve(options, graph.constraints, &poses, &summary))
        << summary.message;
    objective = Objective(poses, graph.constraints);
  }
  SCOPED_TRACE(summary.BriefReport());
  EXPECT_EQ(summary.num_vertices, dataset.vertices);
  EXPECT_EQ(summary.num_edges, dataset.edges);
  // The summary reports the shared objective of the returned poses.
  EXPECT_NEAR(summary.final_cost, objective, 1e-9 * objective);
  EXPECT_LE(summary.iterations, 50);
  RecordProperty("final_cost", std::to_string(summary.final_cost));
  RecordProperty("iterations", summary.iterations);
  if (method == Method::kVertexBased && dataset.vb_local_minimum) {
    // Recorded, not required: VB from odometry ends in a local minimum here.
    std::cout << "[ RECORD   ] VB from odometry on " << dataset.file
              << " ends at f = " << summary.final_cost << " after "
              << summary.iterations << " iterations (f* = " << dataset.f_star
              << ")" << std::endl;
    EXPECT_GE(summary.final_cost, dataset.f_star * (1 - 1e-4));
    return;
  }
  EXPECT_TRUE(summary.converged()) << summary.message;
  EXPECT_NEAR(summary.final_cost, dataset.f_star, 1e-4 * dataset.f_star);
}

std::string Name(
    const ::testing::TestParamInfo<std::tuple<Dataset, Method>>& info) {
  std::string name = std::string(MethodToString(std::get<1>(info.param))) +
                     "_" + std::get<0>(info.param).file;
  for (char& c : name) {
    if (!isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(
    Datasets, SolverDatasetTest,
    ::testing::Combine(::testing::ValuesIn(kDatasets),
                       ::testing::Values(Method::kVertexBased,
                                         Method::kCycleBasedMinimumBasis)),
    Name);

}  // namespace
}  // namespace cbpgo
