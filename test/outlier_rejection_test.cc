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

// What MeasureRatios solves: always f*_in and robust CB-MCB; with `full`
// also plain CB-MCB and robust VB (the first outlier draw of each graph, to
// keep the executable fast).
struct Ratios {
  double robust_cb = 0.0;
  double robust_vb = 0.0;  // 0 if not measured
  double plain_cb = 0.0;   // 0 if not measured
  int num_rehabilitated = 0;  // robust CB-MCB's SolverSummary field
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
                     const std::set<int>& wrong, bool full) {
  const Constraints inliers = Without(corrupted, wrong);
  SolverOptions options;
  SolverSummary summary;
  Poses reference;
  EXPECT_TRUE(Solve(options, inliers, &reference, &summary))
      << summary.message;
  EXPECT_TRUE(summary.converged()) << summary.FullReport();
  const double f_star_in = summary.final_cost;

  Ratios ratios;
  if (full) {
    ratios.plain_cb = InlierRatio<Poses>(options, corrupted, inliers,
                                         f_star_in, &summary);
  }
  std::string error;
  EXPECT_TRUE(
      MakeLossFunction(kLoss, kScale, &options.loss_function, &error))
      << error;
  ratios.robust_cb = InlierRatio<Poses>(options, corrupted, inliers, f_star_in,
                                        &summary);
  const SolverSummary cb = summary;
  ratios.num_rehabilitated = cb.num_rehabilitated;
  // Converged, not only usable: an ill-conditioned robust step used to stall
  // the line search (manhattan draw 8, cycle_based_solver.cc RefineStep).
  EXPECT_TRUE(cb.converged()) << cb.FullReport();
  if (full) {
    options.method = Method::kVertexBased;
    ratios.robust_vb = InlierRatio<Poses>(options, corrupted, inliers,
                                          f_star_in, &summary);
  }

  // The edges the loss rejects at the result are the wrong ones, exactly
  // (measured on every graph and draw here).
  EXPECT_EQ(std::set<int>(cb.rejected_edges.begin(), cb.rejected_edges.end()),
            wrong);
  int rejected_wrong = 0;
  for (const int k : cb.rejected_edges) rejected_wrong += wrong.count(k);
  const double rejected_precision =
      cb.rejected_edges.empty()
          ? 0.0
          : double(rejected_wrong) / cb.rejected_edges.size();
  const double rejected_recall = double(rejected_wrong) / wrong.size();

  CycleConsistencyReport report;
  EXPECT_TRUE(CheckCycleConsistency(CycleConsistencyOptions(), corrupted,
                                    &report, &error))
      << error;
  int hits = 0;
  for (const SuspectEdge& suspect : report.suspects) {
    hits += wrong.count(suspect.constraint);
  }
  char others[96] = "robust VB and plain CB-MCB not run";
  if (full) {
    std::snprintf(others, sizeof(others), "robust VB %.6f, plain CB-MCB %.4g",
                  ratios.robust_vb, ratios.plain_cb);
  }
  std::printf(
      "[ measured ] %s: %zu wrong of %zu edges, f*_in %.6g; f_in / f*_in: "
      "robust CB-MCB %.6f (F_rho %.6g, %d it%s, start %d of %d, %d "
      "restarted, %d rehabilitated; rejects %zu: precision %.3f recall "
      "%.3f), %s (%s %g); report precision %.3f recall %.3f\n",
      name.c_str(), wrong.size(), corrupted.size(), f_star_in,
      ratios.robust_cb, cb.final_robust_cost, cb.iterations,
      cb.converged() ? "" : ", not converged", cb.robust_start,
      cb.num_robust_starts, cb.num_robust_restarts, cb.num_rehabilitated,
      cb.rejected_edges.size(), rejected_precision, rejected_recall, others,
      kLoss, kScale,
      report.suspects.empty() ? 0.0 : double(hits) / report.suspects.size(),
      double(hits) / wrong.size());
  return ratios;
}

// Robust CB-MCB within 1% of the inlier optimum; where measured, non-robust
// CB far off and (if `vb_too`) robust VB from odometry within 1% as well.
void ExpectRobust(const Ratios& ratios, bool full, bool vb_too = true) {
  EXPECT_LE(ratios.robust_cb, 1.01);
  if (!full) return;
  if (vb_too) {
    EXPECT_LE(ratios.robust_vb, 1.01);
  }
  EXPECT_GT(ratios.plain_cb, 10.0);
}

// Outlier draws: the simulation seed is also the corruption seed. The first
// is measured in full.
constexpr unsigned kSeeds[] = {7, 8, 9};

template <typename Simulated, typename Poses>
void ExpectRobustOnSimulated(int dimension) {
  for (const unsigned seed : kSeeds) {
    Simulated graph;
    const std::set<int> wrong =
        testing::SimulateWithWrongLoopClosures(dimension, seed, &graph);
    const bool full = seed == kSeeds[0];
    ExpectRobust(MeasureRatios<Poses>("simulated " +
                                          std::to_string(dimension) +
                                          "D seed " + std::to_string(seed),
                                      graph.constraints, wrong, full),
                 full);
  }
}

TEST(OutlierRejection, RobustCbStaysAtTheInlierOptimumSimulated2d) {
  ExpectRobustOnSimulated<SimulatedGraph2d, MapOfPoses2d>(2);
}

// Outlier draw 8 of simulated 3D is the one where the report's suspects miss
// 2 of the 11 wrong loop closures (157x from that start alone); the second
// start, with every flagged cycle's loop closures restarted, has the lower
// F_rho and is kept (cycle_based_solver.h).
TEST(OutlierRejection, RobustCbStaysAtTheInlierOptimumSimulated3d) {
  ExpectRobustOnSimulated<SimulatedGraph3d, MapOfPoses>(3);
}

struct DatasetCase {
  const char* name;
  unsigned seed = 7;  // outlier draw
  bool full = true;   // also plain CB and robust VB (MeasureRatios)
  bool vb_too = true;  // robust VB from odometry reaches the bound as well
  bool needs_rehabilitation = false;  // only the rehabilitation's rerun does
};

// Names the dataset in test output instead of dumping its bytes.
void PrintTo(const DatasetCase& c, std::ostream* out) {
  *out << c.name << " seed " << c.seed;
}

template <typename Poses, typename Constraints>
Ratios MeasureOnDataset(const DatasetCase& c, Constraints* constraints) {
  const std::set<int> wrong =
      testing::CorruptLoopClosures(0.05, c.seed, constraints);
  return MeasureRatios<Poses>(
      std::string(c.name) + " seed " + std::to_string(c.seed), *constraints,
      wrong, c.full);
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
  const DatasetCase& c = GetParam();
  CBPGO_REQUIRE_DATASET(c.name);
  const Ratios ratios = MeasureOnDataset(c);
  ExpectRobust(ratios, c.full, c.vb_too);
  if (c.needs_rehabilitation) {
    EXPECT_GT(ratios.num_rehabilitated, 0);
  }
}

std::string CaseName(const ::testing::TestParamInfo<DatasetCase>& info) {
  const std::string name = info.param.name;
  return name.substr(0, name.find('.')) + "_seed" +
         std::to_string(info.param.seed);
}

INSTANTIATE_TEST_SUITE_P(
    Datasets, OutlierRejectionDataset,
    ::testing::Values(DatasetCase{"intel.g2o"},
                      DatasetCase{"intel.g2o", 8, false},
                      DatasetCase{"intel.g2o", 9, false},
                      DatasetCase{"kitti_00.g2o"},
                      DatasetCase{"kitti_00.g2o", 8, false},
                      DatasetCase{"kitti_00.g2o", 9, false},
                      // VB from odometry: 56x (its basin).
                      DatasetCase{"manhattan.g2o", 7, true, false},
                      // Both robust starts end with one stiff inlier
                      // rejected (25x); the rehabilitation of
                      // cycle_based_solver.h brings it back (1.006): its
                      // rerun must be the one kept.
                      DatasetCase{"manhattan.g2o", 8, false, true, true}),
    CaseName);

// Slow (~2-15 s each): run with --gtest_also_run_disabled_tests. sphere2500
// (robust CB-MCB 1.0002, mostly non-robust solves), manhattan draw 9 (1.006).
INSTANTIATE_TEST_SUITE_P(
    DISABLED_Slow, OutlierRejectionDataset,
    ::testing::Values(DatasetCase{"sphere2500.g2o"},
                      DatasetCase{"manhattan.g2o", 9, false}),
    CaseName);

}  // namespace
}  // namespace cbpgo
