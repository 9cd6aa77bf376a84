#include "cbpgo/incremental/arrival_order.h"

#include <utility>
#include <vector>

#include "gtest/gtest.h"

namespace cbpgo {
namespace {

// Vertices by increasing id, each edge with the later of its ends (in input
// order among those), each prior with its vertex, FIX marking its vertex;
// vertices known only from a prior or a FIX arrive too.
TEST(ArrivalOrder, EdgesWithTheirLaterVertexPriorsAndFixWithTheirOwn) {
  const std::vector<std::pair<int, int>> edges = {
      {0, 1}, {1, 2}, {2, 0}, {5, 1}, {2, 2}, {1, 0}};
  const std::vector<int> prior_ids = {2, 7, 0, 2};
  const std::vector<int> fixed_ids = {9, 1};
  const std::vector<Arrival> arrivals =
      ArrivalOrder(edges, prior_ids, fixed_ids);
  ASSERT_EQ(arrivals.size(), 6u);
  const std::vector<int> ids = {0, 1, 2, 5, 7, 9};
  const std::vector<std::vector<int>> constraints = {
      {}, {0, 5}, {1, 2, 4}, {3}, {}, {}};
  const std::vector<std::vector<int>> priors = {{2}, {}, {0, 3}, {}, {1}, {}};
  const std::vector<bool> fixed = {false, true, false, false, false, true};
  for (size_t a = 0; a < arrivals.size(); ++a) {
    SCOPED_TRACE("arrival " + std::to_string(a));
    EXPECT_EQ(arrivals[a].id, ids[a]);
    EXPECT_EQ(arrivals[a].constraints, constraints[a]);
    EXPECT_EQ(arrivals[a].priors, priors[a]);
    EXPECT_EQ(arrivals[a].fixed, fixed[a]);
  }
  // Without priors and FIX: the edges' vertices only.
  EXPECT_EQ(ArrivalOrder(edges).size(), 4u);
}

}  // namespace
}  // namespace cbpgo
