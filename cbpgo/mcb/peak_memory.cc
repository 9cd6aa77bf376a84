#include "cbpgo/mcb/peak_memory.h"

#include <fstream>
#include <string>

namespace cbpgo {
namespace mcb {

int64_t PeakResidentSetBytes() {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmHWM:", 0) == 0) {
      return std::stoll(line.substr(6)) * 1024;  // reported in kB
    }
  }
  return -1;
}

}  // namespace mcb
}  // namespace cbpgo
