#include "cbpgo/mcb/parallel_for.h"

#include <atomic>
#include <utility>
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

TEST(ParallelFor, SmallLoopsRunOnFewerThreads) {
  // At >= 4 indices per thread: 10 indices get at most 2 of the 8 threads
  // asked for, 3 run inline on thread 0. Every index still exactly once.
  for (const auto& [count, max_threads] :
       std::vector<std::pair<int, int>>{{10, 2}, {3, 1}, {400, 8}}) {
    std::vector<int> thread_of(count, -1);
    std::vector<std::atomic<int>> visits(count);
    for (auto& v : visits) v = 0;
    ParallelFor(
        0, count, 8,
        [&](int thread, int i) {
          thread_of[i] = thread;
          ++visits[i];
        },
        /*min_per_thread=*/4);
    for (int i = 0; i < count; ++i) {
      EXPECT_EQ(visits[i], 1);
      EXPECT_GE(thread_of[i], 0);
      EXPECT_LT(thread_of[i], max_threads) << count;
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
