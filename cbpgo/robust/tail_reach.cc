#include "cbpgo/robust/tail_reach.h"

#include <algorithm>
#include <cmath>

#include "glog/logging.h"

namespace cbpgo {

double TailReach(std::vector<double> values, double start, double margin) {
  CHECK_GT(margin, 1.0);
  values.erase(std::remove_if(values.begin(), values.end(),
                              [](double v) { return !std::isfinite(v); }),
               values.end());
  std::sort(values.begin(), values.end());
  double reach = 0.0;
  for (const double value : values) {
    if (value > start && value > margin * reach) break;
    reach = std::max(reach, value);
  }
  return reach;
}

}  // namespace cbpgo
