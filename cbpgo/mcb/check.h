// Assertions for programmer errors inside cbpgo::mcb.
//
// The MCB library depends on the standard library only (no glog), so it has
// its own always-on CHECK: on failure it prints file:line and the condition
// to stderr and aborts. Never used for errors in user data; those are
// reported through MinimumCycleBasisSummary::message.

#ifndef CBPGO_MCB_CHECK_H_
#define CBPGO_MCB_CHECK_H_

#include <cstdio>
#include <cstdlib>

#define CBPGO_MCB_CHECK(condition)                                          \
  do {                                                                      \
    if (!(condition)) {                                                     \
      std::fprintf(stderr, "%s:%d: CBPGO_MCB_CHECK failed: %s\n", __FILE__, \
                   __LINE__, #condition);                                   \
      std::abort();                                                         \
    }                                                                       \
  } while (0)

#endif  // CBPGO_MCB_CHECK_H_
