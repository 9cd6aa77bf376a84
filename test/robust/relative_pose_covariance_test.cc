#include "cbpgo/robust/relative_pose_covariance.h"

#include "Eigen/Dense"
#include "cbpgo/spanning_tree.h"
#include "gtest/gtest.h"
#include "test/robust/robust_test_graphs.h"

namespace cbpgo {
namespace {

const std::vector<std::pair<int, int>> kEdges = {
    {0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}, {1, 3}, {2, 4}, {4, 2}};

// U H^-1 U^T with H and U from numeric Jacobians and a dense inverse.
template <typename Traits>
typename Traits::Jacobian DenseCovariance(
    const typename Traits::Constraints& graph,
    const typename Traits::Poses& poses, int anchor, int a, int b) {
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
  auto relative = [&](const Eigen::VectorXd& x) {
    const auto t0 = perturbed(Eigen::VectorXd::Zero(n));
    const auto t = perturbed(x);
    return Tangent(((t0.at(a).Inverse() * t0.at(b)).Inverse() *
                    t.at(a).Inverse() * t.at(b))
                       .Log());
  };
  Eigen::MatrixXd j(kDim * graph.size(), n), u(kDim, n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd h = Eigen::VectorXd::Zero(n);
    h(i) = 1e-6;
    j.col(i) = (residuals(h) - residuals(-h)) / 2e-6;
    u.col(i) = (relative(h) - relative(-h)) / 2e-6;
  }
  const Eigen::MatrixXd h = j.transpose() * j;
  return u * h.inverse() * u.transpose();
}

template <typename Traits>
void ExpectDense(unsigned seed) {
  const auto graph =
      testing::RandomGraph<typename Traits::Constraints>(kEdges, seed);
  typename Traits::Poses poses;
  ComposeAlongTree(BuildSpanningTree(graph), Measurements(graph),
                   typename Traits::Pose(), &poses);
  RelativePoseCovariance<Traits> covariance;
  std::string error;
  ASSERT_TRUE(covariance.Compute(graph, poses, 0, &error)) << error;
  const std::vector<std::pair<int, int>> pairs{
      {0, 3}, {2, 4}, {4, 1}, {3, 3}, {1, 0}, {4, 2}, {3, 1}};
  for (const auto& [a, b] : pairs) {
    const auto expected = DenseCovariance<Traits>(graph, poses, 0, a, b);
    const auto actual = covariance.Covariance(a, b);
    EXPECT_LT((actual - expected).norm(), 1e-5 * (1.0 + expected.norm()))
        << a << " -> " << b << " seed " << seed << "\n"
        << actual << "\n\n"
        << expected;
  }
  // The batched queries on several threads (each its own workspace): the
  // same numbers as one at a time, bit for bit.
  for (const int threads : {1, 3}) {
    std::vector<typename Traits::Jacobian,
                Eigen::aligned_allocator<typename Traits::Jacobian>>
        batch;
    covariance.Covariances(pairs, threads, &batch);
    ASSERT_EQ(batch.size(), pairs.size());
    for (size_t i = 0; i < pairs.size(); ++i) {
      EXPECT_EQ(batch[i], covariance.Covariance(pairs[i].first,
                                                pairs[i].second))
          << threads << " threads, pair " << i;
    }
  }
}

TEST(RelativePoseCovariance, EqualsDenseInverse2d) {
  for (unsigned seed = 1; seed <= 3; ++seed) ExpectDense<CycleTraits2d>(seed);
}

TEST(RelativePoseCovariance, EqualsDenseInverse3d) {
  for (unsigned seed = 1; seed <= 3; ++seed) ExpectDense<CycleTraits3d>(seed);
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
