#include "cbpgo/incremental/incremental_solver.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/chi_square.h"
#include "cbpgo/false_loop_closures.h"
#include "cbpgo/incremental/arrival_order.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/objective.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"
#include "test/random_pose_graph.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

template <int kDimension>
struct Types;
template <>
struct Types<2> {
  using Traits = CycleTraits2d;
};
template <>
struct Types<3> {
  using Traits = CycleTraits3d;
};

// Checks that the solver's basis is a cycle basis of its graph (closed
// walks, GF(2)-independent, |E| - |V| + 1 of them) and that its relative
// poses compose to the identity around every cycle, to the SQP's
// constraint tolerance `closure` (the updates do not polish).
template <int kDimension>
void ExpectValidBasis(const IncrementalSolver<kDimension>& solver,
                      double closure) {
  using Traits = typename Types<kDimension>::Traits;
  const mcb::IncrementalCycleBasis& basis = solver.cycle_basis();
  EXPECT_EQ(basis.graph().NumEdges(),
            static_cast<int>(solver.constraints().size()));
  EXPECT_EQ(basis.graph().NumVertices(),
            static_cast<int>(solver.poses().size()));
  EXPECT_EQ(static_cast<int>(basis.cycles().size()),
            basis.graph().NumEdges() - basis.graph().NumVertices() + 1);
  EXPECT_EQ(mcb::testing::ExpectCycleBasis(basis.graph(), basis.cycles()),
            basis.total_weight());
  std::vector<typename Traits::Group> relative;
  for (const auto& t : solver.relative_poses()) {
    relative.push_back(Traits::ToGroup(t));
  }
  for (const mcb::Cycle& cycle : basis.cycles()) {
    EXPECT_LT(CycleProduct(cycle, relative).Log().norm(), closure);
  }
}

struct ReplayOptions {
  // The SQP's step and constraint tolerances, for both; at 1e-9 the batch's
  // line search can stall at roundoff before the step norm gets there.
  double tolerance = 1e-7;
  int batch_size = 1;       // arrivals per Update
  bool repair = true;
  int rebuild_every = 0;
  // IncrementalSolverOptions::relinearization_ratio; 0: every Jacobian
  // recomputed in every iteration (the batch's iterates).
  double relinearization_ratio = 0.0;
  // IncrementalSolverOptions::predicted_convergence stops an update before
  // the step that certifies it: the estimate is then within the last step's
  // size of the optimum, not within 1e-9 (PredictedConvergence below tests
  // it at the tolerance).
  bool predicted_convergence = false;
  // Relative to 1 + f, and of the poses: how far from the batch optimum an
  // update may end.
  double cost_tolerance = 1e-9;
  double pose_tolerance = 1e-6;
};

// Replays `constraints` as a robot would (arrival_order.h) and compares the
// estimate after every update with the batch CB-MCB optimum of the graph so
// far: the same f and the same poses (ReplayOptions' tolerances). With
// `iterations`, the SQP iterations of all updates.
template <typename Constraints, typename Poses>
void ReplayAgainstBatch(const Constraints& constraints,
                        const ReplayOptions& replay,
                        int* iterations = nullptr) {
  constexpr int kDimension =
      std::is_same_v<Poses, MapOfPoses2d> ? 2 : 3;
  IncrementalSolverOptions options;
  options.step_tolerance = options.constraint_tolerance = replay.tolerance;
  options.repair_cycle_basis = replay.repair;
  options.rebuild_basis_every = replay.rebuild_every;
  options.relinearization_ratio = replay.relinearization_ratio;
  options.predicted_convergence = replay.predicted_convergence;
  IncrementalSolver<kDimension> solver(options);
  SolverOptions batch_options;
  batch_options.step_tolerance = batch_options.constraint_tolerance =
      replay.tolerance;
  batch_options.num_threads = 1;

  const std::vector<Arrival> arrivals =
      ArrivalOrder(EdgeEndpoints(constraints));
  std::string error;
  ASSERT_TRUE(solver.AddPose(arrivals.front().id,
                             typename Poses::mapped_type(), &error));
  Constraints prefix;
  Constraints batch;
  int loop_closures = 0;
  for (size_t a = 0; a < arrivals.size(); ++a) {
    for (const int k : arrivals[a].constraints) {
      batch.push_back(constraints[k]);
      prefix.push_back(constraints[k]);
    }
    if ((a + 1) % replay.batch_size != 0 && a + 1 != arrivals.size()) {
      continue;
    }
    IncrementalSolverSummary summary;
    ASSERT_TRUE(solver.Update(batch, Poses(), &summary)) << summary.message;
    batch.clear();
    SCOPED_TRACE("arrival " + std::to_string(a));
    ASSERT_TRUE(summary.converged()) << summary.FullReport();
    loop_closures += summary.num_loop_closures;
    if (iterations != nullptr) *iterations += summary.iterations;
    // Every SQP iteration computes its step either with a new factorization
    // of N or with the last one (SolverSummary's counts).
    EXPECT_EQ(summary.sqp_summary.num_factorizations +
                  summary.sqp_summary.num_preconditioned_steps,
              summary.sqp_summary.iterations);
    EXPECT_EQ(solver.newest_id(), arrivals[a].id);
    ExpectValidBasis(solver, replay.tolerance);
    // The f it reports is the f of its poses.
    EXPECT_NEAR(solver.cost(), Objective(solver.poses(), solver.constraints()),
                1e-9 * (1.0 + solver.cost()));
    if (prefix.empty()) continue;
    Poses optimum;
    SolverSummary batch_summary;
    ASSERT_TRUE(Solve(batch_options, prefix, &optimum, &batch_summary))
        << batch_summary.message;
    ASSERT_TRUE(batch_summary.converged()) << batch_summary.FullReport();
    EXPECT_NEAR(solver.cost(), batch_summary.final_cost,
                replay.cost_tolerance * (1.0 + batch_summary.final_cost));
    ASSERT_EQ(solver.poses().size(), optimum.size());
    EXPECT_LT(testing::MaxTranslationError(solver.poses(), optimum),
              replay.pose_tolerance);
    EXPECT_LT(testing::MaxRotationError(solver.poses(), optimum),
              replay.pose_tolerance);
  }
  EXPECT_GT(loop_closures, 0);
}

testing::RandomGraphOptions NoisyGraph(unsigned seed) {
  testing::RandomGraphOptions options;
  options.num_poses = 30;
  options.num_loop_closures = 12;
  options.translation_noise = 0.1;
  options.rotation_noise = 0.05;
  options.seed = seed;
  return options;
}

TEST(IncrementalSolver, EqualsBatchAtEveryStep2d) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    MapOfPoses2d truth;
    VectorOfConstraints2d constraints;
    testing::RandomPoseGraph(NoisyGraph(seed), &truth, &constraints);
    ReplayAgainstBatch<VectorOfConstraints2d, MapOfPoses2d>(constraints, {});
  }
}

TEST(IncrementalSolver, EqualsBatchAtEveryStep3d) {
  for (unsigned seed = 1; seed <= 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    MapOfPoses truth;
    VectorOfConstraints constraints;
    testing::RandomPoseGraph(NoisyGraph(seed), &truth, &constraints);
    ReplayAgainstBatch<VectorOfConstraints, MapOfPoses>(constraints, {});
  }
}

// replay(constraints, Poses()) on the 2D and the 3D random graph of every
// seed in [first, last].
template <typename ReplayFn>
void ForRandomGraphs(unsigned first, unsigned last, ReplayFn replay) {
  for (unsigned seed = first; seed <= last; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    MapOfPoses2d truth2;
    VectorOfConstraints2d constraints2;
    testing::RandomPoseGraph(NoisyGraph(seed), &truth2, &constraints2);
    replay(constraints2, MapOfPoses2d());
    MapOfPoses truth3;
    VectorOfConstraints constraints3;
    testing::RandomPoseGraph(NoisyGraph(seed), &truth3, &constraints3);
    replay(constraints3, MapOfPoses());
  }
}

// The 2D and the 3D random graph of every seed in [first, last], replayed
// with `replay` against batch.
void ReplayBothDimensions(unsigned first, unsigned last,
                          const ReplayOptions& replay) {
  ForRandomGraphs(first, last, [&](const auto& constraints, auto poses) {
    ReplayAgainstBatch<std::decay_t<decltype(constraints)>, decltype(poses)>(
        constraints, replay);
  });
}

// Fluid relinearization: Jacobians of edges that moved less than 10x the
// step tolerance are reused (within an update and across updates), the
// residuals stay exact, so every update still ends at the batch optimum.
// With a threshold this large against the tolerance, a solver that reused
// stale residuals, or stale blocks of a cycle whose edge was relinearized,
// would stop away from it.
TEST(IncrementalSolver, FluidRelinearizationEqualsBatchAtEveryStep) {
  ReplayOptions replay;
  replay.relinearization_ratio = 10.0;
  ReplayBothDimensions(1, 3, replay);
}

// Several arrivals per update, no repair, an exact rebuild every 3 loop
// closures: other bases and batches, the same optima.
TEST(IncrementalSolver, EqualsBatchWithBatchesAndRebuilds) {
  ReplayOptions replay;
  replay.batch_size = 4;
  replay.repair = false;
  replay.rebuild_every = 3;
  ReplayBothDimensions(5, 6, replay);
}

// At the default tolerances, an update that stops after a full step shorter
// than sqrt(step_tolerance) (predicted_convergence, the default) saves SQP
// iterations and stays within 1e-3 of the batch optimum of the graph so far
// at every step, as does one that certifies every step.
TEST(IncrementalSolver, PredictedConvergence) {
  ASSERT_TRUE(IncrementalSolverOptions().predicted_convergence);
  ForRandomGraphs(1, 3, [](const auto& constraints, auto poses) {
    using Constraints = std::decay_t<decltype(constraints)>;
    ReplayOptions replay;
    replay.tolerance = IncrementalSolverOptions().step_tolerance;
    replay.relinearization_ratio =
        IncrementalSolverOptions().relinearization_ratio;
    replay.cost_tolerance = 1e-3;
    replay.pose_tolerance = std::numeric_limits<double>::infinity();
    int predicted = 0, certified = 0;
    replay.predicted_convergence = true;
    ReplayAgainstBatch<Constraints, decltype(poses)>(constraints, replay,
                                                     &predicted);
    replay.predicted_convergence = false;
    ReplayAgainstBatch<Constraints, decltype(poses)>(constraints, replay,
                                                     &certified);
    EXPECT_LT(predicted, certified);
  });
}

// A prior at `pose` with a stiff information matrix.
PosePrior2d PriorAt(int id, const Pose2d& pose) {
  PosePrior2d prior;
  prior.id = id;
  prior.x = pose.x;
  prior.y = pose.y;
  prior.yaw_radians = pose.yaw_radians;
  prior.information = 10.0 * Eigen::Matrix3d::Identity();
  return prior;
}
PosePrior3d PriorAt(int id, const Pose3d& pose) {
  PosePrior3d prior;
  prior.id = id;
  prior.t_w = pose;
  prior.information = 10.0 * Eigen::Matrix<double, 6, 6>::Identity();
  return prior;
}

// Fixed poses and priors replayed as a robot would (each with its vertex)
// against batch Solve() with the same fixed_ids and priors on the graph so
// far: the same f and the same poses after every update, fixed poses bit
// for bit. `fixed`: held at their true poses (fixing the first one makes
// the ground the anchor; fixing 0 and 1 makes their edges, a parallel pair,
// constant terms); `prior_ids`: priors at the true poses, which the noisy
// odometry contradicts (a prior on a fixed pose is a constant term too).
template <typename Constraints, typename Poses>
void ReplayWithGroundAgainstBatch(const Constraints& constraints,
                                  const Poses& truth,
                                  const std::vector<int>& fixed,
                                  const std::vector<int>& prior_ids) {
  constexpr int kDimension = std::is_same_v<Poses, MapOfPoses2d> ? 2 : 3;
  using Solver = IncrementalSolver<kDimension>;
  using Priors = std::conditional_t<kDimension == 2, VectorOfPosePriors2d,
                                    VectorOfPosePriors>;
  constexpr double kTolerance = 1e-7;
  IncrementalSolverOptions options;
  options.step_tolerance = options.constraint_tolerance = kTolerance;
  options.relinearization_ratio = 0.0;
  options.predicted_convergence = false;
  Solver solver(options);
  SolverOptions batch_options;
  batch_options.step_tolerance = batch_options.constraint_tolerance =
      kTolerance;
  batch_options.num_threads = 1;

  const auto has = [](const std::vector<int>& ids, int id) {
    return std::find(ids.begin(), ids.end(), id) != ids.end();
  };
  const std::vector<Arrival> arrivals =
      ArrivalOrder(EdgeEndpoints(constraints));
  std::string error;
  if (!has(fixed, arrivals.front().id)) {
    ASSERT_TRUE(solver.AddPose(arrivals.front().id,
                               typename Poses::mapped_type(), &error));
  }
  Constraints prefix;
  Priors priors;
  Poses held;
  for (size_t a = 0; a < arrivals.size(); ++a) {
    SCOPED_TRACE("arrival " + std::to_string(a));
    const int id = arrivals[a].id;
    if (has(fixed, id)) {
      ASSERT_TRUE(solver.AddFixedPose(id, truth.at(id), &error)) << error;
      held[id] = truth.at(id);
      batch_options.fixed_ids.push_back(id);
    }
    for (const int k : arrivals[a].constraints) {
      ASSERT_TRUE(solver.AddConstraint(constraints[k], &error)) << error;
      prefix.push_back(constraints[k]);
    }
    if (has(prior_ids, id)) {
      priors.push_back(PriorAt(id, truth.at(id)));
      ASSERT_TRUE(solver.AddPrior(priors.back(), &error)) << error;
    }
    IncrementalSolverSummary summary;
    ASSERT_TRUE(solver.Optimize(&summary)) << summary.message;
    ASSERT_TRUE(summary.converged()) << summary.FullReport();
    EXPECT_EQ(solver.num_pending_constraints(), 0);
    EXPECT_EQ(solver.newest_id(), id);
    if (prefix.empty()) continue;
    // The f it reports is the f of its poses, priors included.
    EXPECT_NEAR(solver.cost(),
                Objective(solver.poses(), prefix, priors),
                1e-9 * (1.0 + solver.cost()));
    Poses optimum = held;
    SolverSummary batch_summary;
    ASSERT_TRUE(
        Solve(batch_options, prefix, priors, &optimum, &batch_summary))
        << batch_summary.message;
    ASSERT_TRUE(batch_summary.converged()) << batch_summary.FullReport();
    EXPECT_NEAR(solver.cost(), batch_summary.final_cost,
                1e-9 * (1.0 + batch_summary.final_cost));
    ASSERT_EQ(solver.poses().size(), optimum.size());
    EXPECT_LT(testing::MaxTranslationError(solver.poses(), optimum), 1e-6);
    EXPECT_LT(testing::MaxRotationError(solver.poses(), optimum), 1e-6);
    for (const auto& [held_id, pose] : held) {
      EXPECT_EQ(testing::MaxTranslationError(Poses{{held_id, pose}},
                                             solver.poses()),
                0.0);
    }
  }
}

template <typename Constraints, typename Poses>
void ReplayGroundCases(unsigned seed) {
  Poses truth;
  Constraints constraints;
  testing::RandomPoseGraph(NoisyGraph(seed), &truth, &constraints);
  {
    SCOPED_TRACE("the first two poses fixed, one mid-way; priors");
    ReplayWithGroundAgainstBatch(constraints, truth, {0, 1, 17}, {1, 9, 23});
  }
  {
    SCOPED_TRACE("no fixed pose; the priors reach the graph later");
    ReplayWithGroundAgainstBatch(constraints, truth, {}, {6, 20, 29});
  }
  {
    SCOPED_TRACE("a fixed pose reached from a free anchor");
    ReplayWithGroundAgainstBatch(constraints, truth, {12}, {25});
  }
}

TEST(IncrementalSolver, FixedPosesAndPriorsEqualBatchAtEveryStep) {
  for (unsigned seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    ReplayGroundCases<VectorOfConstraints2d, MapOfPoses2d>(seed);
    ReplayGroundCases<VectorOfConstraints, MapOfPoses>(seed);
  }
}

// Ids and order the ground imposes: the reserved id, a pose fixed after a
// constraint on it, a prior with a bad information matrix.
TEST(IncrementalSolver, FixedPosesAndPriorsRejectedInputs) {
  IncrementalSolver2d solver(IncrementalSolverOptions{});
  std::string error;
  EXPECT_FALSE(
      solver.AddPose(IncrementalSolver2d::kGroundId, Pose2d(), &error));
  EXPECT_NE(error.find("reserved"), std::string::npos) << error;
  ASSERT_TRUE(solver.AddPose(0, Pose2d(), &error));
  Constraint2d c;
  c.id_begin = 0;
  c.id_end = 1;
  ASSERT_TRUE(solver.AddConstraint(c, &error));
  EXPECT_FALSE(solver.AddFixedPose(1, Pose2d(), &error));
  Constraint2d waiting;
  waiting.id_begin = 5;
  waiting.id_end = 6;
  ASSERT_TRUE(solver.AddConstraint(waiting, &error));
  EXPECT_FALSE(solver.AddFixedPose(6, Pose2d(), &error));
  EXPECT_NE(error.find("fix it before"), std::string::npos) << error;
  PosePrior2d prior = PriorAt(1, Pose2d());
  prior.information(0, 0) = -1.0;
  EXPECT_FALSE(solver.AddPrior(prior, &error));
  EXPECT_NE(error.find("prior on 1"), std::string::npos) << error;
  c.id_begin = IncrementalSolver2d::kGroundId;
  EXPECT_FALSE(solver.AddConstraint(c, &error));
  EXPECT_EQ(solver.constraints().size(), 1u);
  ASSERT_TRUE(solver.AddFixedPose(7, Pose2d(), &error));
  EXPECT_FALSE(solver.AddFixedPose(7, Pose2d(), &error));
}

// A simulated graph with a loop closure per ten poses.
template <typename Graph>
bool SimulateForReplay(int dimension, int num_poses, uint64_t seed,
                       Graph* graph, std::string* error) {
  SimulationOptions simulation;
  simulation.dimension = dimension;
  simulation.num_poses = num_poses;
  simulation.cycle_ratio = 0.1;
  simulation.seed = seed;
  return Simulate(simulation, graph, error);
}

// Robust mode: false loop closures added to a simulated graph (the robust
// benchmark's protocol, false_loop_closures.h: random and local ones) are
// kept out as they arrive, the true ones all enter, and the replay ends at
// the batch optimum of the clean graph; without the gate the false ones
// bend the estimate.
template <typename Graph>
void ReplayRobust(int dimension, FalseLoopClosureOptions::Mode mode,
                  uint64_t seed, int revise_every, bool open_gate = false) {
  constexpr int kDimension =
      std::is_same_v<Graph, SimulatedGraph2d> ? 2 : 3;
  using Constraints = decltype(Graph::constraints);
  using Poses = decltype(Graph::ground_truth);
  Graph graph;
  std::string error;
  ASSERT_TRUE(SimulateForReplay(dimension, 150, seed, &graph, &error))
      << error;
  const Constraints& clean = graph.constraints;
  Constraints corrupted = clean;
  FalseLoopClosureOptions outliers;
  outliers.num_outliers = 10;
  outliers.mode = mode;
  outliers.seed = seed;
  std::vector<int> false_edges;
  ASSERT_TRUE(
      AddFalseLoopClosures(outliers, &corrupted, &false_edges, &error))
      << error;
  SolverOptions batch_options;
  batch_options.step_tolerance = batch_options.constraint_tolerance = 1e-7;
  Poses optimum;
  SolverSummary batch;
  ASSERT_TRUE(Solve(batch_options, clean, &optimum, &batch));
  for (const bool robust : {true, false}) {
    SCOPED_TRACE(robust ? "robust" : "not robust");
    IncrementalSolverOptions options;
    options.step_tolerance = options.constraint_tolerance = 1e-7;
    options.predicted_convergence = false;
    options.robust = robust;
    options.robust_revise_every = revise_every;
    if (open_gate) {  // everything passes: only the revisions decide
      options.robust_band = 1e12;
      options.robust_band_spread = std::numeric_limits<double>::infinity();
    }
    IncrementalSolver<kDimension> solver(options);
    int revisions = 0;
    ASSERT_TRUE(solver.AddPose(0, typename Poses::mapped_type(), &error));
    // Which arrival (AddConstraint call, in Update's order) is which edge.
    std::vector<int> edge_of_arrival;
    for (const Arrival& arrival : ArrivalOrder(EdgeEndpoints(corrupted))) {
      Constraints arriving;
      for (const int k : arrival.constraints) {
        arriving.push_back(corrupted[k]);
        edge_of_arrival.push_back(k);
      }
      IncrementalSolverSummary summary;
      ASSERT_TRUE(solver.Update(arriving, Poses(), &summary));
      ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
      revisions += summary.revised ? 1 : 0;
    }
    if (robust && open_gate) {
      // The last arrivals' loop closures too.
      IncrementalSolverSummary summary;
      ASSERT_TRUE(solver.ReviseLoopClosures(&summary));
      revisions += summary.revised ? 1 : 0;
      EXPECT_GT(revisions, 0);
    } else {
      // The gate decides as the pipeline would: a revision changes nothing.
      EXPECT_EQ(revisions, 0);
    }
    if (!robust) {
      EXPECT_GT(Objective(solver.poses(), clean), 1.5 * batch.final_cost);
      continue;
    }
    std::vector<int> rejected;
    for (const int arrival : solver.rejected_arrivals()) {
      rejected.push_back(edge_of_arrival[arrival]);
    }
    std::sort(rejected.begin(), rejected.end());
    EXPECT_EQ(rejected, false_edges);
    ASSERT_EQ(solver.rejected_chi_squares().size(), rejected.size());
    if (open_gate) {
      EXPECT_NEAR(solver.cost(), batch.final_cost, 1e-6 * batch.final_cost);
      continue;  // the revisions' rejections have no chi2
    }
    for (const double chi2 : solver.rejected_chi_squares()) {
      EXPECT_GT(chi2, ChiSquareQuantile(options.robust_confidence,
                                        kDimension == 2 ? 3 : 6));
    }
    EXPECT_NEAR(solver.cost(), batch.final_cost, 1e-6 * batch.final_cost);
    EXPECT_LT(testing::MaxTranslationError(solver.poses(), optimum), 1e-5);
  }
}

TEST(IncrementalSolver, RobustKeepsOutAddedWrongLoopClosures) {
  // Random ones; local ones (within 20 poses, near the identity) can fit a
  // short loose stretch of odometry as well as the truth does (seed 1:
  // one of ten kept, f 1.34x), and are measured in the benchmark instead
  // (docs/incremental.md, section 11).
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    for (const int revise_every : {0, 3}) {
      ReplayRobust<SimulatedGraph2d>(
          2, FalseLoopClosureOptions::Mode::kRandom, seed, revise_every);
      ReplayRobust<SimulatedGraph3d>(
          3, FalseLoopClosureOptions::Mode::kRandom, seed, revise_every);
    }
    // A gate that lets every loop closure in: the revisions (every 5 gate
    // decisions, and one at the end) take the false ones out again.
    ReplayRobust<SimulatedGraph2d>(2, FalseLoopClosureOptions::Mode::kRandom,
                                   seed, 5, /*open_gate=*/true);
    ReplayRobust<SimulatedGraph3d>(3, FalseLoopClosureOptions::Mode::kRandom,
                                   seed, 5, /*open_gate=*/true);
  }
}

// Robust mode with GPS-like priors (a prior on every 10th pose, its
// rotation free: information 1e-6) and false loop closures: the gate alone
// (no revision) keeps out exactly the false ones and no prior, and the
// replay ends at the clean graph's batch optimum with its priors. A prior's
// pose arrives first, then the prior, as cbpgo_incremental replays a file.
// Before the gate's path avoided the ground, the first of these graphs kept
// out 30 true loop closures and 39 priors (f 53x).
template <typename Graph>
void ReplayRobustWithPriors(int dimension, int num_poses, uint64_t seed) {
  constexpr int kDimension =
      std::is_same_v<Graph, SimulatedGraph2d> ? 2 : 3;
  using Constraints = decltype(Graph::constraints);
  using Poses = decltype(Graph::ground_truth);
  Graph graph;
  std::string error;
  ASSERT_TRUE(SimulateForReplay(dimension, num_poses, seed, &graph, &error))
      << error;
  GpsPriorOptions gps;
  gps.every = 10;
  gps.seed = seed;
  const auto priors = GpsPriors(graph.ground_truth, gps);
  std::vector<int> prior_at(num_poses, -1);
  for (size_t p = 0; p < priors.size(); ++p) prior_at[priors[p].id] = p;
  const Constraints& clean = graph.constraints;
  Constraints corrupted = clean;
  FalseLoopClosureOptions outliers;
  outliers.num_outliers = 20;
  outliers.seed = seed;
  std::vector<int> false_edges;
  ASSERT_TRUE(AddFalseLoopClosures(outliers, &corrupted, &false_edges, &error))
      << error;
  SolverOptions batch_options;
  batch_options.step_tolerance = batch_options.constraint_tolerance = 1e-7;
  Poses optimum;
  SolverSummary batch;
  ASSERT_TRUE(Solve(batch_options, clean, priors, &optimum, &batch));

  IncrementalSolverOptions options;
  options.step_tolerance = options.constraint_tolerance = 1e-7;
  options.predicted_convergence = false;
  options.robust = true;
  options.robust_revise_every = 0;
  IncrementalSolver<kDimension> solver(options);
  ASSERT_TRUE(solver.AddPose(0, typename Poses::mapped_type(), &error));
  std::vector<int> edge_of_arrival;  // -1: a prior
  for (const Arrival& arrival : ArrivalOrder(EdgeEndpoints(corrupted))) {
    for (const int k : arrival.constraints) {
      ASSERT_TRUE(solver.AddConstraint(corrupted[k], &error)) << error;
      edge_of_arrival.push_back(k);
    }
    if (prior_at[arrival.id] >= 0) {
      ASSERT_TRUE(solver.AddPrior(priors[prior_at[arrival.id]], &error))
          << error;
      edge_of_arrival.push_back(-1);
    }
    IncrementalSolverSummary summary;
    ASSERT_TRUE(solver.Optimize(&summary)) << summary.message;
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.FullReport();
  }
  std::vector<int> rejected;
  for (const int arrival : solver.rejected_arrivals()) {
    rejected.push_back(edge_of_arrival[arrival]);
  }
  std::sort(rejected.begin(), rejected.end());
  EXPECT_EQ(rejected, false_edges);
  EXPECT_NEAR(solver.cost(), batch.final_cost, 1e-6 * batch.final_cost);
  EXPECT_LT(testing::MaxTranslationError(solver.poses(), optimum), 1e-4);
}

TEST(IncrementalSolver, RobustTakesPriors) {
  for (const uint64_t seed : {1, 2}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    ReplayRobustWithPriors<SimulatedGraph2d>(2, 1000, seed);
    ReplayRobustWithPriors<SimulatedGraph3d>(3, 300, seed);
  }
}

// A new pose with its odometry edge: composed in O(1), no SQP.
TEST(IncrementalSolver, NewPoseIsComposedWithoutSolving) {
  IncrementalSolver2d solver(IncrementalSolverOptions{});
  std::string error;
  Pose2d anchor;
  anchor.x = 1.0;
  anchor.yaw_radians = M_PI / 2;
  ASSERT_TRUE(solver.AddPose(7, anchor, &error));
  Constraint2d odometry;
  odometry.id_begin = 7;
  odometry.id_end = 8;
  odometry.x = 2.0;
  IncrementalSolverSummary summary;
  ASSERT_TRUE(solver.Update({odometry}, {}, &summary));
  EXPECT_FALSE(summary.optimized);
  EXPECT_EQ(summary.num_new_poses, 2);  // the anchor joined since no update
  EXPECT_EQ(summary.num_loop_closures, 0);
  EXPECT_EQ(solver.newest_id(), 8);
  EXPECT_NEAR(solver.NewestPose().x, 1.0, 1e-12);
  EXPECT_NEAR(solver.NewestPose().y, 2.0, 1e-12);
  EXPECT_NEAR(solver.NewestPose().yaw_radians, M_PI / 2, 1e-12);
  // A reversed edge brings a pose too: 9 -> 8 measures T_9^-1 T_8.
  Constraint2d reversed;
  reversed.id_begin = 9;
  reversed.id_end = 8;
  reversed.x = -1.0;
  ASSERT_TRUE(solver.Update({reversed}, {}, &summary));
  EXPECT_EQ(solver.newest_id(), 9);
  EXPECT_NEAR(solver.NewestPose().x, 1.0, 1e-12);
  EXPECT_NEAR(solver.NewestPose().y, 3.0, 1e-12);
  EXPECT_EQ(solver.cost(), 0.0);
}

// A constraint between two poses not yet in the graph waits, then joins
// (with the poses it brings) when one of them does; same optimum as batch.
TEST(IncrementalSolver, PendingConstraintsJoinWhenReached) {
  MapOfPoses2d truth;
  VectorOfConstraints2d constraints;
  testing::RandomPoseGraph(NoisyGraph(9), &truth, &constraints);
  // Every constraint that does not touch the anchor 0 first, high ids
  // first: all of them wait; then those of vertex 0 bring the rest in.
  VectorOfConstraints2d early;
  VectorOfConstraints2d late;
  for (auto it = constraints.rbegin(); it != constraints.rend(); ++it) {
    (it->id_begin == 0 || it->id_end == 0 ? late : early).push_back(*it);
  }
  IncrementalSolverOptions options;
  options.step_tolerance = options.constraint_tolerance = 1e-7;
  IncrementalSolver2d solver(options);
  std::string error;
  ASSERT_TRUE(solver.AddPose(0, Pose2d(), &error));
  for (const Constraint2d& c : early) {
    ASSERT_TRUE(solver.AddConstraint(c, &error)) << error;
  }
  EXPECT_EQ(solver.num_pending_constraints(), static_cast<int>(early.size()));
  EXPECT_EQ(solver.poses().size(), 1u);
  IncrementalSolverSummary summary;
  ASSERT_TRUE(solver.Update(late, {}, &summary));
  ASSERT_TRUE(summary.converged()) << summary.FullReport();
  EXPECT_EQ(solver.num_pending_constraints(), 0);
  EXPECT_EQ(solver.constraints().size(), constraints.size());
  ExpectValidBasis(solver, options.constraint_tolerance);
  SolverOptions batch_options;
  batch_options.step_tolerance = batch_options.constraint_tolerance = 1e-7;
  MapOfPoses2d optimum;
  SolverSummary batch_summary;
  ASSERT_TRUE(Solve(batch_options, constraints, &optimum, &batch_summary));
  EXPECT_NEAR(solver.cost(), batch_summary.final_cost,
              1e-9 * (1.0 + batch_summary.final_cost));
  EXPECT_LT(testing::MaxTranslationError(solver.poses(), optimum), 1e-6);
}

TEST(IncrementalSolver, InvalidUpdateChangesNothing) {
  MapOfPoses truth;
  VectorOfConstraints constraints;
  testing::RandomPoseGraph(NoisyGraph(2), &truth, &constraints);
  IncrementalSolver3d solver(IncrementalSolverOptions{});
  IncrementalSolverSummary summary;
  const VectorOfConstraints first(constraints.begin(),
                                  constraints.begin() + 10);
  ASSERT_TRUE(solver.Update(first, {}, &summary));
  const MapOfPoses before = solver.poses();
  VectorOfConstraints bad(constraints.begin() + 10, constraints.begin() + 12);
  bad[1].information(2, 2) = -1.0;  // not positive definite
  EXPECT_FALSE(solver.Update(bad, {}, &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::INVALID_INPUT);
  EXPECT_NE(summary.message.find("new constraint 1"), std::string::npos)
      << summary.message;
  EXPECT_EQ(solver.constraints().size(), 10u);
  EXPECT_EQ(solver.poses().size(), before.size());
  MapOfPoses duplicate;
  duplicate[3] = Pose3d();
  EXPECT_FALSE(solver.Update({}, duplicate, &summary));
  EXPECT_NE(summary.message.find("pose 3"), std::string::npos);
  std::string error;
  EXPECT_TRUE(IncrementalSolverOptions{}.IsValid(&error)) << error;
  IncrementalSolverOptions invalid;
  invalid.step_tolerance = 0.0;
  EXPECT_FALSE(invalid.IsValid(&error));
  IncrementalSolverOptions negative_ratio;
  negative_ratio.relinearization_ratio = -0.1;
  EXPECT_FALSE(negative_ratio.IsValid(&error));
  EXPECT_NE(error.find("relinearization_ratio"), std::string::npos) << error;
}

// Replaying a dataset reaches the batch optimum f* (REFERENCE.md); at
// checkpoints the estimate is the batch optimum of the graph so far and the
// basis weight is within 10% of the exact minimum cycle basis'.
template <int kDimension, typename Graph>
void ReplayDataset(const Graph& graph, double f_star, int checkpoints) {
  using Solver = IncrementalSolver<kDimension>;
  const std::vector<Arrival> arrivals =
      ArrivalOrder(EdgeEndpoints(graph.constraints));
  Solver solver(IncrementalSolverOptions{});
  std::string error;
  const auto anchor = graph.poses.find(arrivals.front().id);
  ASSERT_TRUE(solver.AddPose(arrivals.front().id,
                             anchor == graph.poses.end()
                                 ? typename Solver::Pose()
                                 : anchor->second,
                             &error));
  typename Solver::Constraints prefix;
  int repairs = 0;
  for (size_t a = 0; a < arrivals.size(); ++a) {
    typename Solver::Constraints arriving;
    for (const int k : arrivals[a].constraints) {
      arriving.push_back(graph.constraints[k]);
      prefix.push_back(graph.constraints[k]);
    }
    IncrementalSolverSummary summary;
    ASSERT_TRUE(solver.Update(arriving, typename Solver::Poses(), &summary))
        << summary.message;
    ASSERT_TRUE(summary.converged()) << "arrival " << a << "\n"
                                     << summary.FullReport();
    repairs += summary.num_basis_repairs;
    const size_t every = std::max<size_t>(1, arrivals.size() / checkpoints);
    if ((a + 1) % every == 0 && a + 1 < arrivals.size()) {
      typename Solver::Poses optimum;
      SolverSummary batch;
      ASSERT_TRUE(Solve(SolverOptions(), prefix, &optimum, &batch));
      EXPECT_NEAR(solver.cost(), batch.final_cost,
                  1e-3 * batch.final_cost + 1e-9)
          << "arrival " << a;
      mcb::MinimumCycleBasisOptions mcb_options;
      mcb::MinimumCycleBasisSummary mcb_summary;
      mcb::MinimumCycleBasis(solver.cycle_basis().graph(), mcb_options,
                             &mcb_summary);
      ASSERT_TRUE(mcb_summary.success);
      EXPECT_LE(solver.cycle_basis().total_weight(),
                1.1 * mcb_summary.total_weight)
          << "arrival " << a;
    }
  }
  ExpectValidBasis(solver, IncrementalSolverOptions().constraint_tolerance);
  EXPECT_EQ(repairs, solver.cycle_basis().num_repairs());
  EXPECT_LE(solver.cost(), f_star * (1.0 + 1e-4));
  EXPECT_GE(solver.cost(), f_star * (1.0 - 1e-4));
}

void ReplayDataset(const char* file, double f_star, int checkpoints) {
  PoseGraphFile graph;
  std::string error;
  ASSERT_TRUE(ReadPoseGraphFile(testing::DatasetPath(file), &graph, &error))
      << error;
  if (graph.dimension == 2) {
    ReplayDataset<2>(graph.graph2d, f_star, checkpoints);
  } else {
    ReplayDataset<3>(graph.graph3d, f_star, checkpoints);
  }
}

TEST(IncrementalSolverDataset, MitReachesFStar) {
  CBPGO_REQUIRE_DATASET("MIT.g2o");
  ReplayDataset("MIT.g2o", 41.20694705, 5);
}

TEST(IncrementalSolverDataset, IntelReachesFStar) {
  CBPGO_REQUIRE_DATASET("intel.g2o");
  ReplayDataset("intel.g2o", 45.00423309, 5);
}

TEST(IncrementalSolverDataset, SmallGrid3dReachesFStar) {
  CBPGO_REQUIRE_DATASET("smallGrid3D.g2o");
  ReplayDataset("smallGrid3D.g2o", 1035.850665, 5);
}

}  // namespace
}  // namespace cbpgo
