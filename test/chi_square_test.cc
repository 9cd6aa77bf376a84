#include "cbpgo/chi_square.h"

#include <cmath>

#include "gtest/gtest.h"

namespace cbpgo {
namespace {

// Closed forms: F_2(x) = 1 - e^{-x/2}; F_6(x) = 1 - e^{-y}(1 + y + y^2/2),
// y = x/2; F_3(x) = erf(sqrt(y)) - 2 sqrt(y/pi) e^{-y}; F_1 = erf(sqrt(y)).
TEST(ChiSquare, CdfMatchesClosedForms) {
  for (const double x : {1e-6, 0.01, 0.5, 1.0, 3.0, 7.8, 12.6, 30.0, 80.0}) {
    const double y = 0.5 * x;
    EXPECT_NEAR(ChiSquareCdf(x, 1), std::erf(std::sqrt(y)), 1e-13) << x;
    EXPECT_NEAR(ChiSquareCdf(x, 2), 1.0 - std::exp(-y), 1e-13) << x;
    EXPECT_NEAR(
        ChiSquareCdf(x, 3),
        std::erf(std::sqrt(y)) - 2.0 * std::sqrt(y / M_PI) * std::exp(-y),
        1e-13)
        << x;
    EXPECT_NEAR(ChiSquareCdf(x, 6),
                1.0 - std::exp(-y) * (1.0 + y + 0.5 * y * y), 1e-13)
        << x;
  }
  EXPECT_EQ(ChiSquareCdf(0.0, 3), 0.0);
  EXPECT_EQ(ChiSquareCdf(-1.0, 6), 0.0);
  EXPECT_NEAR(ChiSquareCdf(1e4, 6), 1.0, 1e-15);
}

// Reference values (scipy.stats.chi2.ppf; the closed-form CDFs above agree).
TEST(ChiSquare, QuantileMatchesTables) {
  EXPECT_NEAR(ChiSquareQuantile(0.95, 3), 7.814727903251178, 1e-9);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 3), 11.344866730144373, 1e-9);
  EXPECT_NEAR(ChiSquareQuantile(0.95, 6), 12.591587243743977, 1e-9);
  EXPECT_NEAR(ChiSquareQuantile(0.99, 6), 16.811893829770927, 1e-9);
  EXPECT_NEAR(ChiSquareQuantile(0.999, 6), 22.457744484825326, 1e-8);
  EXPECT_NEAR(ChiSquareQuantile(0.05, 3), 0.35184631774927144, 1e-12);
  EXPECT_NEAR(ChiSquareQuantile(0.5, 2), 2.0 * std::log(2.0), 1e-12);
}

TEST(ChiSquare, QuantileInvertsTheCdfOverTheRange) {
  for (int dof = 1; dof <= 12; ++dof) {
    double previous = 0.0;
    for (const double p : {1e-9, 1e-4, 0.01, 0.1, 0.3, 0.5, 0.7, 0.9, 0.95,
                           0.99, 0.999, 0.999999, 1.0 - 1e-10}) {
      const double x = ChiSquareQuantile(p, dof);
      EXPECT_GT(x, previous) << "dof " << dof << " p " << p;
      EXPECT_NEAR(ChiSquareCdf(x, dof), p, 1e-11 * std::fmax(1.0, 1.0 / p))
          << "dof " << dof << " p " << p;
      previous = x;
    }
  }
}

TEST(ChiSquare, NormalQuantile) {
  EXPECT_NEAR(NormalQuantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(NormalQuantile(0.975), 1.959963984540054, 1e-13);
  EXPECT_NEAR(NormalQuantile(0.01), -2.326347874040841, 1e-13);
  EXPECT_NEAR(NormalQuantile(1e-10), -6.361340902404056, 1e-10);
  for (const double p : {1e-12, 1e-3, 0.2, 0.6, 0.9999}) {
    EXPECT_NEAR(0.5 * std::erfc(-NormalQuantile(p) / std::sqrt(2.0)), p,
                1e-14 * std::fmax(1.0, p * 1e3))
        << p;
  }
}

}  // namespace
}  // namespace cbpgo
