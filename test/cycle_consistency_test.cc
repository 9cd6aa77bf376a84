#include "cbpgo/cycle_consistency.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <set>
#include <string>

#include "Eigen/Cholesky"
#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/chi_square.h"
#include "cbpgo/geometry/conversions.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/graph.h"
#include "cbpgo/simulation.h"
#include "cbpgo/spanning_tree.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "test/outliers.h"
#include "test/random_pose_graph.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

using ::testing::HasSubstr;

// Every report: one check per basis cycle (nu of them, each a cycle of the
// graph), flags consistent with the threshold, and a set cover of the flagged
// cycles by the suspects.
template <typename Constraints>
void ExpectWellFormed(const Constraints& constraints,
                      const CycleConsistencyReport& report) {
  const mcb::Graph graph =
      mcb::GraphFromIdPairs(EdgeEndpoints(constraints), {}, nullptr);
  ASSERT_EQ(static_cast<int>(report.cycles.size()),
            graph.CycleSpaceDimension());
  int flagged = 0;
  for (const CycleCheck& check : report.cycles) {
    std::string why;
    EXPECT_TRUE(graph.IsCycle(check.cycle, &why)) << why;
    EXPECT_EQ(check.error.size(), report.degrees_of_freedom);
    EXPECT_GE(check.chi_square, 0.0);
    EXPECT_EQ(check.flagged, check.chi_square > report.threshold);
    flagged += check.flagged;
  }
  EXPECT_EQ(report.num_flagged, flagged);
  std::set<int> suspects;
  int explained = 0;
  for (const SuspectEdge& suspect : report.suspects) {
    EXPECT_TRUE(suspects.insert(suspect.constraint).second);
    EXPECT_GE(suspect.num_explained, 1);
    EXPECT_LE(suspect.num_explained, suspect.num_flagged);
    EXPECT_LE(suspect.num_flagged, suspect.num_cycles);
    explained += suspect.num_explained;
  }
  EXPECT_EQ(explained, flagged);  // each flagged cycle explained exactly once
  for (const CycleCheck& check : report.cycles) {
    if (!check.flagged) continue;
    bool covered = false;
    for (const auto& entry : check.cycle) {
      covered |= suspects.count(entry.edge) > 0;
    }
    EXPECT_TRUE(covered);
  }
}

// The chi2 of a cycle from scratch: the cycle Jacobian by central differences
// of Log(prod Z_k^s) with Z_k -> Z_k Exp(xi_k), the covariance propagated
// with it.
template <typename Traits>
double NumericChiSquare(
    const mcb::Cycle& cycle, const typename Traits::Constraints& constraints,
    const std::vector<typename Traits::Group>& measurements) {
  using Group = typename Traits::Group;
  using Matrix = typename Traits::Jacobian;
  using Vector = typename Traits::Tangent;
  auto product = [&](int perturbed, const Vector& xi) {
    Group c;
    for (const auto& entry : cycle) {
      Group z = measurements[entry.edge];
      if (entry.edge == perturbed) z = z * Group::Exp(xi);
      c = c * (entry.direction > 0 ? z : z.Inverse());
    }
    return Vector(c.Log());
  };
  const Vector beta = product(-1, Vector::Zero());
  Matrix sigma = Matrix::Zero();
  for (const auto& entry : cycle) {
    Matrix g;
    for (int r = 0; r < Traits::kTangentSize; ++r) {
      const double h = 1e-6;
      const Vector e = Vector::Unit(r) * h;
      g.col(r) = (product(entry.edge, e) - product(entry.edge, -e)) / (2 * h);
    }
    const Matrix information = constraints[entry.edge].information;
    sigma += g * information.inverse() * g.transpose();
  }
  return beta.dot(sigma.ldlt().solve(beta));
}

template <typename Traits>
void ExpectMatchesNumericPropagation(
    const testing::RandomGraphOptions& graph_options,
    bool minimum_cycle_basis) {
  typename Traits::Poses truth;
  typename Traits::Constraints constraints;
  testing::RandomPoseGraph(graph_options, &truth, &constraints);
  CycleConsistencyOptions options;
  options.minimum_cycle_basis = minimum_cycle_basis;
  CycleConsistencyReport report;
  std::string error;
  ASSERT_TRUE(CheckCycleConsistency(options, constraints, &report, &error))
      << error;
  ExpectWellFormed(constraints, report);
  std::vector<typename Traits::Group> measurements;
  for (const auto& c : constraints) {
    measurements.push_back(Traits::Measurement(c));
  }
  for (const CycleCheck& check : report.cycles) {
    const double expected =
        NumericChiSquare<Traits>(check.cycle, constraints, measurements);
    EXPECT_NEAR(check.chi_square, expected, 1e-5 * (1.0 + expected));
  }
}

TEST(CycleConsistency, ChiSquareMatchesNumericPropagation3d) {
  testing::RandomGraphOptions graph_options;
  graph_options.num_poses = 12;
  graph_options.num_loop_closures = 6;
  graph_options.translation_noise = 0.05;
  graph_options.rotation_noise = 0.05;
  ExpectMatchesNumericPropagation<CycleTraits3d>(graph_options, true);
}

TEST(CycleConsistency, ChiSquareMatchesNumericPropagation2dFundamentalBasis) {
  testing::RandomGraphOptions graph_options;
  graph_options.num_poses = 15;
  graph_options.num_loop_closures = 8;
  graph_options.translation_noise = 0.1;
  graph_options.rotation_noise = 0.1;
  graph_options.turn = 1.5;  // large rotations along the (long) cycles
  ExpectMatchesNumericPropagation<CycleTraits2d>(graph_options, false);
}

TEST(CycleConsistency, ExactMeasurementsCloseEveryCycle) {
  testing::RandomGraphOptions graph_options;  // noise-free
  MapOfPoses truth;
  VectorOfConstraints constraints;
  testing::RandomPoseGraph(graph_options, &truth, &constraints);
  CycleConsistencyReport report;
  std::string error;
  ASSERT_TRUE(CheckCycleConsistency(CycleConsistencyOptions(), constraints,
                                    &report, &error))
      << error;
  ExpectWellFormed(constraints, report);
  EXPECT_EQ(report.num_flagged, 0);
  EXPECT_TRUE(report.suspects.empty());
  for (const CycleCheck& check : report.cycles) {
    EXPECT_LT(check.error.norm(), 1e-9);
  }
}

// Calibration: with noise drawn as the information says, chi2_i ~ chi2(d),
// so its mean is d and about 1 - confidence of the cycles are flagged.
template <typename Simulated>
void ExpectCalibrated(int dimension) {
  SimulationOptions simulation;
  simulation.dimension = dimension;
  simulation.num_poses = 3000;
  simulation.cycle_ratio = 0.1;
  simulation.translation_noise = 0.05;
  simulation.rotation_noise = 0.01;
  simulation.seed = 3;
  Simulated graph;
  std::string error;
  ASSERT_TRUE(Simulate(simulation, &graph, &error)) << error;
  CycleConsistencyOptions options;
  options.confidence = 0.95;
  CycleConsistencyReport report;
  ASSERT_TRUE(
      CheckCycleConsistency(options, graph.constraints, &report, &error))
      << error;
  ExpectWellFormed(graph.constraints, report);
  const int d = report.degrees_of_freedom;
  EXPECT_EQ(d, dimension == 2 ? 3 : 6);
  double mean = 0.0;
  for (const CycleCheck& check : report.cycles) mean += check.chi_square;
  const double n = report.cycles.size();
  mean /= n;
  // Standard error of the mean of chi2(d) is sqrt(2 d / n); allow 5 of them.
  EXPECT_NEAR(mean, d, 5.0 * std::sqrt(2.0 * d / n)) << n << " cycles";
  const double flagged_fraction = report.num_flagged / n;
  EXPECT_NEAR(flagged_fraction, 0.05, 5.0 * std::sqrt(0.05 * 0.95 / n));
}

TEST(CycleConsistency, ChiSquareIsCalibratedOnSimulated2d) {
  ExpectCalibrated<SimulatedGraph2d>(2);
}

TEST(CycleConsistency, ChiSquareIsCalibratedOnSimulated3d) {
  ExpectCalibrated<SimulatedGraph3d>(3);
}

struct Detection {
  double precision = 0.0;
  double recall = 0.0;
};

template <typename Constraints>
Detection Detect(const std::string& name, const Constraints& constraints,
                 const std::set<int>& corrupted) {
  CycleConsistencyReport report;
  std::string error;
  EXPECT_TRUE(CheckCycleConsistency(CycleConsistencyOptions(), constraints,
                                    &report, &error))
      << error;
  ExpectWellFormed(constraints, report);
  int hits = 0;
  for (const SuspectEdge& suspect : report.suspects) {
    hits += corrupted.count(suspect.constraint);
  }
  Detection detection;
  detection.precision =
      report.suspects.empty() ? 0.0 : double(hits) / report.suspects.size();
  detection.recall = double(hits) / corrupted.size();
  std::printf(
      "[ measured ] %s: %zu wrong loop closures, %zu suspects, %d hits: "
      "precision %.3f, recall %.3f (%s)\n",
      name.c_str(), corrupted.size(), report.suspects.size(), hits,
      detection.precision, detection.recall, report.BriefReport().c_str());
  return detection;
}

template <typename Simulated>
void ExpectDetectsWrongLoopClosures(int dimension, unsigned seed) {
  Simulated graph;
  const std::set<int> corrupted =
      testing::SimulateWithWrongLoopClosures(dimension, seed, &graph);
  const Detection detection = Detect("simulated " + std::to_string(dimension) +
                                         "D seed " + std::to_string(seed),
                                     graph.constraints, corrupted);
  EXPECT_GE(detection.recall, 0.8);
  EXPECT_GE(detection.precision, 0.6);
}

TEST(CycleConsistency, FlagsWrongLoopClosuresInSimulated2d) {
  for (const unsigned seed : {1u, 2u}) {
    ExpectDetectsWrongLoopClosures<SimulatedGraph2d>(2, seed);
  }
}

TEST(CycleConsistency, FlagsWrongLoopClosuresInSimulated3d) {
  for (const unsigned seed : {1u, 2u}) {
    ExpectDetectsWrongLoopClosures<SimulatedGraph3d>(3, seed);
  }
}

// Datasets with 5% of their loop closures replaced by random poses. The
// bounds are below the measured values (printed); manhattan and torus3D hold
// inconsistent cycles of their own (25 and 37 flagged before corruption), which
// lower the precision.
struct DatasetDetection {
  const char* name;
  double min_precision;
  double min_recall;
};

class CycleConsistencyDataset
    : public ::testing::TestWithParam<DatasetDetection> {};

TEST_P(CycleConsistencyDataset, FlagsWrongLoopClosures) {
  const DatasetDetection& param = GetParam();
  CBPGO_REQUIRE_DATASET(param.name);
  PoseGraphFile file;
  std::string error;
  ASSERT_TRUE(
      ReadPoseGraphFile(testing::DatasetPath(param.name), &file, &error))
      << error;
  Detection detection;
  if (file.dimension == 3) {
    const std::set<int> corrupted =
        testing::CorruptLoopClosures(0.05, 7, &file.graph3d.constraints);
    detection = Detect(param.name, file.graph3d.constraints, corrupted);
  } else {
    const std::set<int> corrupted =
        testing::CorruptLoopClosures(0.05, 7, &file.graph2d.constraints);
    detection = Detect(param.name, file.graph2d.constraints, corrupted);
  }
  EXPECT_GE(detection.precision, param.min_precision);
  EXPECT_GE(detection.recall, param.min_recall);
}

INSTANTIATE_TEST_SUITE_P(
    Datasets, CycleConsistencyDataset,
    ::testing::Values(DatasetDetection{"sphere2500.g2o", 0.95, 0.95},
                      DatasetDetection{"intel.g2o", 0.95, 0.95},
                      DatasetDetection{"manhattan.g2o", 0.7, 0.9},
                      DatasetDetection{"torus3D.g2o", 0.75, 0.9},
                      DatasetDetection{"kitti_00.g2o", 0.8, 0.8}),
    [](const ::testing::TestParamInfo<DatasetDetection>& info) {
      const std::string name = info.param.name;
      return name.substr(0, name.find('.'));
    });

TEST(CycleConsistency, RejectsBadOptionsAndInformation) {
  VectorOfConstraints2d constraints(2);
  constraints[0].id_begin = 0;
  constraints[0].id_end = 1;
  constraints[0].information.setIdentity();
  constraints[1] = constraints[0];
  CycleConsistencyOptions options;
  options.confidence = 1.0;
  CycleConsistencyReport report;
  std::string error;
  EXPECT_FALSE(CheckCycleConsistency(options, constraints, &report, &error));
  EXPECT_THAT(error, HasSubstr("confidence"));
  constraints[1].information(2, 2) = -1.0;
  EXPECT_FALSE(CheckCycleConsistency(CycleConsistencyOptions(), constraints,
                                     &report, &error));
  EXPECT_THAT(error, HasSubstr("constraint 1 (0 -> 1)"));
}

TEST(CycleConsistency, CsvListsEveryCycleAndSuspect) {
  // Two parallel edges that disagree by 1 m: one cycle of length 2, flagged;
  // a consistent triangle beside it.
  VectorOfConstraints2d constraints(5);
  for (auto& c : constraints)
    c.information = 100.0 * Eigen::Matrix3d::Identity();
  constraints[0].id_begin = 0, constraints[0].id_end = 1, constraints[0].x = 1;
  constraints[1].id_begin = 0, constraints[1].id_end = 1, constraints[1].x = 2;
  constraints[2].id_begin = 1, constraints[2].id_end = 2, constraints[2].x = 1;
  constraints[3].id_begin = 2, constraints[3].id_end = 3, constraints[3].x = 1;
  constraints[4].id_begin = 1, constraints[4].id_end = 3, constraints[4].x = 2;
  CycleConsistencyReport report;
  std::string error;
  ASSERT_TRUE(CheckCycleConsistency(CycleConsistencyOptions(), constraints,
                                    &report, &error))
      << error;
  ExpectWellFormed(constraints, report);
  ASSERT_EQ(report.cycles.size(), 2u);
  EXPECT_EQ(report.num_flagged, 1);
  ASSERT_EQ(report.suspects.size(), 1u);
  // Both parallel edges are on the flagged cycle and no other; the tie goes
  // to the lower index.
  EXPECT_EQ(report.suspects[0].constraint, 0);
  const std::string csv = report.ToCsv();
  EXPECT_THAT(csv, HasSubstr("suspect,1,0,0,1,1,1,1\n"));
  int cycle_lines = 0;
  for (size_t at = csv.find("\ncycle,"); at != std::string::npos;
       at = csv.find("\ncycle,", at + 1)) {
    ++cycle_lines;
  }
  EXPECT_EQ(cycle_lines, 2);
  // The parallel pair: beta = (-1, 0, 0), Sigma = 2 / 100 I, chi2 = 50.
  const CycleCheck& parallel =
      report.cycles[0].cycle.size() == 2 ? report.cycles[0] : report.cycles[1];
  EXPECT_NEAR(parallel.chi_square, 50.0, 1e-9);
  EXPECT_TRUE(parallel.flagged);
}

}  // namespace
}  // namespace cbpgo
