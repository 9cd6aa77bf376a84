#include "cbpgo/ceres_adapter/vertex_based_solver.h"

#include <cmath>
#include <random>
#include <vector>

#include "cbpgo/geometry/conversions.h"
#include "cbpgo/objective.h"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

using Vector6d = Eigen::Matrix<double, 6, 1>;

constexpr double kPi = 3.14159265358979323846;

// What differs between the 2D and the 3D tests.
struct Dim3 {
  using Poses = MapOfPoses;
  using Constraints = VectorOfConstraints;
  using Group = SE3<double>;
  using Tangent = Vector6d;
  static Group ToGroup(const Pose3d& pose) { return ToSE3(pose); }
  static Pose3d ToPose(const Group& g) { return ToPose3d(g); }
  // Rotations of any angle, translations over a large region.
  static Group RandomPose(std::mt19937* /*rng*/) {
    return Group(Eigen::Quaterniond::UnitRandom(),
                 20.0 * Eigen::Vector3d::Random());
  }
  static Constraint3d MakeConstraint(int i, int j, const Group& z,
                                     std::mt19937* rng) {
    std::normal_distribution<double> normal;
    Constraint3d c;
    c.id_begin = i;
    c.id_end = j;
    c.t_be = ToPose3d(z);
    Eigen::Matrix<double, 6, 6> a;
    for (int d = 0; d < 36; ++d) a.data()[d] = 0.3 * normal(*rng);
    c.information =
        a * a.transpose() + 2.0 * Eigen::Matrix<double, 6, 6>::Identity();
    return c;
  }
};

struct Dim2 {
  using Poses = MapOfPoses2d;
  using Constraints = VectorOfConstraints2d;
  using Group = SE2<double>;
  using Tangent = Eigen::Vector3d;
  static Group ToGroup(const Pose2d& pose) { return ToSE2(pose); }
  static Pose2d ToPose(const Group& g) { return ToPose2d(g); }
  static Group RandomPose(std::mt19937* rng) {
    std::uniform_real_distribution<double> angle(-kPi, kPi);
    return Group(angle(*rng), 20.0 * Eigen::Vector2d::Random());
  }
  static Constraint2d MakeConstraint(int i, int j, const Group& z,
                                     std::mt19937* /*rng*/) {
    Constraint2d c;
    c.id_begin = i;
    c.id_end = j;
    c.x = z.translation().x();
    c.y = z.translation().y();
    c.yaw_radians = z.theta();
    c.information << 3.0, 0.5, -0.2, 0.5, 2.0, 0.3, -0.2, 0.3, 4.0;
    return c;
  }
};

template <typename Dim>
typename Dim::Tangent RandomTangent(double sigma, std::mt19937* rng) {
  std::normal_distribution<double> normal;
  typename Dim::Tangent xi;
  for (int d = 0; d < xi.size(); ++d) xi(d) = sigma * normal(*rng);
  return xi;
}

// A random graph: a chain 0-1-...-(n-1) plus loop closures, and measurements
// the exact relative poses of the truth (noise_sigma = 0) or perturbed by
// Exp(noise) on the right; non-diagonal information matrices.
template <typename Dim>
struct Graph {
  typename Dim::Poses truth;
  typename Dim::Constraints constraints;
};

template <typename Dim>
Graph<Dim> RandomGraph(int n, int num_loops, double noise_sigma,
                       unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> vertex(0, n - 1);
  Graph<Dim> graph;
  for (int i = 0; i < n; ++i) {
    graph.truth[i] = Dim::ToPose(Dim::RandomPose(&rng));
  }
  const auto add = [&](int i, int j) {
    const typename Dim::Group z =
        Dim::ToGroup(graph.truth.at(i)).Inverse() *
        Dim::ToGroup(graph.truth.at(j)) *
        Dim::Group::Exp(RandomTangent<Dim>(noise_sigma, &rng));
    graph.constraints.push_back(Dim::MakeConstraint(i, j, z, &rng));
  };
  for (int i = 0; i + 1 < n; ++i) add(i, i + 1);
  for (int k = 0; k < num_loops; ++k) {
    const int i = vertex(rng);
    const int j = vertex(rng);
    if (i != j) add(i, j);
  }
  return graph;
}

// The truth perturbed by Exp(xi), |xi| ~ sigma, except the anchor 0.
template <typename Dim>
typename Dim::Poses Perturbed(const typename Dim::Poses& truth, double sigma,
                              unsigned seed) {
  std::mt19937 rng(seed);
  typename Dim::Poses poses = truth;
  for (auto& [id, pose] : poses) {
    if (id == 0) continue;
    pose = Dim::ToPose(Dim::ToGroup(pose) *
                       Dim::Group::Exp(RandomTangent<Dim>(sigma, &rng)));
  }
  return poses;
}

template <typename Dim>
double MaxPoseError(const typename Dim::Poses& a,
                    const typename Dim::Poses& b) {
  double worst = 0.0;
  for (const auto& [id, pose] : a) {
    worst = std::max(
        worst,
        (Dim::ToGroup(pose).Inverse() * Dim::ToGroup(b.at(id))).Log().norm());
  }
  return worst;
}

// The gradient of f with respect to the right perturbations of every pose
// except the anchor 0, by central differences.
template <typename Dim>
Eigen::VectorXd NumericGradient(const typename Dim::Poses& poses,
                                const typename Dim::Constraints& constraints) {
  using Tangent = typename Dim::Tangent;
  constexpr double kStep = 1e-6;
  const int tangent_size = Tangent::RowsAtCompileTime;
  Eigen::VectorXd gradient((poses.size() - 1) * tangent_size);
  int row = 0;
  for (const auto& [id, pose] : poses) {
    if (id == 0) continue;
    for (int d = 0; d < tangent_size; ++d) {
      typename Dim::Poses plus = poses;
      typename Dim::Poses minus = poses;
      const Tangent step = kStep * Tangent::Unit(d);
      plus[id] = Dim::ToPose(Dim::ToGroup(pose) * Dim::Group::Exp(step));
      minus[id] = Dim::ToPose(Dim::ToGroup(pose) * Dim::Group::Exp(-step));
      gradient(row++) =
          (Objective(plus, constraints) - Objective(minus, constraints)) /
          (2.0 * kStep);
    }
  }
  return gradient;
}

class VertexBasedSolverTest : public ::testing::TestWithParam<bool> {
 protected:
  SolverOptions Options() const {
    SolverOptions options;
    options.method = Method::kVertexBased;
    options.levenberg_marquardt = GetParam();
    options.num_threads = 1;
    return options;
  }
};

TEST_P(VertexBasedSolverTest, NoiseFree3dConvergesToTheTruth) {
  const Graph<Dim3> graph = RandomGraph<Dim3>(40, 25, 0.0, 1);
  MapOfPoses poses = Perturbed<Dim3>(graph.truth, 0.1, 2);
  SolverOptions options = Options();
  options.step_tolerance = 1e-10;
  SolverSummary summary;
  ASSERT_TRUE(SolveVertexBased(options, graph.constraints, 0, &poses, &summary))
      << summary.message;
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE)
      << summary.message;
  EXPECT_GT(summary.initial_cost, 1.0);
  EXPECT_LT(summary.final_cost, 1e-16);
  EXPECT_LT(MaxPoseError<Dim3>(poses, graph.truth), 1e-8);
  // The anchor is held exactly.
  EXPECT_EQ(poses.at(0).p, graph.truth.at(0).p);
  EXPECT_EQ(poses.at(0).q.coeffs(), graph.truth.at(0).q.coeffs());
}

TEST_P(VertexBasedSolverTest, NoiseFree2dConvergesToTheTruth) {
  const Graph<Dim2> graph = RandomGraph<Dim2>(40, 25, 0.0, 3);
  MapOfPoses2d poses = Perturbed<Dim2>(graph.truth, 0.1, 4);
  SolverOptions options = Options();
  options.step_tolerance = 1e-10;
  SolverSummary summary;
  ASSERT_TRUE(SolveVertexBased(options, graph.constraints, 0, &poses, &summary))
      << summary.message;
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE);
  EXPECT_GT(summary.initial_cost, 1.0);
  EXPECT_LT(summary.final_cost, 1e-16);
  EXPECT_LT(MaxPoseError<Dim2>(poses, graph.truth), 1e-8);
  EXPECT_EQ(poses.at(0).x, graph.truth.at(0).x);
  EXPECT_EQ(poses.at(0).yaw_radians, graph.truth.at(0).yaw_radians);
}

TEST_P(VertexBasedSolverTest, Noisy3dReachesAStationaryPoint) {
  const Graph<Dim3> graph = RandomGraph<Dim3>(15, 10, 0.05, 5);
  MapOfPoses poses = Perturbed<Dim3>(graph.truth, 0.05, 6);
  const Eigen::VectorXd initial_gradient =
      NumericGradient<Dim3>(poses, graph.constraints);
  SolverOptions options = Options();
  options.step_tolerance = 1e-9;
  options.max_num_iterations = 100;
  std::vector<IterationSummary> seen;
  options.iteration_callback = [&](const IterationSummary& line) {
    seen.push_back(line);
  };
  SolverSummary summary;
  ASSERT_TRUE(
      SolveVertexBased(options, graph.constraints, 0, &poses, &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_GT(summary.final_cost, 1e-3);  // noisy: no exact solution
  EXPECT_NEAR(summary.final_cost, Objective(poses, graph.constraints), 1e-12);
  const Eigen::VectorXd gradient =
      NumericGradient<Dim3>(poses, graph.constraints);
  EXPECT_LT(gradient.lpNorm<Eigen::Infinity>(),
            1e-6 * initial_gradient.lpNorm<Eigen::Infinity>())
      << gradient.transpose();

  // The trace: iteration 0 is the initial point, costs are f = 2 x Ceres'
  // cost and never increase, the last one is the final cost, the callback
  // saw every line.
  ASSERT_EQ(static_cast<int>(summary.iterations_log.size()),
            summary.iterations + 1);
  ASSERT_EQ(seen.size(), summary.iterations_log.size());
  EXPECT_EQ(summary.iterations_log[0].iteration, 0);
  EXPECT_EQ(summary.iterations_log[0].step_norm, 0.0);
  EXPECT_NEAR(summary.iterations_log[0].cost, summary.initial_cost,
              1e-10 * summary.initial_cost);
  EXPECT_NEAR(summary.iterations_log.back().cost, summary.final_cost,
              1e-10 * summary.initial_cost);
  for (size_t i = 1; i < summary.iterations_log.size(); ++i) {
    EXPECT_LE(summary.iterations_log[i].cost,
              summary.iterations_log[i - 1].cost * (1 + 1e-12));
    EXPECT_EQ(seen[i].iteration, static_cast<int>(i));
  }
  EXPECT_LT(summary.iterations_log.back().step_norm, options.step_tolerance);
}

TEST_P(VertexBasedSolverTest, Noisy2dReachesAStationaryPoint) {
  const Graph<Dim2> graph = RandomGraph<Dim2>(15, 10, 0.05, 7);
  MapOfPoses2d poses = Perturbed<Dim2>(graph.truth, 0.05, 8);
  const Eigen::VectorXd initial_gradient =
      NumericGradient<Dim2>(poses, graph.constraints);
  SolverOptions options = Options();
  options.step_tolerance = 1e-9;
  options.max_num_iterations = 100;
  SolverSummary summary;
  ASSERT_TRUE(
      SolveVertexBased(options, graph.constraints, 0, &poses, &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE);
  EXPECT_LT(summary.final_cost, summary.initial_cost);
  EXPECT_GT(summary.final_cost, 1e-3);
  const Eigen::VectorXd gradient =
      NumericGradient<Dim2>(poses, graph.constraints);
  EXPECT_LT(gradient.lpNorm<Eigen::Infinity>(),
            1e-6 * initial_gradient.lpNorm<Eigen::Infinity>())
      << gradient.transpose();
}

TEST_P(VertexBasedSolverTest, StopsAtTheIterationLimit) {
  const Graph<Dim3> graph = RandomGraph<Dim3>(20, 10, 0.05, 9);
  MapOfPoses poses = Perturbed<Dim3>(graph.truth, 0.3, 10);
  SolverOptions options = Options();
  options.max_num_iterations = 1;
  options.step_tolerance = 1e-12;
  SolverSummary summary;
  ASSERT_TRUE(
      SolveVertexBased(options, graph.constraints, 0, &poses, &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::NO_CONVERGENCE);
  EXPECT_EQ(summary.iterations, 1);
  EXPECT_TRUE(summary.IsSolutionUsable());
  EXPECT_LT(summary.final_cost, summary.initial_cost);
}

TEST_P(VertexBasedSolverTest, TheDefaultStepRuleStopsEarly) {
  // Sec. IX: |dx| < 1e-3 stops the run long before 50 iterations.
  const Graph<Dim3> graph = RandomGraph<Dim3>(20, 10, 0.01, 11);
  MapOfPoses poses = Perturbed<Dim3>(graph.truth, 0.05, 12);
  SolverSummary summary;
  ASSERT_TRUE(
      SolveVertexBased(Options(), graph.constraints, 0, &poses, &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::CONVERGENCE);
  EXPECT_LT(summary.iterations, 20);
  EXPECT_LT(summary.iterations_log.back().step_norm, 1e-3);
  for (size_t i = 1; i + 1 < summary.iterations_log.size(); ++i) {
    const IterationSummary& line = summary.iterations_log[i];
    // Earlier accepted steps were at least the tolerance (rejected ones: 0).
    EXPECT_TRUE(line.step_norm >= 1e-3 || line.step_norm == 0.0) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(LevenbergMarquardtAndGaussNewton,
                         VertexBasedSolverTest, ::testing::Bool(),
                         [](const ::testing::TestParamInfo<bool>& info) {
                           return info.param ? "LevenbergMarquardt"
                                             : "GaussNewton";
                         });

TEST(VertexBasedSolverInputTest, RejectsAnInformationMatrixThatIsNotSPD) {
  Graph<Dim3> graph = RandomGraph<Dim3>(5, 2, 0.0, 13);
  graph.constraints[2].information(4, 4) = -1.0;
  MapOfPoses poses = graph.truth;
  SolverSummary summary;
  EXPECT_FALSE(SolveVertexBased(SolverOptions(), graph.constraints, 0, &poses,
                                &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::INVALID_INPUT);
  EXPECT_NE(summary.message.find("constraint 2 (2 -> 3)"), std::string::npos)
      << summary.message;
  EXPECT_EQ(MaxPoseError<Dim3>(poses, graph.truth), 0.0);
}

TEST(VertexBasedSolverInputTest, RejectsAVertexWithoutInitialPose) {
  const Graph<Dim2> graph = RandomGraph<Dim2>(5, 0, 0.0, 14);
  MapOfPoses2d poses = graph.truth;
  poses.erase(3);
  SolverSummary summary;
  EXPECT_FALSE(SolveVertexBased(SolverOptions(), graph.constraints, 0, &poses,
                                &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::INVALID_INPUT);
  EXPECT_NE(summary.message.find("vertex 3"), std::string::npos);
}

TEST(VertexBasedSolverInputTest, SelfLoopsContributeTheirConstant) {
  Graph<Dim2> graph = RandomGraph<Dim2>(6, 3, 0.0, 15);
  Constraint2d loop;
  loop.id_begin = loop.id_end = 2;
  loop.x = 0.5;  // Z != identity: constant residual Log(Z^-1)
  graph.constraints.push_back(loop);
  MapOfPoses2d poses = Perturbed<Dim2>(graph.truth, 0.05, 16);
  SolverOptions options;
  options.step_tolerance = 1e-10;
  SolverSummary summary;
  ASSERT_TRUE(
      SolveVertexBased(options, graph.constraints, 0, &poses, &summary));
  EXPECT_NEAR(summary.final_cost, 0.25, 1e-12);
  EXPECT_NEAR(summary.iterations_log.back().cost, 0.25, 1e-12);
  EXPECT_LT(MaxPoseError<Dim2>(poses, graph.truth), 1e-8);
}


TEST(VertexBasedSolverInputTest,
     NonFiniteInitialPosesAreAFailureWithCeresMessage) {
  const Graph<Dim3> graph = RandomGraph<Dim3>(6, 3, 0.0, 17);
  MapOfPoses poses = graph.truth;
  poses[4].p.x() = std::nan("");
  SolverSummary summary;
  ASSERT_TRUE(SolveVertexBased(SolverOptions(), graph.constraints, 0, &poses,
                               &summary));
  EXPECT_EQ(summary.termination_type, TerminationType::FAILURE);
  EXPECT_FALSE(summary.IsSolutionUsable());
  EXPECT_NE(summary.message.find("Ceres: "), std::string::npos)
      << summary.message;
}

TEST(VertexBasedSolverInputTest, ReportsThreadsAndStages) {
  const Graph<Dim2> graph = RandomGraph<Dim2>(10, 5, 0.01, 18);
  MapOfPoses2d poses = Perturbed<Dim2>(graph.truth, 0.05, 19);
  SolverOptions options;
  options.num_threads = 0;  // all cores
  SolverSummary summary;
  ASSERT_TRUE(
      SolveVertexBased(options, graph.constraints, 0, &poses, &summary));
  EXPECT_GE(summary.num_threads, 1);
  std::vector<std::string> stages;
  for (const auto& [name, seconds] : summary.stage_seconds) {
    stages.push_back(name);
    EXPECT_GE(seconds, 0.0);
  }
  EXPECT_EQ(stages, (std::vector<std::string>{"linearization", "factorization",
                                              "optimization"}));
  for (size_t i = 1; i < summary.iterations_log.size(); ++i) {
    EXPECT_GE(summary.iterations_log[i].seconds,
              summary.iterations_log[i - 1].seconds);
  }
}

}  // namespace
}  // namespace cbpgo
