// Solve is re-entrant: several solves on different graphs at once, from
// different std::threads, give bitwise the results of the same solves run one
// after the other. Also built with ThreadSanitizer (cmake/sanitize.sh thread,
// docs/hardening.md), which checks that no data is shared unsynchronized
// between the solves or inside their own thread pools.

#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "cbpgo/ceres_adapter/marginal_covariance.h"
#include "cbpgo/ceres_adapter/robust_loss.h"
#include "cbpgo/simulation.h"
#include "cbpgo/solver.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

// One solve and everything it returns that must repeat bit for bit.
struct Job {
  int dimension = 2;
  SolverOptions options;
  VectorOfConstraints2d constraints2d;
  VectorOfConstraints constraints3d;
  bool covariances = false;  // also ComputeCovariances at the result

  // Outputs.
  bool solved = false;
  MapOfPoses2d poses2d;
  MapOfPoses poses3d;
  MapOfCovariances2d covariances2d;
  MapOfCovariances covariances3d;
  TerminationType termination = TerminationType::INVALID_INPUT;
  double final_cost = 0.0;
  int iterations = 0;
  std::vector<int> rejected_edges;

  void Run() {
    SolverSummary summary;
    CovarianceSummary covariance_summary;
    if (dimension == 2) {
      poses2d.clear();
      solved = Solve(options, constraints2d, &poses2d, &summary);
      if (covariances) {
        ComputeCovariances(CovarianceOptions{options.num_threads},
                           constraints2d, poses2d, {}, &covariances2d,
                           &covariance_summary);
      }
    } else {
      poses3d.clear();
      solved = Solve(options, constraints3d, &poses3d, &summary);
      if (covariances) {
        ComputeCovariances(CovarianceOptions{options.num_threads},
                           constraints3d, poses3d, {}, &covariances3d,
                           &covariance_summary);
      }
    }
    termination = summary.termination_type;
    final_cost = summary.final_cost;
    iterations = summary.iterations;
    rejected_edges = summary.rejected_edges;
  }
};

template <typename Map>
bool BitwiseEqual(const Map& a, const Map& b) {
  if (a.size() != b.size()) return false;
  for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j) {
    if (i->first != j->first) return false;
    if (std::memcmp(&i->second, &j->second, sizeof(i->second)) != 0) {
      return false;
    }
  }
  return true;
}

void ExpectSameResult(const Job& concurrent, const Job& sequential,
                      const std::string& what) {
  EXPECT_EQ(concurrent.solved, sequential.solved) << what;
  EXPECT_EQ(concurrent.termination, sequential.termination) << what;
  EXPECT_EQ(std::memcmp(&concurrent.final_cost, &sequential.final_cost,
                        sizeof(double)),
            0)
      << what << ": " << concurrent.final_cost << " vs "
      << sequential.final_cost;
  EXPECT_EQ(concurrent.iterations, sequential.iterations) << what;
  EXPECT_EQ(concurrent.rejected_edges, sequential.rejected_edges) << what;
  EXPECT_TRUE(BitwiseEqual(concurrent.poses2d, sequential.poses2d)) << what;
  EXPECT_TRUE(BitwiseEqual(concurrent.poses3d, sequential.poses3d)) << what;
  EXPECT_TRUE(BitwiseEqual(concurrent.covariances2d, sequential.covariances2d))
      << what;
  EXPECT_TRUE(BitwiseEqual(concurrent.covariances3d, sequential.covariances3d))
      << what;
}

std::vector<Job> MakeJobs() {
  SimulationOptions simulation;
  simulation.num_poses = 150;
  simulation.cycle_ratio = 0.1;
  simulation.translation_noise = 0.05;
  simulation.rotation_noise = 0.01;
  std::string error;
  simulation.dimension = 2;
  simulation.seed = 1;
  SimulatedGraph2d graph2d;
  EXPECT_TRUE(Simulate(simulation, &graph2d, &error)) << error;
  simulation.seed = 2;
  SimulatedGraph2d other2d;
  EXPECT_TRUE(Simulate(simulation, &other2d, &error)) << error;
  simulation.dimension = 3;
  simulation.num_poses = 100;
  simulation.seed = 3;
  SimulatedGraph3d graph3d;
  EXPECT_TRUE(Simulate(simulation, &graph3d, &error)) << error;
  simulation.seed = 4;
  SimulatedGraph3d other3d;
  EXPECT_TRUE(Simulate(simulation, &other3d, &error)) << error;

  std::vector<Job> jobs;
  auto add2d = [&](const VectorOfConstraints2d& constraints, Method method) {
    jobs.emplace_back();
    jobs.back().dimension = 2;
    jobs.back().constraints2d = constraints;
    jobs.back().options.method = method;
    return &jobs.back();
  };
  auto add3d = [&](const VectorOfConstraints& constraints, Method method) {
    jobs.emplace_back();
    jobs.back().dimension = 3;
    jobs.back().constraints3d = constraints;
    jobs.back().options.method = method;
    return &jobs.back();
  };
  // CB with two threads of its own (basis and assembly are thread-count
  // independent); VB with one (Ceres' parallel cost sums are not).
  add2d(graph2d.constraints, Method::kCycleBasedMinimumBasis)
      ->options.num_threads = 2;
  add2d(other2d.constraints, Method::kVertexBased)->options.num_threads = 1;
  Job* robust = add2d(graph2d.constraints, Method::kCycleBasedMinimumBasis);
  robust->options.num_threads = 1;
  robust->options.robust.enabled = true;
  Job* loss = add2d(other2d.constraints, Method::kCycleBasedFundamentalBasis);
  loss->options.num_threads = 1;
  EXPECT_TRUE(MakeLossFunction("geman_mcclure", 0.0,
                               &loss->options.loss_function, &error))
      << error;
  Job* cb3d = add3d(graph3d.constraints, Method::kCycleBasedMinimumBasis);
  cb3d->options.num_threads = 2;
  cb3d->covariances = true;
  Job* vb3d = add3d(other3d.constraints, Method::kVertexBased);
  vb3d->options.num_threads = 1;
  vb3d->covariances = true;
  add3d(graph3d.constraints, Method::kCycleBasedFundamentalBasis)
      ->options.num_threads = 1;
  Job* chordal = add3d(other3d.constraints, Method::kVertexBased);
  chordal->options.num_threads = 1;
  chordal->options.initialization = Initialization::kChordal;
  return jobs;
}

TEST(SolverConcurrency, ConcurrentSolvesMatchSequentialOnesBitwise) {
  std::vector<Job> sequential = MakeJobs();
  for (Job& job : sequential) {
    job.Run();
    ASSERT_TRUE(job.solved);
  }
  for (int round = 0; round < 2; ++round) {
    std::vector<Job> concurrent = MakeJobs();
    std::vector<std::thread> threads;
    for (Job& job : concurrent) threads.emplace_back([&job] { job.Run(); });
    for (std::thread& thread : threads) thread.join();
    for (size_t i = 0; i < concurrent.size(); ++i) {
      ExpectSameResult(concurrent[i], sequential[i],
                       "round " + std::to_string(round) + ", job " +
                           std::to_string(i) + " (" +
                           MethodToString(concurrent[i].options.method) + ", " +
                           std::to_string(concurrent[i].dimension) + "D)");
    }
  }
}

// One loss object shared by solves on several threads (solver.h: a loss
// must be safe to evaluate concurrently; Ceres' are).
TEST(SolverConcurrency, OneLossFunctionServesConcurrentSolves) {
  std::vector<Job> jobs = MakeJobs();
  std::shared_ptr<const ceres::LossFunction> shared;
  std::string error;
  ASSERT_TRUE(MakeLossFunction("cauchy", 0.0, &shared, &error)) << error;
  std::vector<Job> selected;
  for (Job& job : jobs) {
    if (job.options.robust.enabled) continue;
    job.options.loss_function = shared;
    job.covariances = false;
    selected.push_back(job);
  }
  std::vector<Job> sequential = selected;
  for (Job& job : sequential) job.Run();
  std::vector<std::thread> threads;
  for (Job& job : selected) threads.emplace_back([&job] { job.Run(); });
  for (std::thread& thread : threads) thread.join();
  for (size_t i = 0; i < selected.size(); ++i) {
    ExpectSameResult(selected[i], sequential[i], "job " + std::to_string(i));
  }
}

}  // namespace
}  // namespace cbpgo
