#include "cbpgo/mcb/monotone_queue.h"

#include <algorithm>
#include <random>
#include <utility>
#include <vector>

#include "gtest/gtest.h"

namespace cbpgo {
namespace mcb {
namespace {

// A Dijkstra-like random schedule: pops come out in non-decreasing key order
// and every pushed entry comes out once, for bucket and heap modes.
TEST(MonotoneQueue, PopsInKeyOrderInBothModes) {
  std::mt19937 rng(1);
  for (const int64_t max_weight :
       {int64_t{1}, int64_t{7}, MonotoneQueue::kMaxBucketWeight,
        MonotoneQueue::kMaxBucketWeight + 1, int64_t{1} << 40}) {
    MonotoneQueue queue(max_weight);
    for (int round = 0; round < 3; ++round) {
      queue.Clear();
      std::uniform_int_distribution<int64_t> weight(1, max_weight);
      std::vector<std::pair<int64_t, int>> pushed, popped;
      queue.Push(0, 0);
      pushed.emplace_back(0, 0);
      int next_vertex = 1;
      int64_t last = 0;
      while (!queue.Empty()) {
        const std::pair<int64_t, int> top = queue.Pop();
        EXPECT_GE(top.first, last);
        last = top.first;
        popped.push_back(top);
        for (int k = 0; k < 2 && next_vertex < 500; ++k) {
          const int64_t key = top.first + weight(rng);
          queue.Push(key, next_vertex);
          pushed.emplace_back(key, next_vertex++);
        }
      }
      std::sort(pushed.begin(), pushed.end());
      std::sort(popped.begin(), popped.end());
      EXPECT_EQ(pushed, popped);
    }
  }
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
