// cbpgo_mcb: minimum (or fundamental) cycle basis of a pose graph's topology.
//
//   cbpgo_mcb --input=FILE [--basis=mcb|fcb] [--cycles_out=FILE]
//             [--json=FILE] [--threads=N]
//
// Reads every format cbpgo reads (g2o / TORO, 2D / 3D); only the topology is
// used, every edge weighs 1. --cycles_out writes one cycle per line as tokens
// <edge><dir>: <edge> is the 0-based index of the edge among the file's edge
// lines (file order), <dir> is '+' when the walk goes from the edge's first
// vertex to its second (id_begin -> id_end), '-' otherwise; tokens in walk
// order. --json writes the summary numbers. Prints the full report.

#include <cstdio>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "cbpgo/io/atomic_file.h"
#include "cbpgo/io/json_writer.h"
#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/mcb/peak_memory.h"
#include "cbpgo/pose_graph_topology.h"
#include "examples/common/tool_flags.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_string(input, "", "pose graph file (g2o or TORO, 2D or 3D)");
DEFINE_string(basis, "mcb",
              "mcb (minimum cycle basis) or fcb (BFS fundamental)");
DEFINE_string(cycles_out, "", "write the cycles here, one per line");
DEFINE_string(json, "", "write the summary as JSON here");
DEFINE_int32(threads, 0, "worker threads, 0 = all cores");
DEFINE_int64(max_memory_mb, 16384, "fail cleanly above this working set");
DEFINE_int64(max_tree_cache_mb, 1024,
             "keep shortest-path trees if 2|V|^2 bytes fit; 0 = two-pass");

namespace {

std::string CyclesText(const std::vector<cbpgo::mcb::Cycle>& cycles) {
  std::ostringstream out;
  for (const cbpgo::mcb::Cycle& cycle : cycles) {
    for (size_t i = 0; i < cycle.size(); ++i) {
      // Graph edges were added as (id_begin, id_end), so +1 means begin->end.
      out << (i ? " " : "") << cycle[i].edge
          << (cycle[i].direction > 0 ? '+' : '-');
    }
    out << '\n';
  }
  return out.str();
}

std::string SummaryJson(const cbpgo::mcb::MinimumCycleBasisSummary& s) {
  cbpgo::JsonWriter json;
  json.BeginObject();
  json.Key("vertices").Int(s.num_vertices);
  json.Key("edges").Int(s.num_edges);
  json.Key("components").Int(s.num_components);
  json.Key("nu").Int(s.nu);
  json.Key("reduced_vertices").Int(s.reduced_vertices);
  json.Key("reduced_edges").Int(s.reduced_edges);
  json.Key("candidates").Int(s.num_candidates);
  json.Key("total_weight").Int(s.total_weight);
  json.Key("threads").Int(s.num_threads);
  json.Key("peak_rss_mb")
      .Double(cbpgo::mcb::PeakResidentSetBytes() / 1048576.0);
  json.Key("seconds").BeginObject();
  json.Key("simplify").Double(s.simplify_seconds);
  json.Key("apsp").Double(s.apsp_seconds);
  json.Key("isometric").Double(s.isometric_seconds);
  json.Key("independence").Double(s.independence_seconds);
  json.Key("reconstruct").Double(s.reconstruct_seconds);
  json.Key("total").Double(s.total_seconds);
  json.EndObject();
  json.EndObject();
  return json.str() + "\n";
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage(
      "cbpgo_mcb --input=FILE [--basis=mcb|fcb] [--cycles_out=FILE] "
      "[--json=FILE] [--threads=N]");
  cbpgo::ParseToolFlags(__FILE__, &argc, &argv);
  google::InitGoogleLogging(argv[0]);
  if (FLAGS_input.empty()) {
    std::fprintf(stderr, "cbpgo_mcb: --input=FILE is required\n");
    return 2;
  }
  if (FLAGS_basis != "mcb" && FLAGS_basis != "fcb") {
    std::fprintf(stderr, "cbpgo_mcb: --basis must be mcb or fcb, not '%s'\n",
                 FLAGS_basis.c_str());
    return 2;
  }
  if (FLAGS_threads < 0 || FLAGS_max_memory_mb <= 0 ||
      FLAGS_max_tree_cache_mb < 0) {
    std::fprintf(stderr,
                 "cbpgo_mcb: need --threads >= 0, --max_memory_mb > 0, "
                 "--max_tree_cache_mb >= 0\n");
    return 2;
  }

  cbpgo::PoseGraphFile file;
  std::string error;
  if (!cbpgo::ReadPoseGraphFile(FLAGS_input, &file, &error)) {
    std::fprintf(stderr, "cbpgo_mcb: %s\n", error.c_str());
    return 1;
  }
  // Topology only: edge k = k-th edge line, oriented id_begin -> id_end.
  const cbpgo::mcb::Graph graph = cbpgo::PoseGraphTopology(file, nullptr);

  cbpgo::mcb::MinimumCycleBasisOptions options;
  options.num_threads = FLAGS_threads;
  options.max_memory_bytes = FLAGS_max_memory_mb << 20;
  options.max_tree_cache_bytes = FLAGS_max_tree_cache_mb << 20;
  cbpgo::mcb::MinimumCycleBasisSummary summary;
  const std::vector<cbpgo::mcb::Cycle> cycles =
      FLAGS_basis == "mcb"
          ? cbpgo::mcb::MinimumCycleBasis(graph, options, &summary)
          : cbpgo::mcb::FundamentalCycleBasis(graph, options, &summary);
  std::printf("%s", summary.FullReport().c_str());
  if (!summary.success) {
    std::fprintf(stderr, "cbpgo_mcb: %s\n", summary.message.c_str());
    return 1;
  }
  if (!FLAGS_cycles_out.empty() &&
      !cbpgo::WriteFileAtomically(FLAGS_cycles_out, CyclesText(cycles),
                                  &error)) {
    std::fprintf(stderr, "cbpgo_mcb: %s\n", error.c_str());
    return 1;
  }
  if (!FLAGS_json.empty() &&
      !cbpgo::WriteFileAtomically(FLAGS_json, SummaryJson(summary), &error)) {
    std::fprintf(stderr, "cbpgo_mcb: %s\n", error.c_str());
    return 1;
  }
  return 0;
}
