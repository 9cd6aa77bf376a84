#include "cbpgo/mcb/parallel_for.h"

#include <atomic>
#include <vector>

#include "gtest/gtest.h"

namespace cbpgo {
namespace mcb {
namespace {

TEST(ParallelFor, VisitsEveryIndexOnceWithValidThreadIds) {
  for (const int threads : {1, 2, 3, 8}) {
    for (const int count : {0, 1, 5, 1000}) {
      std::vector<std::atomic<int>> visits(count);
      for (auto& v : visits) v = 0;
      std::atomic<bool> bad_thread(false);
      ParallelFor(0, count, threads, [&](int thread, int i) {
        if (thread < 0 || thread >= threads) bad_thread = true;
        ++visits[i];
      });
      EXPECT_FALSE(bad_thread);
      for (int i = 0; i < count; ++i) EXPECT_EQ(visits[i], 1);
    }
  }
}

TEST(ParallelFor, ResolvesZeroToAtLeastOneThread) {
  EXPECT_GE(ResolveNumThreads(0), 1);
  EXPECT_EQ(ResolveNumThreads(3), 3);
}

}  // namespace
}  // namespace mcb
}  // namespace cbpgo
