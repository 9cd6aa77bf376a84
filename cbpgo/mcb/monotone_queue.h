// Monotone priority queue of (key, vertex) for Dijkstra-type searches.
//
// Keys are path weights: non-negative, and every pushed key is >= the key of
// the last pop (Dijkstra's monotonicity). With a small maximum edge weight W
// it is Dial's bucket queue: W + 1 circular buckets, O(1) push and amortized
// O(1) pop; otherwise a binary heap. Entries are never decreased in place:
// the caller pushes again and discards stale pops (key != current distance).
// Pop order among equal keys is unspecified (callers must not depend on it).

#ifndef CBPGO_MCB_MONOTONE_QUEUE_H_
#define CBPGO_MCB_MONOTONE_QUEUE_H_

#include <algorithm>
#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

#include "cbpgo/mcb/check.h"

namespace cbpgo {
namespace mcb {

class MonotoneQueue {
 public:
  // Largest edge weight for which buckets are used.
  static constexpr int64_t kMaxBucketWeight = 1 << 12;

  explicit MonotoneQueue(int64_t max_edge_weight);

  void Clear();
  bool Empty() const { return size_ == 0; }
  inline void Push(int64_t key, int vertex);
  // Requires !Empty().
  inline std::pair<int64_t, int> Pop();
  // The key the next Pop() returns (stale entries included). Requires
  // !Empty().
  inline int64_t MinKey();

 private:
  bool use_buckets_;
  std::vector<std::vector<int>> buckets_;
  int64_t current_key_ = 0;
  int64_t size_ = 0;
  std::vector<std::pair<int64_t, int>> heap_;
};

// Hot path: defined here to be inlined into the shortest-path loops.
inline void MonotoneQueue::Push(int64_t key, int vertex) {
  ++size_;
  if (use_buckets_) {
    // Monotone keys within W of the current one (a programmer error if not).
    CBPGO_MCB_CHECK(key >= current_key_ &&
                    key - current_key_ < static_cast<int64_t>(buckets_.size()));
    buckets_[key % buckets_.size()].push_back(vertex);
  } else {
    heap_.emplace_back(key, vertex);
    std::push_heap(heap_.begin(), heap_.end(),
                   std::greater<std::pair<int64_t, int>>());
  }
}

inline std::pair<int64_t, int> MonotoneQueue::Pop() {
  --size_;
  if (use_buckets_) {
    const int64_t count = static_cast<int64_t>(buckets_.size());
    while (buckets_[current_key_ % count].empty()) ++current_key_;
    std::vector<int>& bucket = buckets_[current_key_ % count];
    const int vertex = bucket.back();
    bucket.pop_back();
    return {current_key_, vertex};
  }
  std::pop_heap(heap_.begin(), heap_.end(),
                std::greater<std::pair<int64_t, int>>());
  const std::pair<int64_t, int> top = heap_.back();
  heap_.pop_back();
  return top;
}

inline int64_t MonotoneQueue::MinKey() {
  if (use_buckets_) {
    const int64_t count = static_cast<int64_t>(buckets_.size());
    while (buckets_[current_key_ % count].empty()) ++current_key_;
    return current_key_;
  }
  return heap_.front().first;
}

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_MONOTONE_QUEUE_H_
