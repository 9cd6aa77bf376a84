#include "cbpgo/mcb/minimum_cycle_basis.h"

#include <chrono>
#include <sstream>
#include <string>
#include <vector>

#include "cbpgo/mcb/fundamental_cycle_basis.h"
#include "cbpgo/mcb/isometric_cycles.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/mcb/simplify_graph.h"
#include "cbpgo/mcb/support_vectors.h"

namespace cbpgo {
namespace mcb {

bool MinimumCycleBasisOptions::IsValid(std::string* error) const {
  if (num_threads < 0) {
    *error = "num_threads must be >= 0 (0 = all hardware threads)";
    return false;
  }
  if (max_tree_cache_bytes < 0) {
    *error = "max_tree_cache_bytes must be >= 0";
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
      << " |E|=" << num_edges << " nu=" << nu
      << " total_weight=" << total_weight << " time=" << total_seconds << "s";
  if (!success) out << " (" << message << ")";
  return out.str();
}

std::string MinimumCycleBasisSummary::FullReport() const {
  std::ostringstream out;
  out << "Cycle basis report\n"
      << "  status                 " << (success ? "SUCCESS" : "FAILURE")
      << "\n";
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
      << "  trees cached           " << (trees_cached ? "yes" : "no") << "\n"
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

namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

// Resets *summary and fills the input-graph fields.
void StartSummary(const Graph& graph, MinimumCycleBasisSummary* summary) {
  *summary = MinimumCycleBasisSummary();
  summary->num_vertices = graph.NumVertices();
  summary->num_edges = graph.NumEdges();
  summary->num_components = graph.ConnectedComponents(nullptr);
  summary->nu =
      summary->num_edges - summary->num_vertices + summary->num_components;
}

}  // namespace

std::vector<Cycle> FundamentalCycleBasis(
    const Graph& graph, const MinimumCycleBasisOptions& options,
    MinimumCycleBasisSummary* summary) {
  (void)options;  // single-threaded, O(|V| + |E| + basis) memory
  const auto start = std::chrono::steady_clock::now();
  StartSummary(graph, summary);
  summary->num_threads = 1;
  std::vector<Cycle> cycles =
      FundamentalCycles(graph, BuildBreadthFirstForest(graph));
  for (const Cycle& cycle : cycles)
    summary->total_weight += graph.Weight(cycle);
  summary->total_seconds = SecondsSince(start);
  summary->success = true;
  return cycles;
}

std::vector<Cycle> MinimumCycleBasis(const Graph& graph,
                                     const MinimumCycleBasisOptions& options,
                                     MinimumCycleBasisSummary* summary) {
  const auto start = std::chrono::steady_clock::now();
  StartSummary(graph, summary);
  summary->num_threads = ResolveNumThreads(options.num_threads);
  std::string error;
  if (!options.IsValid(&error)) {
    summary->message = "invalid options: " + error;
    return {};
  }

  // Algorithm 1, line 1 (Sec. VI-D): same cycle space, far fewer vertices.
  auto stage = std::chrono::steady_clock::now();
  const SimplifiedGraph simplified = SimplifyGraph(graph);
  const Graph& reduced = simplified.graph;
  summary->reduced_vertices = reduced.NumVertices();
  summary->reduced_edges = reduced.NumEdges();
  summary->simplify_seconds = SecondsSince(stage);

  // Lines 2-4: consistent APSP, Horton set, isometric set (Sec. VI-A/B/F).
  IsometricCyclesOptions isometric_options;
  isometric_options.num_threads = summary->num_threads;
  isometric_options.max_memory_bytes = options.max_memory_bytes;
  isometric_options.max_tree_cache_bytes = options.max_tree_cache_bytes;
  std::vector<IsometricCycle> isometric;
  IsometricCyclesStatistics statistics;
  const bool ok = ComputeIsometricCycles(reduced, isometric_options, &isometric,
                                         &statistics, &error);
  summary->apsp_seconds = statistics.pass1_seconds;
  summary->isometric_seconds = statistics.pass2_seconds;
  summary->num_candidates = statistics.num_candidates;
  summary->num_isometric_cycles = static_cast<int64_t>(isometric.size());
  summary->peak_memory_estimate_bytes = statistics.peak_memory_estimate_bytes;
  summary->trees_cached = statistics.trees_cached;
  summary->num_threads = statistics.num_threads;
  if (!ok) {
    summary->message = error;
    summary->total_seconds = SecondsSince(start);
    return {};
  }

  // Lines 5-11: greedy by weight with the support-vector test (Sec. VI-C).
  stage = std::chrono::steady_clock::now();
  const int nu = summary->nu;
  SupportVectorIndependenceTest independence(reduced);
  std::vector<const IsometricCycle*> chosen;
  chosen.reserve(nu);
  for (const IsometricCycle& cycle : isometric) {
    if (static_cast<int>(chosen.size()) == nu) break;
    if (independence.TestAndAdd(cycle.edges)) chosen.push_back(&cycle);
  }
  summary->independence_seconds = SecondsSince(stage);
  if (static_cast<int>(chosen.size()) != nu) {
    summary->message = "internal error: only " + std::to_string(chosen.size()) +
                       " of nu = " + std::to_string(nu) +
                       " independent isometric cycles";
    summary->total_seconds = SecondsSince(start);
    return {};
  }

  // Line 12: chain edges back to degree-2 chains.
  stage = std::chrono::steady_clock::now();
  std::vector<Cycle> basis;
  basis.reserve(nu);
  for (const IsometricCycle* cycle : chosen) {
    basis.push_back(ReconstructCycle(simplified, cycle->walk));
    summary->total_weight += cycle->weight;
  }
  summary->reconstruct_seconds = SecondsSince(stage);
  summary->total_seconds = SecondsSince(start);
  summary->success = true;
  return basis;
}

}  // namespace mcb
}  // namespace cbpgo
