#include "cbpgo/mcb/parallel_for.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace cbpgo {
namespace mcb {

int ResolveNumThreads(int requested) {
  if (requested > 0) return requested;
  // Read once: glibc answers hardware_concurrency() from sysfs (an open and a
  // read), and solvers resolve their thread count in every SQP iteration.
  static const int cores =
      static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  return cores;
}

void ParallelFor(int begin, int end, int num_threads,
                 const std::function<void(int thread, int index)>& body,
                 int min_per_thread) {
  if (end <= begin) return;
  num_threads = std::max(
      1, std::min(num_threads, (end - begin) / std::max(1, min_per_thread)));
  if (num_threads == 1) {
    for (int i = begin; i < end; ++i) body(0, i);
    return;
  }
  // Chunks small enough to balance uneven per-source costs, large enough to
  // keep the atomic off the profile.
  const int chunk = std::max(1, (end - begin) / (num_threads * 64));
  std::atomic<int> next(begin);
  auto worker = [&](int thread) {
    while (true) {
      const int first = next.fetch_add(chunk);
      if (first >= end) return;
      const int last = std::min(end, first + chunk);
      for (int i = first; i < last; ++i) body(thread, i);
    }
  };
  std::vector<std::thread> threads;
  for (int t = 1; t < num_threads; ++t) threads.emplace_back(worker, t);
  worker(0);
  for (std::thread& thread : threads) thread.join();
}

}  // namespace mcb
}  // namespace cbpgo
