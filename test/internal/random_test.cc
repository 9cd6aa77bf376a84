#include "cbpgo/internal/random.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "gtest/gtest.h"

namespace cbpgo {
namespace internal {
namespace {

// The engine is std::mt19937_64, whose sequence the C++ standard fixes: its
// 10000th number from the default seed 5489 is 9981545732273789042
// ([rand.predef]). Below(UINT64_MAX) passes the numbers through unchanged
// (only UINT64_MAX itself would be rejected), so this pins the engine.
TEST(RandomTest, EngineIsTheStandardMersenneTwister) {
  Random random(5489);
  uint64_t value = 0;
  for (int i = 0; i < 10000; ++i) value = random.Below(UINT64_MAX);
  EXPECT_EQ(value, 9981545732273789042ull);
}

TEST(RandomTest, SameSeedSameNumbers) {
  Random a(7), b(7), c(8);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const double x = a.Normal();
    EXPECT_EQ(x, b.Normal());
    differs |= x != c.Normal();
  }
  EXPECT_TRUE(differs);
}

TEST(RandomTest, BelowCoversItsRangeOnly) {
  Random random(1);
  std::vector<int> counts(7, 0);
  for (int i = 0; i < 7000; ++i) {
    const uint64_t value = random.Below(7);
    ASSERT_LT(value, 7u);
    ++counts[value];
  }
  // Each count is Binomial(7000, 1/7): mean 1000, std 29; 10 std apart.
  for (const int count : counts) EXPECT_NEAR(count, 1000, 290);
}

TEST(RandomTest, UniformAndNormalMoments) {
  Random random(2);
  const int n = 100000;
  double sum_u = 0, sum = 0, sum_squares = 0;
  for (int i = 0; i < n; ++i) {
    const double u = random.Uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum_u += u;
    const double x = random.Normal();
    sum += x;
    sum_squares += x * x;
  }
  // Standard errors: 0.0009 (uniform mean), 0.003 (normal mean), 0.0045
  // (normal variance); the bounds are more than 10 of them.
  EXPECT_NEAR(sum_u / n, 0.5, 0.01);
  EXPECT_NEAR(sum / n, 0.0, 0.04);
  EXPECT_NEAR(sum_squares / n, 1.0, 0.05);
}

}  // namespace
}  // namespace internal
}  // namespace cbpgo
