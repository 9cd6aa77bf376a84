// Minimal thread pool loop for the per-source shortest-path stages.
//
// ParallelFor(begin, end, num_threads, body) calls body(thread, i) exactly
// once for every i in [begin, end), on `num_threads` std::threads (thread in
// 0..num_threads-1), handing out small chunks dynamically. Results are
// deterministic as long as body(thread, i) writes only to slots owned by i
// or to per-thread state. `min_per_thread` is the fewest indices worth a
// thread of their own: a std::thread costs tens of microseconds to start (far
// more on a loaded machine), so a small loop runs on fewer threads, or inline.

#ifndef CBPGO_MCB_PARALLEL_FOR_H_
#define CBPGO_MCB_PARALLEL_FOR_H_

#include <functional>

namespace cbpgo {
namespace mcb {

// 0 -> std::thread::hardware_concurrency() (at least 1); else `requested`.
int ResolveNumThreads(int requested);

void ParallelFor(int begin, int end, int num_threads,
                 const std::function<void(int thread, int index)>& body,
                 int min_per_thread = 1);

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_PARALLEL_FOR_H_
