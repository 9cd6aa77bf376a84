#include "cbpgo/cycle_space_system.h"

#include <random>
#include <string>
#include <vector>

#include "Eigen/Dense"
#include "Eigen/Eigenvalues"
#include "gtest/gtest.h"

namespace cbpgo {
namespace {

// Cycles of a random multigraph-like incidence: every cycle uses a few random
// edges (repetitions allowed, as a closed walk may), and cycle i owns edge i
// so that the rows of G are independent.
std::vector<std::vector<int>> RandomCycles(int num_cycles, int num_edges,
                                           std::mt19937* rng) {
  std::uniform_int_distribution<int> edge(num_cycles, num_edges - 1);
  std::uniform_int_distribution<int> length(0, 5);
  std::vector<std::vector<int>> cycles(num_cycles);
  for (int i = 0; i < num_cycles; ++i) {
    cycles[i].push_back(i);
    const int extra = length(*rng);
    for (int h = 0; h < extra; ++h) cycles[i].push_back(edge(*rng));
  }
  return cycles;
}

template <int kDim>
void FillRandom(CycleSpaceSystem<kDim>* system, std::mt19937* rng) {
  using Block = typename CycleSpaceSystem<kDim>::Block;
  std::normal_distribution<double> normal;
  auto random_block = [&]() {
    Block b;
    for (int c = 0; c < kDim; ++c)
      for (int r = 0; r < kDim; ++r) b(r, c) = normal(*rng);
    return b;
  };
  for (int e = 0; e < system->num_entries(); ++e) {
    system->G(e) = random_block();
  }
  // Owned edges well conditioned, so that N is safely positive definite.
  for (int i = 0; i < system->num_cycles(); ++i) {
    system->G(system->entry_begin(i)) += 4.0 * Block::Identity();
  }
  for (int k = 0; k < system->num_edges(); ++k) {
    const Block m = random_block() + 3.0 * Block::Identity();
    system->W(k) = m * m.transpose();
  }
}

template <int kDim>
Eigen::MatrixXd DenseG(const CycleSpaceSystem<kDim>& system) {
  Eigen::MatrixXd g =
      Eigen::MatrixXd::Zero(kDim * system.num_cycles(),
                            kDim * system.num_edges());
  for (int i = 0; i < system.num_cycles(); ++i) {
    for (int e = system.entry_begin(i); e < system.entry_begin(i + 1); ++e) {
      g.block(kDim * i, kDim * system.entry_edge(e), kDim, kDim) +=
          system.G(e);
    }
  }
  return g;
}

template <int kDim>
Eigen::MatrixXd DenseW(const CycleSpaceSystem<kDim>& system) {
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(kDim * system.num_edges(),
                                            kDim * system.num_edges());
  for (int k = 0; k < system.num_edges(); ++k) {
    w.block(kDim * k, kDim * k, kDim, kDim) = system.W(k);
  }
  return w;
}

template <int kDim>
void CheckAgainstDense(int num_cycles, int num_edges, unsigned seed) {
  std::mt19937 rng(seed);
  CycleSpaceSystem<kDim> system(RandomCycles(num_cycles, num_edges, &rng),
                                num_edges);
  std::string error;
  ASSERT_TRUE(system.Analyze(&error)) << error;
  // Two factorizations with different values on the one symbolic analysis.
  for (int round = 0; round < 2; ++round) {
    FillRandom(&system, &rng);
    ASSERT_TRUE(system.Factorize(&error)) << error;

    const Eigen::MatrixXd g = DenseG(system);
    const Eigen::MatrixXd w = DenseW(system);
    const Eigen::MatrixXd n = g * w * g.transpose();
    const Eigen::MatrixXd lower = Eigen::MatrixXd(system.matrix());
    EXPECT_LT((Eigen::MatrixXd(n.triangularView<Eigen::Lower>()) -
               Eigen::MatrixXd(lower.triangularView<Eigen::Lower>()))
                  .norm(),
              1e-9 * n.norm());

    const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n.rows());
    const Eigen::VectorXd x = system.Solve(rhs);
    EXPECT_LT((n * x - rhs).norm(), 1e-8 * rhs.norm());

    const Eigen::VectorXd xi = Eigen::VectorXd::Random(g.cols());
    EXPECT_LT((system.MultiplyG(xi) - g * xi).norm(), 1e-12 * g.norm() * 10);
    const Eigen::VectorXd lambda = Eigen::VectorXd::Random(g.rows());
    EXPECT_LT((system.MultiplyWGTranspose(lambda) - w * g.transpose() * lambda)
                  .norm(),
              1e-10 * (w * g.transpose()).norm());

    // The minimum-W^-1-norm solution of G xi = -beta satisfies it exactly and
    // equals the dense formula.
    const Eigen::VectorXd beta = Eigen::VectorXd::Random(g.rows());
    const Eigen::VectorXd step =
        system.MultiplyWGTranspose(system.Solve(-beta));
    EXPECT_LT((g * step + beta).norm(), 1e-8 * beta.norm());
  }
}

TEST(CycleSpaceSystem, MatchesDenseAlgebra3) {
  for (unsigned seed = 0; seed < 5; ++seed) CheckAgainstDense<3>(8, 20, seed);
}

TEST(CycleSpaceSystem, MatchesDenseAlgebra6) {
  for (unsigned seed = 0; seed < 5; ++seed) CheckAgainstDense<6>(10, 25, seed);
}

TEST(CycleSpaceSystem, AssemblyDoesNotDependOnTheThreadCount) {
  std::mt19937 rng(9);
  const std::vector<std::vector<int>> cycles = RandomCycles(30, 60, &rng);
  CycleSpaceSystem<6> one(cycles, 60, 1);
  CycleSpaceSystem<6> three(cycles, 60, 3);
  std::mt19937 values(4);
  FillRandom(&one, &values);
  for (int e = 0; e < one.num_entries(); ++e) three.G(e) = one.G(e);
  for (int k = 0; k < one.num_edges(); ++k) three.W(k) = one.W(k);
  std::string error;
  ASSERT_TRUE(one.Analyze(&error) && one.Factorize(&error)) << error;
  ASSERT_TRUE(three.Analyze(&error) && three.Factorize(&error)) << error;
  EXPECT_EQ(Eigen::MatrixXd(one.matrix()), Eigen::MatrixXd(three.matrix()));
}

// Cycles appended one by one to a factorized system: the bordered factor
// (ExtendFactor) solves the grown N exactly while the old values stand; a
// full Factorize() afterwards re-analyzes the grown pattern.
template <int kDim>
void CheckGrowth(unsigned seed) {
  constexpr int kOld = 20, kNew = 6, kEdges = 60;
  std::mt19937 rng(seed);
  const std::vector<std::vector<int>> cycles =
      RandomCycles(kOld + kNew, kEdges, &rng);
  CycleSpaceSystem<kDim> full(cycles, kEdges);
  FillRandom(&full, &rng);
  CycleSpaceSystem<kDim> grown(
      std::vector<std::vector<int>>(cycles.begin(), cycles.begin() + kOld),
      kEdges);
  for (int k = 0; k < kEdges; ++k) grown.W(k) = full.W(k);
  for (int e = 0; e < grown.num_entries(); ++e) grown.G(e) = full.G(e);
  std::string error;
  EXPECT_FALSE(grown.ExtendFactor(kNew)) << "no factor yet";
  ASSERT_TRUE(grown.Factorize(&error)) << error;
  for (int c = kOld; c < kOld + kNew; ++c) {
    SCOPED_TRACE("cycle " + std::to_string(c));
    grown.Append({cycles[c]}, kEdges);
    ASSERT_EQ(grown.num_cycles(), c + 1);
    for (int e = grown.entry_begin(c); e < grown.num_entries(); ++e) {
      grown.G(e) = full.G(e);
    }
    EXPECT_FALSE(grown.ExtendFactor(c - kOld)) << "border over the limit";
    ASSERT_TRUE(grown.ExtendFactor(kNew));
    const Eigen::MatrixXd g = DenseG(grown);
    const Eigen::MatrixXd n = g * DenseW(grown) * g.transpose();
    const Eigen::VectorXd rhs = Eigen::VectorXd::Random(n.rows());
    EXPECT_LT((n * grown.Solve(rhs) - rhs).norm(), 1e-8 * rhs.norm());
  }
  ASSERT_TRUE(grown.Factorize(&error)) << error;
  ASSERT_TRUE(full.Factorize(&error)) << error;
  EXPECT_EQ(grown.num_blocks(), full.num_blocks());
  const Eigen::VectorXd rhs = Eigen::VectorXd::Random(kDim * (kOld + kNew));
  EXPECT_LT((grown.Solve(rhs) - full.Solve(rhs)).norm(), 1e-8 * rhs.norm());
}

TEST(CycleSpaceSystem, GrowsByBorderingItsFactor3) { CheckGrowth<3>(11); }
TEST(CycleSpaceSystem, GrowsByBorderingItsFactor6) { CheckGrowth<6>(12); }

// A candidate cycle outside the system (entries on its edges, one repeated,
// and an own term for edges it does not know): its covariance given the
// system's cycles is the Schur complement of the dense N grown by it, with a
// fresh factor and with a bordered one; after Append() there is none.
template <int kDim>
void CheckConditionalCovariance(unsigned seed) {
  using Block = typename CycleSpaceSystem<kDim>::Block;
  constexpr int kCycles = 15, kEdges = 40;
  std::mt19937 rng(seed);
  const std::vector<std::vector<int>> cycles =
      RandomCycles(kCycles, kEdges, &rng);
  CycleSpaceSystem<kDim> system(
      std::vector<std::vector<int>>(cycles.begin(), cycles.end() - 2),
      kEdges);
  FillRandom(&system, &rng);
  std::string error;
  ASSERT_TRUE(system.Factorize(&error)) << error;
  const std::vector<int> edges = {3, 17, 25, 17, 39};
  std::vector<Block, Eigen::aligned_allocator<Block>> g;
  std::normal_distribution<double> normal;
  for (size_t h = 0; h < edges.size(); ++h) {
    Block b;
    for (int c = 0; c < kDim; ++c)
      for (int r = 0; r < kDim; ++r) b(r, c) = normal(rng);
    g.push_back(b + 2.0 * Block::Identity());
  }
  const Block own = 0.5 * Block::Identity();
  auto expect_schur = [&]() {
    const Eigen::MatrixXd gs = DenseG(system);
    const Eigen::MatrixXd w = DenseW(system);
    Eigen::MatrixXd gc = Eigen::MatrixXd::Zero(kDim, kDim * kEdges);
    for (size_t h = 0; h < edges.size(); ++h) {
      gc.block(0, kDim * edges[h], kDim, kDim) += g[h];
    }
    const Eigen::MatrixXd n = gs * w * gs.transpose();
    const Eigen::MatrixXd n_c = gs * w * gc.transpose();
    const Eigen::MatrixXd expected = gc * w * gc.transpose() + own -
                                     n_c.transpose() * n.ldlt().solve(n_c);
    Block conditional;
    ASSERT_TRUE(system.ConditionalCovariance(edges, g, own, &conditional));
    EXPECT_LT((conditional - expected).norm(), 1e-9 * expected.norm());
    // The conditioning tightens: S <= N_cc.
    const Eigen::MatrixXd n_cc = gc * w * gc.transpose() + own;
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(
                  n_cc - expected).eigenvalues().minCoeff(), -1e-9);
  };
  {
    SCOPED_TRACE("fresh factor");
    expect_schur();
  }
  system.Append({cycles[kCycles - 2], cycles[kCycles - 1]}, kEdges);
  for (int e = system.entry_begin(kCycles - 2); e < system.num_entries();
       ++e) {
    system.G(e) = Block::Identity() * 3.0 + Block::Random();
  }
  Block unused;
  EXPECT_FALSE(system.ConditionalCovariance(edges, g, own, &unused));
  ASSERT_TRUE(system.ExtendFactor(16));
  {
    SCOPED_TRACE("bordered factor");
    expect_schur();
  }
}

TEST(CycleSpaceSystem, ConditionalCovarianceIsTheSchurComplement3) {
  CheckConditionalCovariance<3>(21);
}
TEST(CycleSpaceSystem, ConditionalCovarianceIsTheSchurComplement6) {
  CheckConditionalCovariance<6>(22);
}

TEST(CycleSpaceSystem, OneCycle) { CheckAgainstDense<6>(1, 3, 7); }

TEST(CycleSpaceSystem, NoCycles) {
  CycleSpaceSystem<3> system({}, 4);
  std::string error;
  ASSERT_TRUE(system.Analyze(&error));
  ASSERT_TRUE(system.Factorize(&error));
  EXPECT_EQ(system.Solve(Eigen::VectorXd()).size(), 0);
  EXPECT_TRUE(system.MultiplyWGTranspose(Eigen::VectorXd()).isZero());
}

TEST(CycleSpaceSystem, RejectsDependentCycles) {
  // Two copies of the same cycle: G has dependent rows, N is singular.
  CycleSpaceSystem<3> system({{0, 1, 2}, {0, 1, 2}}, 3);
  std::string error;
  ASSERT_TRUE(system.Analyze(&error));
  for (int e = 0; e < system.num_entries(); ++e) {
    system.G(e) = Eigen::Matrix3d::Identity();
  }
  EXPECT_FALSE(system.Factorize(&error));
  EXPECT_NE(error.find("positive definite"), std::string::npos);
}

}  // namespace
}  // namespace cbpgo
