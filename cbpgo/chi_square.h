// The chi-square distribution with k degrees of freedom: its CDF and its
// quantile, for the cycle-consistency test (cycle_consistency.h), where a
// cycle error beta with covariance Sigma gives beta^T Sigma^-1 beta ~ chi2(k),
// k = 3 (SE(2)) or 6 (SE(3)).
//
//   CDF      F_k(x) = P(k/2, x/2), P the regularized lower incomplete gamma
//            function, by its power series (converges for every x >= 0; the
//            terms are summed until they no longer change the sum).
//   Quantile the x with F_k(x) = p, started at the Wilson–Hilferty
//            approximation k (1 - 2/(9k) + z_p sqrt(2/(9k)))^3 and refined by
//            safeguarded Newton steps (bisection on a bracket) to ~1e-12
//            relative accuracy.

#ifndef CBPGO_CHI_SQUARE_H_
#define CBPGO_CHI_SQUARE_H_

namespace cbpgo {

// P(X <= x) for X ~ chi2(dof); 0 for x <= 0. CHECKs dof >= 1.
double ChiSquareCdf(double x, int dof);

// The p-quantile of chi2(dof), p in (0, 1). CHECKs dof >= 1 and 0 < p < 1.
double ChiSquareQuantile(double p, int dof);

// The p-quantile of the standard normal distribution, p in (0, 1)
// (Wilson–Hilferty's z_p; Acklam's rational approximation, then one Halley
// step on erfc, ~1e-15 accuracy).
double NormalQuantile(double p);

}  // namespace cbpgo

#endif  // CBPGO_CHI_SQUARE_H_
