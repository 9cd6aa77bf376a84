// How far the chi2 values of accepted loop closures reach as one tail: the
// band of robust_solver.h's last tests.
//
// True loop closures of a real graph are often heavier-tailed than their
// stated information says (manhattan: leave-one-out chi2 up to 26 where the
// test's threshold is 12, among 1954 of them, none wrong), so a fixed
// threshold throws true ones away, and a fixed wide band lets in wrong ones
// on a graph whose loop closures are few and sharp (MIT: 20 true ones up to
// 7.6, a wrong one at 60). The tail itself tells them apart: true values
// climb in small steps, while a wrong one stands far beyond the others.

#ifndef CBPGO_ROBUST_TAIL_REACH_H_
#define CBPGO_ROBUST_TAIL_REACH_H_

#include <vector>

namespace cbpgo {

// The largest of `values` reached from `start` by steps of at most `margin`
// (> 1) times the previous value: every value <= start is in the tail, and
// a larger one is while it is <= margin times the next smaller one in the
// tail. 0 if no value is in the tail. Values that are not finite are never
// in it. O(n log n).
double TailReach(std::vector<double> values, double start, double margin);

}  // namespace cbpgo

#endif  // CBPGO_ROBUST_TAIL_REACH_H_
