// MCB on the standard datasets against REFERENCE.md.

#include <iostream>
#include <string>
#include <vector>

#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/mcb/simplify_graph.h"
#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"
#include "test/mcb/dataset_graph.h"
#include "test/test_data.h"

namespace cbpgo {
namespace mcb {
namespace {

struct Reference {
  const char* file;
  int vertices;
  int edges;
  int nu;
  int64_t mcb_weight;
  int reduced_vertices;
  int reduced_edges;
  int64_t fcb_weight;  // BFS from vertex 0, REFERENCE.md
};

class DatasetTest : public ::testing::TestWithParam<Reference> {};

TEST_P(DatasetTest, MinimumCycleBasisMatchesReference) {
  const Reference& reference = GetParam();
  CBPGO_REQUIRE_DATASET(reference.file);
  const Graph graph =
      testing::LoadTopology(cbpgo::testing::DatasetPath(reference.file));
  EXPECT_EQ(graph.NumVertices(), reference.vertices);
  EXPECT_EQ(graph.NumEdges(), reference.edges);
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis =
      MinimumCycleBasis(graph, MinimumCycleBasisOptions(), &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_EQ(summary.nu, reference.nu);
  EXPECT_EQ(summary.reduced_vertices, reference.reduced_vertices);
  EXPECT_EQ(summary.reduced_edges, reference.reduced_edges);
  EXPECT_EQ(summary.total_weight, reference.mcb_weight);
  ASSERT_EQ(static_cast<int>(basis.size()), reference.nu);
  int64_t weight = 0;
  for (const Cycle& cycle : basis) {
    std::string why;
    EXPECT_TRUE(graph.IsCycle(cycle, &why)) << why;
    weight += graph.Weight(cycle);
  }
  EXPECT_EQ(weight, reference.mcb_weight);
  std::cout << summary.FullReport();
}

// Breadth-first FCB: a basis, and the weight REFERENCE.md lists (same BFS
// order: vertex ids ascending, edges in file order).
TEST_P(DatasetTest, FundamentalCycleBasisMatchesReference) {
  const Reference& reference = GetParam();
  CBPGO_REQUIRE_DATASET(reference.file);
  const Graph graph =
      testing::LoadTopology(cbpgo::testing::DatasetPath(reference.file));
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis =
      FundamentalCycleBasis(graph, MinimumCycleBasisOptions(), &summary);
  ASSERT_TRUE(summary.success);
  EXPECT_EQ(static_cast<int>(basis.size()), reference.nu);
  EXPECT_EQ(summary.total_weight, reference.fcb_weight);
  for (const Cycle& cycle : basis) {
    std::string why;
    ASSERT_TRUE(graph.IsCycle(cycle, &why)) << why;
  }
}

// The two-pass scheme (no tree cache) on the mid-size files: same weight.
class TwoPassDatasetTest : public ::testing::TestWithParam<Reference> {};

TEST_P(TwoPassDatasetTest, TwoPassSchemeGivesTheSameWeight) {
  const Reference& reference = GetParam();
  CBPGO_REQUIRE_DATASET(reference.file);
  const Graph graph =
      testing::LoadTopology(cbpgo::testing::DatasetPath(reference.file));
  MinimumCycleBasisOptions options;
  options.max_tree_cache_bytes = 0;
  MinimumCycleBasisSummary summary;
  const std::vector<Cycle> basis = MinimumCycleBasis(graph, options, &summary);
  ASSERT_TRUE(summary.success) << summary.message;
  EXPECT_FALSE(summary.trees_cached);
  EXPECT_EQ(summary.total_weight, reference.mcb_weight);
  EXPECT_EQ(static_cast<int>(basis.size()), reference.nu);
}

const Reference kReferences[] = {
    Reference{"MIT.g2o", 808, 827, 20, 1059, 37, 56, 1356},
    Reference{"intel.g2o", 1728, 2512, 785, 4412, 1060, 1844, 11822},
    Reference{"kitti_00.g2o", 4541, 4677, 137, 6391, 266, 402, 8113},
    Reference{"manhattan.g2o", 3500, 5453, 1954, 11845, 2397, 4350, 37598},
    Reference{"city10000.g2o", 10000, 20687, 10688, 49424, 8841, 19528, 188903},
    Reference{"tinyGrid3D.g2o", 9, 11, 3, 12, 4, 6, 12},
    Reference{"smallGrid3D.g2o", 125, 297, 173, 692, 124, 296, 1518},
    Reference{"sphere2500.g2o", 2500, 4949, 2450, 9847, 2498, 4947, 129752},
    Reference{"torus3D.g2o", 5000, 9048, 4049, 18231, 4820, 8868, 85096}};

std::string Name(const ::testing::TestParamInfo<Reference>& info) {
  std::string name = info.param.file;
  return name.substr(0, name.find('.'));
}

INSTANTIATE_TEST_SUITE_P(Datasets, DatasetTest,
                         ::testing::ValuesIn(kReferences), Name);
// city10000 and torus3D are left to the cached run to keep the suite fast.
INSTANTIATE_TEST_SUITE_P(MidSizeDatasets, TwoPassDatasetTest,
                         ::testing::Values(kReferences[0], kReferences[1],
                                           kReferences[2], kReferences[3],
                                           kReferences[5], kReferences[6],
                                           kReferences[7]),
                         Name);

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
