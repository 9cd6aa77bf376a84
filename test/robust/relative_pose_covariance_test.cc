#include "cbpgo/robust/relative_pose_covariance.h"

#include "Eigen/Dense"
#include "cbpgo/objective.h"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/robust/robust_test_graphs.h"

namespace cbpgo {
namespace {

const std::vector<std::pair<int, int>> kEdges = {
    {0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}, {1, 3}, {2, 4}, {4, 2}};

// U H^-1 U^T with H and U from numeric Jacobians and a dense inverse; with
// `joint`, also that of the pairs' U stacked (their joint covariance).
template <typename Traits>
std::vector<typename Traits::Jacobian,
            Eigen::aligned_allocator<typename Traits::Jacobian>>
DenseCovariances(const typename Traits::Constraints& graph,
                 const typename Traits::Poses& poses, int anchor,
                 const std::vector<std::pair<int, int>>& pairs,
                 Eigen::MatrixXd* joint = nullptr) {
  using Group = typename Traits::Group;
  using Tangent = typename Traits::Tangent;
  constexpr int kDim = Traits::kTangentSize;
  std::vector<int> ids;
  for (const auto& [id, pose] : poses) {
    if (id != anchor) ids.push_back(id);
  }
  const int n = kDim * static_cast<int>(ids.size());
  auto perturbed = [&](const Eigen::VectorXd& x) {
    std::map<int, Group> t;
    for (const auto& [id, pose] : poses) t[id] = Traits::ToGroup(pose);
    for (size_t i = 0; i < ids.size(); ++i) {
      t[ids[i]] = t[ids[i]] * Group::Exp(Tangent(x.segment<kDim>(kDim * i)));
    }
    return t;
  };
  auto residuals = [&](const Eigen::VectorXd& x) {
    const auto t = perturbed(x);
    Eigen::VectorXd r(kDim * graph.size());
    for (size_t k = 0; k < graph.size(); ++k) {
      const auto& c = graph[k];
      const Tangent rk = (Traits::Measurement(c).Inverse() *
                          t.at(c.id_begin).Inverse() * t.at(c.id_end))
                             .Log();
      Eigen::LLT<typename Traits::Jacobian> llt(c.information);
      r.segment<kDim>(kDim * k) = llt.matrixU() * rk;  // S^T S = Omega
    }
    return r;
  };
  auto relative = [&](int a, int b, const Eigen::VectorXd& x) {
    const auto t0 = perturbed(Eigen::VectorXd::Zero(n));
    const auto t = perturbed(x);
    return Tangent(((t0.at(a).Inverse() * t0.at(b)).Inverse() *
                    t.at(a).Inverse() * t.at(b))
                       .Log());
  };
  Eigen::MatrixXd j(kDim * graph.size(), n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd h = Eigen::VectorXd::Zero(n);
    h(i) = 1e-6;
    j.col(i) = (residuals(h) - residuals(-h)) / 2e-6;
  }
  const Eigen::MatrixXd h_inverse = (j.transpose() * j).inverse();
  std::vector<typename Traits::Jacobian,
              Eigen::aligned_allocator<typename Traits::Jacobian>>
      covariances;
  Eigen::MatrixXd stacked(kDim * pairs.size(), n);
  for (size_t p = 0; p < pairs.size(); ++p) {
    const auto& [a, b] = pairs[p];
    Eigen::MatrixXd u(kDim, n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd h = Eigen::VectorXd::Zero(n);
      h(i) = 1e-6;
      u.col(i) = (relative(a, b, h) - relative(a, b, -h)) / 2e-6;
    }
    stacked.middleRows(kDim * p, kDim) = u;
    covariances.push_back(u * h_inverse * u.transpose());
  }
  if (joint != nullptr) *joint = stacked * h_inverse * stacked.transpose();
  return covariances;
}

// The poses composed from the measurements along a spanning tree (the
// robust rounds' start), the anchor 0 at the identity.
template <typename Traits>
typename Traits::Poses OdometryPoses(
    const typename Traits::Constraints& graph) {
  typename Traits::Poses poses;
  ComposeAlongTree(BuildSpanningTree(graph), Measurements(graph),
                   typename Traits::Pose(), &poses);
  return poses;
}

template <typename Traits>
void ExpectDense(const std::vector<std::pair<int, int>>& edges,
                 const std::vector<std::pair<int, int>>& pairs,
                 unsigned seed) {
  const auto graph =
      testing::RandomGraph<typename Traits::Constraints>(edges, seed);
  typename Traits::Poses poses = OdometryPoses<Traits>(graph);
  RelativePoseCovariance<Traits> covariance;
  std::string error;
  ASSERT_TRUE(covariance.Compute(graph, poses, 0, &error)) << error;
  Eigen::MatrixXd dense_joint;
  const std::vector<std::pair<int, int>> joint_pairs(
      pairs.begin(),
      pairs.begin() +
          std::min<size_t>(pairs.size(),
                           RelativePoseCovariance<Traits>::kMaxJointPairs));
  DenseCovariances<Traits>(graph, poses, 0, joint_pairs, &dense_joint);
  const Eigen::MatrixXd joint = covariance.JointCovariance(joint_pairs);
  EXPECT_LT((joint - dense_joint).norm(), 1e-5 * (1.0 + dense_joint.norm()))
      << "joint covariance, seed " << seed << "\n"
      << joint << "\n\n"
      << dense_joint;
  const auto dense = DenseCovariances<Traits>(graph, poses, 0, pairs);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto& [a, b] = pairs[i];
    const auto& expected = dense[i];
    const auto actual = covariance.Covariance(a, b);
    EXPECT_LT((actual - expected).norm(), 1e-5 * (1.0 + expected.norm()))
        << a << " -> " << b << " seed " << seed << "\n"
        << actual << "\n\n"
        << expected;
  }
  // The batched queries (several right-hand sides per solve, or the
  // selected inverse, on several threads): one at a time's numbers up to
  // rounding, and bit for bit the same on any number of threads.
  using Batch = std::vector<typename Traits::Jacobian,
                            Eigen::aligned_allocator<typename Traits::Jacobian>>;
  Batch one_thread;
  covariance.Covariances(pairs, 1, &one_thread);
  ASSERT_EQ(one_thread.size(), pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto single = covariance.Covariance(pairs[i].first, pairs[i].second);
    EXPECT_LT((one_thread[i] - single).norm(), 1e-10 * (1.0 + single.norm()))
        << "pair " << i;
  }
  Batch three_threads;
  covariance.Covariances(pairs, 3, &three_threads);
  ASSERT_EQ(three_threads.size(), pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(three_threads[i], one_thread[i]) << "pair " << i;
  }
  // A fresh factorization whose first queries run on three threads: the
  // selected inverse itself then runs on them, on disjoint subtrees (4-8 of
  // them on the larger graphs below, simplicial and supernodal).
  RelativePoseCovariance<Traits> fresh;
  ASSERT_TRUE(fresh.Compute(graph, poses, 0, &error)) << error;
  Batch fresh_threads;
  fresh.Covariances(pairs, 3, &fresh_threads);
  for (size_t i = 0; i < pairs.size(); ++i) {
    EXPECT_EQ(fresh_threads[i], one_thread[i]) << "pair " << i;
  }
}

const std::vector<std::pair<int, int>> kPairs = {
    {0, 3}, {2, 4}, {4, 1}, {3, 3}, {1, 0}, {4, 2}, {3, 1}};

template <typename Traits>
void ExpectDense(unsigned seed) {
  ExpectDense<Traits>(kEdges, kPairs, seed);
}

// A graph big enough for supernodes of several poses, an elimination tree
// of several levels and more queries than one batch: a chain of 40 poses
// with loop closures of several lengths.
template <typename Traits>
void ExpectDenseOnLargerGraph() {
  std::vector<std::pair<int, int>> edges, pairs;
  for (int i = 0; i + 1 < 40; ++i) edges.emplace_back(i, i + 1);
  for (int i = 0; i + 9 < 40; i += 3) edges.emplace_back(i, i + 9);
  for (int i = 1; i + 25 < 40; i += 4) edges.emplace_back(i + 25, i);
  // Pairs off the graph's pattern (forward solves in batches) and its own
  // edges (enough for the selected inverse).
  for (int i = 0; i < 40; i += 2) pairs.emplace_back(i, (7 * i + 5) % 40);
  pairs.insert(pairs.end(), edges.begin(), edges.end());
  ExpectDense<Traits>(edges, pairs, 7);
}

TEST(RelativePoseCovariance, EqualsDenseInverse2d) {
  for (unsigned seed = 1; seed <= 3; ++seed) ExpectDense<CycleTraits2d>(seed);
}

TEST(RelativePoseCovariance, EqualsDenseInverse3d) {
  for (unsigned seed = 1; seed <= 3; ++seed) ExpectDense<CycleTraits3d>(seed);
}

TEST(RelativePoseCovariance, EqualsDenseInverseOnLargerGraph2d) {
  ExpectDenseOnLargerGraph<CycleTraits2d>();
}

TEST(RelativePoseCovariance, EqualsDenseInverseOnLargerGraph3d) {
  ExpectDenseOnLargerGraph<CycleTraits3d>();
}

// A graph whose factor is dense enough for CHOLMOD's supernodal
// factorization (batched queries through BLAS): 40 poses, each tied to the
// next 1, 2, 3, 5 and 8.
template <typename Traits>
void ExpectDenseOnDenseGraph() {
  std::vector<std::pair<int, int>> edges, pairs;
  for (int i = 0; i < 40; ++i) {
    for (const int d : {1, 2, 3, 5, 8}) {
      if (i + d < 40) edges.emplace_back(i, i + d);
    }
  }
  for (int i = 0; i < 40; i += 3) pairs.emplace_back((11 * i + 3) % 40, i);
  pairs.insert(pairs.end(), edges.begin(), edges.begin() + 40);
  ExpectDense<Traits>(edges, pairs, 11);
}

TEST(RelativePoseCovariance, EqualsDenseInverseOnDenseGraph2d) {
  ExpectDenseOnDenseGraph<CycleTraits2d>();
}

TEST(RelativePoseCovariance, EqualsDenseInverseOnDenseGraph3d) {
  ExpectDenseOnDenseGraph<CycleTraits3d>();
}

// One object through graphs that grow on the same poses, as the robust
// rounds use it (a sparse factor keeps its last ordering while the fill
// stays close): each answer equals a fresh object's.
template <typename Traits>
void ExpectReusedEqualsFresh() {
  std::vector<std::pair<int, int>> edges, pairs;
  for (int i = 0; i + 1 < 60; ++i) edges.emplace_back(i, i + 1);
  const size_t chain = edges.size();
  for (int i = 0; i + 7 < 60; i += 2) edges.emplace_back(i, i + 7);
  for (int i = 0; i + 30 < 60; i += 3) edges.emplace_back(i + 30, i);
  for (int i = 0; i < 60; i += 4) pairs.emplace_back(i, (13 * i + 7) % 60);
  const auto all =
      testing::RandomGraph<typename Traits::Constraints>(edges, 5);
  typename Traits::Poses poses = OdometryPoses<Traits>(all);
  RelativePoseCovariance<Traits> reused;
  std::string error;
  for (const size_t size :
       {chain, chain + 1, chain + 3, chain + 12, edges.size()}) {
    const typename Traits::Constraints graph(all.begin(),
                                             all.begin() + size);
    RelativePoseCovariance<Traits> fresh;
    ASSERT_TRUE(reused.Compute(graph, poses, 0, &error)) << error;
    ASSERT_TRUE(fresh.Compute(graph, poses, 0, &error)) << error;
    for (const auto& [a, b] : pairs) {
      const auto expected = fresh.Covariance(a, b);
      EXPECT_LT((reused.Covariance(a, b) - expected).norm(),
                1e-9 * (1.0 + expected.norm()))
          << size << " edges, " << a << " -> " << b;
    }
  }
}

TEST(RelativePoseCovariance, ReusedOnGrowingGraphEqualsFresh2d) {
  ExpectReusedEqualsFresh<CycleTraits2d>();
}

TEST(RelativePoseCovariance, ReusedOnGrowingGraphEqualsFresh3d) {
  ExpectReusedEqualsFresh<CycleTraits3d>();
}

// At the same poses, a graph that gains edges predicts every relative pose
// at least as sharply: the covariances shrink in the Loewner order. The
// robust rounds' Retest() skips a query on this (a chi2 against an earlier
// prediction bounds the current one from below).
template <typename Traits>
void ExpectGainedEdgesSharpen() {
  std::vector<std::pair<int, int>> edges, pairs;
  for (int i = 0; i + 1 < 50; ++i) edges.emplace_back(i, i + 1);
  const size_t chain = edges.size();
  for (int i = 0; i + 6 < 50; i += 3) edges.emplace_back(i + 6, i);
  for (int i = 0; i + 25 < 50; i += 5) edges.emplace_back(i, i + 25);
  for (int i = 0; i < 50; i += 3) pairs.emplace_back(i, (17 * i + 11) % 50);
  const auto all =
      testing::RandomGraph<typename Traits::Constraints>(edges, 9);
  const typename Traits::Poses poses = OdometryPoses<Traits>(all);
  using Batch = std::vector<typename Traits::Jacobian,
                            Eigen::aligned_allocator<typename Traits::Jacobian>>;
  Batch before;
  std::string error;
  for (const size_t size : {chain, chain + 1, chain + 4, edges.size()}) {
    RelativePoseCovariance<Traits> covariance;
    ASSERT_TRUE(covariance.Compute(
        typename Traits::Constraints(all.begin(), all.begin() + size), poses,
        0, &error))
        << error;
    Batch now;
    covariance.Covariances(pairs, 1, &now);
    for (size_t i = 0; !before.empty() && i < pairs.size(); ++i) {
      const typename Traits::Jacobian gained = before[i] - now[i];
      const double lowest =
          Eigen::SelfAdjointEigenSolver<typename Traits::Jacobian>(gained)
              .eigenvalues()
              .minCoeff();
      EXPECT_GE(lowest, -1e-9 * before[i].norm())
          << size << " edges, " << pairs[i].first << " -> " << pairs[i].second;
    }
    before = now;
  }
}

TEST(RelativePoseCovariance, GainedEdgesSharpenEveryPrediction2d) {
  ExpectGainedEdgesSharpen<CycleTraits2d>();
}

TEST(RelativePoseCovariance, GainedEdgesSharpenEveryPrediction3d) {
  ExpectGainedEdgesSharpen<CycleTraits3d>();
}

// Compute()'s costs: f is the objective's, the model's minimum lies below
// it, and Gauss-Newton converges to where the model predicted.
template <typename Traits>
void ExpectGaussNewtonCosts() {
  const auto graph =
      testing::RandomGraph<typename Traits::Constraints>(kEdges, 3);
  typename Traits::Poses poses = OdometryPoses<Traits>(graph);
  RelativePoseCovariance<Traits> covariance;
  typename RelativePoseCovariance<Traits>::GaussNewtonCosts costs;
  std::string error;
  Eigen::VectorXd step;
  double model_cost = 0.0;
  for (int i = 0; i < 20; ++i) {
    ASSERT_TRUE(covariance.Compute(graph, poses, 0, &error, &step, &costs))
        << error;
    const double cost = Objective(poses, graph);
    EXPECT_NEAR(costs.cost, cost, 1e-9 * cost) << "iteration " << i;
    EXPECT_LE(costs.model_cost, costs.cost * (1.0 + 1e-12));
    model_cost = costs.model_cost;
    covariance.Retract(step, &poses);
  }
  EXPECT_GT(model_cost, 0.0);
  EXPECT_NEAR(Objective(poses, graph), model_cost, 1e-6 * model_cost);
}

TEST(RelativePoseCovariance, GaussNewtonCosts2d) {
  ExpectGaussNewtonCosts<CycleTraits2d>();
}

TEST(RelativePoseCovariance, GaussNewtonCosts3d) {
  ExpectGaussNewtonCosts<CycleTraits3d>();
}

TEST(RelativePoseCovariance, FailsOnDisconnectedGraph) {
  auto graph = testing::RandomGraph<VectorOfConstraints2d>({{0, 1}, {2, 3}}, 1);
  MapOfPoses2d poses = {{0, {}}, {1, {}}, {2, {}}, {3, {}}};
  RelativePoseCovariance2d covariance;
  std::string error;
  EXPECT_FALSE(covariance.Compute(graph, poses, 0, &error));
  EXPECT_FALSE(error.empty());
}

}  // namespace
}  // namespace cbpgo
