#include "cbpgo/mcb/minimum_cycle_basis.h"

#include <sstream>
#include <string>

namespace cbpgo {
namespace mcb {

bool MinimumCycleBasisOptions::IsValid(std::string* error) const {
  if (num_threads < 0) {
    *error = "num_threads must be >= 0 (0 = all hardware threads)";
    return false;
  }
  if (max_memory_bytes <= 0) {
    *error = "max_memory_bytes must be positive";
    return false;
  }
  return true;
}

std::string MinimumCycleBasisSummary::BriefReport() const {
  std::ostringstream out;
  out << "MCB " << (success ? "SUCCESS" : "FAILURE") << ": |V|=" << num_vertices
      << " |E|=" << num_edges << " nu=" << nu << " total_weight=" << total_weight
      << " time=" << total_seconds << "s";
  if (!success) out << " (" << message << ")";
  return out.str();
}

std::string MinimumCycleBasisSummary::FullReport() const {
  std::ostringstream out;
  out << "Cycle basis report\n"
      << "  status                 " << (success ? "SUCCESS" : "FAILURE") << "\n";
  if (!message.empty()) out << "  message                " << message << "\n";
  out << "  vertices               " << num_vertices << "\n"
      << "  edges                  " << num_edges << "\n"
      << "  components             " << num_components << "\n"
      << "  nu                     " << nu << "\n"
      << "  reduced vertices       " << reduced_vertices << "\n"
      << "  reduced edges          " << reduced_edges << "\n"
      << "  candidates             " << num_candidates << "\n"
      << "  isometric cycles       " << num_isometric_cycles << "\n"
      << "  total weight           " << total_weight << "\n"
      << "  threads                " << num_threads << "\n"
      << "  peak memory estimate   " << peak_memory_estimate_bytes / 1048576.0
      << " MiB\n"
      << "  seconds: simplify      " << simplify_seconds << "\n"
      << "           apsp          " << apsp_seconds << "\n"
      << "           isometric     " << isometric_seconds << "\n"
      << "           independence  " << independence_seconds << "\n"
      << "           reconstruct   " << reconstruct_seconds << "\n"
      << "           total         " << total_seconds << "\n";
  return out.str();
}

}  // namespace mcb
}  // namespace cbpgo
