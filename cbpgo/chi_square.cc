#include "cbpgo/chi_square.h"

#include <math.h>  // lgamma_r (glibc, POSIX extension)

#include <cmath>
#include <limits>

#include "glog/logging.h"

namespace cbpgo {
namespace {

// log Gamma(x) by lgamma_r, not std::lgamma: glibc's lgamma writes the global
// signgam, a data race when solves run on several threads (ThreadSanitizer,
// test/solver_concurrency_test.cc).
double LogGamma(double x) {
  int sign = 0;
  return lgamma_r(x, &sign);
}

// Regularized lower incomplete gamma P(a, x) by the series
// P(a, x) = x^a e^-x / Gamma(a + 1) * sum_n x^n / ((a + 1) ... (a + n)).
// In log space so that large x does not overflow the prefactor.
double LowerRegularizedGamma(double a, double x) {
  if (x <= 0.0) return 0.0;
  double term = 1.0;
  double sum = 1.0;
  for (int n = 1; n < 100000; ++n) {
    term *= x / (a + n);
    sum += term;
    if (term < sum * std::numeric_limits<double>::epsilon()) break;
  }
  const double log_value =
      a * std::log(x) - x - LogGamma(a + 1.0) + std::log(sum);
  return std::fmin(1.0, std::exp(log_value));
}

}  // namespace

double ChiSquareCdf(double x, int dof) {
  CHECK_GE(dof, 1);
  return LowerRegularizedGamma(0.5 * dof, 0.5 * x);
}

double NormalQuantile(double p) {
  CHECK(p > 0.0 && p < 1.0) << p;
  // Acklam's rational approximation (relative error < 1.2e-9).
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,
                             -2.759285104469687e+02, 1.383577518672690e+02,
                             -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02,
                             -1.556989798598866e+02, 6.680131188771972e+01,
                             -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01,
                             -2.400758277161838e+00, -2.549732539343734e+00,
                             4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01,
                             2.445134137142996e+00, 3.754408661907416e+00};
  constexpr double kLow = 0.02425;
  double z;
  if (p < kLow || p > 1.0 - kLow) {
    const double q = std::sqrt(-2.0 * std::log(p < kLow ? p : 1.0 - p));
    z = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
    if (p > 1.0 - kLow) z = -z;
  } else {
    const double q = p - 0.5;
    const double r = q * q;
    z = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) *
        q /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  // One Halley step on Phi(z) - p, Phi(z) = erfc(-z / sqrt(2)) / 2.
  const double e = 0.5 * std::erfc(-z / std::sqrt(2.0)) - p;
  const double u = e * std::sqrt(2.0 * M_PI) * std::exp(0.5 * z * z);
  return z - u / (1.0 + 0.5 * z * u);
}

double ChiSquareQuantile(double p, int dof) {
  CHECK_GE(dof, 1);
  CHECK(p > 0.0 && p < 1.0) << p;
  const double k = dof;
  const double h = 2.0 / (9.0 * k);
  double x =
      k * std::pow(std::fmax(1.0 - h + NormalQuantile(p) * std::sqrt(h), 1e-3),
                   3.0);
  // Bracket [low, high] with F(low) < p <= F(high), then Newton steps that
  // fall back to bisection when they leave the bracket.
  double low = 0.0;
  double high = std::fmax(x, 1.0);
  while (ChiSquareCdf(high, dof) < p) high *= 2.0;
  for (int iteration = 0; iteration < 200; ++iteration) {
    const double f = ChiSquareCdf(x, dof) - p;
    if (f < 0.0) {
      low = x;
    } else {
      high = x;
    }
    // The chi2 density k/2-1 log x - x/2 - (k/2) log 2 - lgamma(k/2).
    const double density =
        std::exp((0.5 * k - 1.0) * std::log(x) - 0.5 * x -
                 0.5 * k * std::log(2.0) - LogGamma(0.5 * k));
    double next = density > 0.0 ? x - f / density : 0.5 * (low + high);
    if (!(next > low && next < high)) next = 0.5 * (low + high);
    if (std::abs(next - x) <= 1e-13 * x || high - low <= 1e-13 * high) {
      return next;
    }
    x = next;
  }
  return x;
}

}  // namespace cbpgo
