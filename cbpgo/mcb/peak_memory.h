// Peak resident set size of this process, for the tools' reports.

#ifndef CBPGO_MCB_PEAK_MEMORY_H_
#define CBPGO_MCB_PEAK_MEMORY_H_

#include <cstdint>

namespace cbpgo {
namespace mcb {

// VmHWM of /proc/self/status in bytes; -1 where it cannot be read.
int64_t PeakResidentSetBytes();

}  // namespace mcb
}  // namespace cbpgo

#endif  // CBPGO_MCB_PEAK_MEMORY_H_
