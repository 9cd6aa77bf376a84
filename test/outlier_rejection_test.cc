// Acceptance test of robust losses (issue #6): 5% of the loop closures of
// datasets and simulated graphs replaced by random poses. Robust CB-MCB must
// stay within 1% of the outlier-free optimum's objective on the inlier edges;
// non-robust CB must not (so the test shows the loss is what matters).
//
// The outlier-free optimum f*_in is that of the graph without the corrupted
// edges (the inlier edges): the smallest objective any poses can have on
// them, so every ratio f_in / f*_in is >= 1 up to the solver tolerance.

#include <cstdio>
#include <set>
#include <string>

#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/cycle_consistency.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"
#include "test/outliers.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

// One loss and one scale for every graph: Geman-McClure, a = 7 (the loss acts
// from s ~ 49). Bounded, so an outlier adds at most a^2 and nearly no pull,
// and a^2 sits above the inliers' residuals at the inlier optimum (max s 0.5
// on intel, 14 on manhattan, 6 on the simulated graphs: chi2(6) at 0.999 is
// 22) and below the wrong loop closures' (min s 300 on intel, 400 on
// sphere2500, >= 1000 elsewhere). Cauchy needed a per-graph scale (a = 1 on
// intel, 3-4 elsewhere): its a^2 log(1 + s / a^2) keeps pulling outliers.
constexpr char kLoss[] = "geman_mcclure";
constexpr double kScale = 7.0;

template <typename Constraints>
Constraints Without(const Constraints& constraints, const std::set<int>& drop) {
  Constraints kept;
  for (size_t k = 0; k < constraints.size(); ++k) {
    if (drop.count(static_cast<int>(k)) == 0) kept.push_back(constraints[k]);
  }
  return kept;
}

struct Ratios {
  double robust_cb = 0.0;
  double robust_vb = 0.0;
  double plain_cb = 0.0;
};

// f_in of the poses `options` finds on `corrupted`, over f*_in.
template <typename Poses, typename Constraints>
double InlierRatio(const SolverOptions& options, const Constraints& corrupted,
                   const Constraints& inliers, double f_star_in,
                   SolverSummary* summary) {
  Poses poses;
  EXPECT_TRUE(Solve(options, corrupted, &poses, summary)) << summary->message;
  EXPECT_TRUE(summary->IsSolutionUsable()) << summary->FullReport();
  return Objective(poses, inliers) / f_star_in;
}

// kLoss of scale kScale (a Mahalanobis distance) for CB and VB.
template <typename Poses, typename Constraints>
Ratios MeasureRatios(const std::string& name, const Constraints& corrupted,
                     const std::set<int>& wrong) {
  const Constraints inliers = Without(corrupted, wrong);
  SolverOptions options;
  SolverSummary summary;
  Poses reference;
  EXPECT_TRUE(Solve(options, inliers, &reference, &summary))
      << summary.message;
  EXPECT_TRUE(summary.converged()) << summary.FullReport();
  const double f_star_in = summary.final_cost;

  Ratios ratios;
  ratios.plain_cb = InlierRatio<Poses>(options, corrupted, inliers, f_star_in,
                                       &summary);
  std::string error;
  EXPECT_TRUE(
      MakeLossFunction(kLoss, kScale, &options.loss_function, &error))
      << error;
  ratios.robust_cb = InlierRatio<Poses>(options, corrupted, inliers, f_star_in,
                                        &summary);
  const int cb_iterations = summary.iterations;
  const int cb_restarts = summary.num_robust_restarts;
  const bool cb_converged = summary.converged();
  options.method = Method::kVertexBased;
  ratios.robust_vb = InlierRatio<Poses>(options, corrupted, inliers, f_star_in,
                                        &summary);

  CycleConsistencyReport report;
  EXPECT_TRUE(CheckCycleConsistency(CycleConsistencyOptions(), corrupted,
                                    &report, &error))
      << error;
  int hits = 0;
  for (const SuspectEdge& suspect : report.suspects) {
    hits += wrong.count(suspect.constraint);
  }
  std::printf(
      "[ measured ] %s: %zu wrong of %zu edges, f*_in %.6g; f_in / f*_in: "
      "robust CB-MCB %.6f (%d it%s, %d restarted), robust VB %.6f, plain "
      "CB-MCB %.4g (%s %g); report precision %.3f recall %.3f\n",
      name.c_str(), wrong.size(), corrupted.size(), f_star_in,
      ratios.robust_cb, cb_iterations, cb_converged ? "" : ", not converged",
      cb_restarts, ratios.robust_vb, ratios.plain_cb, kLoss, kScale,
      report.suspects.empty() ? 0.0 : double(hits) / report.suspects.size(),
      double(hits) / wrong.size());
  return ratios;
}

// Robust CB-MCB within 1% of the inlier optimum, non-robust CB far off. VB
// from odometry with the same loss reaches the bound too where `vb_too`.
void ExpectRobust(const Ratios& ratios, bool vb_too = true) {
  EXPECT_LE(ratios.robust_cb, 1.01);
  if (vb_too) EXPECT_LE(ratios.robust_vb, 1.01);
  EXPECT_GT(ratios.plain_cb, 10.0);
}

template <typename Simulated, typename Poses>
void ExpectRobustOnSimulated(int dimension, unsigned seed) {
  Simulated graph;
  const std::set<int> wrong =
      testing::SimulateWithWrongLoopClosures(dimension, seed, &graph);
  ExpectRobust(MeasureRatios<Poses>(
      "simulated " + std::to_string(dimension) + "D seed " +
          std::to_string(seed),
      graph.constraints, wrong));
}

TEST(OutlierRejection, RobustCbStaysAtTheInlierOptimumSimulated2d) {
  ExpectRobustOnSimulated<SimulatedGraph2d, MapOfPoses2d>(2, 1);
}

TEST(OutlierRejection, RobustCbStaysAtTheInlierOptimumSimulated3d) {
  ExpectRobustOnSimulated<SimulatedGraph3d, MapOfPoses>(3, 1);
}

struct DatasetCase {
  const char* name;
  bool vb_too = true;  // robust VB from odometry reaches the bound as well
};

// Names the dataset in test output instead of dumping its bytes.
void PrintTo(const DatasetCase& c, std::ostream* out) { *out << c.name; }

template <typename Poses, typename Constraints>
Ratios MeasureOnDataset(const DatasetCase& c, Constraints* constraints) {
  const std::set<int> wrong =
      testing::CorruptLoopClosures(0.05, 7, constraints);
  return MeasureRatios<Poses>(c.name, *constraints, wrong);
}

Ratios MeasureOnDataset(const DatasetCase& c) {
  PoseGraphFile file;
  std::string error;
  EXPECT_TRUE(ReadPoseGraphFile(testing::DatasetPath(c.name), &file, &error))
      << error;
  return file.dimension == 3
             ? MeasureOnDataset<MapOfPoses>(c, &file.graph3d.constraints)
             : MeasureOnDataset<MapOfPoses2d>(c, &file.graph2d.constraints);
}

class OutlierRejectionDataset : public ::testing::TestWithParam<DatasetCase> {
};

TEST_P(OutlierRejectionDataset, RobustCbStaysAtTheInlierOptimum) {
  CBPGO_REQUIRE_DATASET(GetParam().name);
  ExpectRobust(MeasureOnDataset(GetParam()), GetParam().vb_too);
}

std::string CaseName(const ::testing::TestParamInfo<DatasetCase>& info) {
  const std::string name = info.param.name;
  return name.substr(0, name.find('.'));
}

INSTANTIATE_TEST_SUITE_P(Datasets, OutlierRejectionDataset,
                         ::testing::Values(DatasetCase{"intel.g2o"},
                                           DatasetCase{"kitti_00.g2o"},
                                           // VB from odometry: 56x (its basin).
                                           DatasetCase{"manhattan.g2o", false}),
                         CaseName);

// sphere2500 passes too (robust CB-MCB 1.0002) but takes ~12 s, mostly in the
// non-robust solves: run with --gtest_also_run_disabled_tests.
INSTANTIATE_TEST_SUITE_P(DISABLED_Slow, OutlierRejectionDataset,
                         ::testing::Values(DatasetCase{"sphere2500.g2o"}),
                         CaseName);

}  // namespace
}  // namespace cbpgo
