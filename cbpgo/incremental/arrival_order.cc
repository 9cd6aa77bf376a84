#include "cbpgo/incremental/arrival_order.h"

#include <algorithm>

namespace cbpgo {

std::vector<Arrival> ArrivalOrder(
    const std::vector<std::pair<int, int>>& edges) {
  std::vector<int> ids;
  ids.reserve(2 * edges.size());
  for (const auto& [a, b] : edges) {
    ids.push_back(a);
    ids.push_back(b);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<Arrival> arrivals(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) arrivals[i].id = ids[i];
  for (size_t k = 0; k < edges.size(); ++k) {
    const int later = std::max(edges[k].first, edges[k].second);
    const auto it = std::lower_bound(ids.begin(), ids.end(), later);
    arrivals[it - ids.begin()].constraints.push_back(static_cast<int>(k));
  }
  return arrivals;
}

}  // namespace cbpgo
