#include "cbpgo/robust/tail_reach.h"

#include <algorithm>
#include <limits>
#include <random>

#include "gtest/gtest.h"

namespace cbpgo {
namespace {

TEST(TailReach, EveryValueUpToTheStartIsInTheTail) {
  EXPECT_EQ(TailReach({0.5, 3.0, 0.0, 9.0}, 10.0, 2.0), 9.0);
  // Below the start no gap matters: 0.01 -> 9 is not a step.
  EXPECT_EQ(TailReach({0.01, 9.0}, 10.0, 2.0), 9.0);
}

TEST(TailReach, ClimbsInStepsOfAtMostTheMargin) {
  // Manhattan's shape: a heavy tail, each value close to the one below.
  EXPECT_EQ(TailReach({1.0, 11.0, 13.0, 17.0, 22.0, 26.0}, 12.0, 2.0), 26.0);
  // Exactly the margin is a step; beyond it is not.
  EXPECT_EQ(TailReach({5.0, 10.0, 20.0}, 6.0, 2.0), 20.0);
  EXPECT_EQ(TailReach({5.0, 10.0, 20.1}, 6.0, 2.0), 10.0);
}

TEST(TailReach, StopsAtAGapAndNeverComesBack) {
  // MIT's shape: sharp true values, one wrong far beyond; a value after
  // the gap is out even when it is close to the one before it.
  EXPECT_EQ(TailReach({0.0, 2.6, 7.6, 60.0, 70.0}, 21.0, 2.0), 7.6);
  EXPECT_EQ(TailReach({3.0, 25.0}, 21.0, 2.0), 3.0);
}

TEST(TailReach, IgnoresValuesThatAreNotFinite) {
  const double inf = std::numeric_limits<double>::infinity();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(TailReach({nan, 1.0, inf, 2.0, nan}, 5.0, 2.0), 2.0);
  EXPECT_EQ(TailReach({}, 5.0, 2.0), 0.0);
  EXPECT_EQ(TailReach({nan, inf}, 5.0, 2.0), 0.0);
}

// Against its definition on random inputs: the reach is in the tail, and
// every value in the tail is <= it.
TEST(TailReach, MatchesTheDefinitionOnRandomValues) {
  std::mt19937 random(11);
  std::exponential_distribution<double> exponential(0.3);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> values(1 + trial % 30);
    for (double& v : values) v = exponential(random);
    const double start = 3.0, margin = 1.5;
    const double reach = TailReach(values, start, margin);
    std::vector<double> sorted = values;
    std::sort(sorted.begin(), sorted.end());
    // Brute force: grow the tail from the values <= start.
    std::vector<double> tail;
    for (double v : sorted) {
      if (v <= start || (!tail.empty() && v <= margin * tail.back())) {
        tail.push_back(v);
      } else {
        break;
      }
    }
    const double expected = tail.empty() ? 0.0 : tail.back();
    EXPECT_EQ(reach, expected) << "trial " << trial;
  }
}

}  // namespace
}  // namespace cbpgo
