#include "cbpgo/incremental/arrival_order.h"

#include <algorithm>

namespace cbpgo {

std::vector<Arrival> ArrivalOrder(const std::vector<std::pair<int, int>>& edges,
                                  const std::vector<int>& prior_ids,
                                  const std::vector<int>& fixed_ids) {
  std::vector<int> ids(prior_ids);
  ids.insert(ids.end(), fixed_ids.begin(), fixed_ids.end());
  ids.reserve(ids.size() + 2 * edges.size());
  for (const auto& [a, b] : edges) {
    ids.push_back(a);
    ids.push_back(b);
  }
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::vector<Arrival> arrivals(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) arrivals[i].id = ids[i];
  const auto arrival_of = [&](int id) -> Arrival& {
    return arrivals[std::lower_bound(ids.begin(), ids.end(), id) - ids.begin()];
  };
  for (size_t k = 0; k < edges.size(); ++k) {
    arrival_of(std::max(edges[k].first, edges[k].second))
        .constraints.push_back(static_cast<int>(k));
  }
  for (size_t p = 0; p < prior_ids.size(); ++p) {
    arrival_of(prior_ids[p]).priors.push_back(static_cast<int>(p));
  }
  for (const int id : fixed_ids) arrival_of(id).fixed = true;
  return arrivals;
}

}  // namespace cbpgo
