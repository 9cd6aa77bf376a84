#include "cbpgo/mcb/monotone_queue.h"

#include <algorithm>
#include <functional>
#include <utility>

#include "cbpgo/mcb/check.h"

namespace cbpgo {
namespace mcb {

MonotoneQueue::MonotoneQueue(int64_t max_edge_weight)
    : use_buckets_(max_edge_weight <= kMaxBucketWeight) {
  // Keys in the queue span at most W + 1 consecutive values.
  if (use_buckets_) buckets_.resize(std::max<int64_t>(1, max_edge_weight) + 1);
}

void MonotoneQueue::Clear() {
  for (std::vector<int>& bucket : buckets_) bucket.clear();
  heap_.clear();
  current_key_ = 0;
  size_ = 0;
}

}  // namespace mcb
}  // namespace cbpgo
