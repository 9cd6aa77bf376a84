// Table II of the paper for given pose-graph files: reduced graph size, MCB
// stage times (median of --repetitions runs), and the consistent-APSP cost
// of LexDijkstra against plain Dijkstra APSP on the same reduced graph.
//
//   mcb_benchmark --repetitions=5 --threads=0 a.g2o b.g2o ...
//   mcb_benchmark --synthetic_poses=30000 --synthetic_cycle_ratio=0.25
//
// --synthetic_poses generates a random walk on a grid with loop closures
// (topology only) until nu/|E| reaches the cycle ratio, then benchmarks it.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "cbpgo/io/pose_graph_reader.h"
#include "cbpgo/mcb/lex_dijkstra.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/mcb/parallel_for.h"
#include "cbpgo/mcb/peak_memory.h"
#include "cbpgo/mcb/simplify_graph.h"
#include "cbpgo/pose_graph_topology.h"
#include "examples/common/tool_flags.h"
#include "gflags/gflags.h"
#include "glog/logging.h"

DEFINE_int32(repetitions, 3, "runs per file; medians are reported");
DEFINE_int32(threads, 0, "worker threads, 0 = all cores");
DEFINE_int32(synthetic_poses, 0, "also benchmark a generated graph of N poses");
DEFINE_double(synthetic_cycle_ratio, 0.25, "nu/|E| of the generated graph");
DEFINE_int32(seed, 1, "seed of the generated graph");
DEFINE_int64(max_tree_cache_mb, 1024,
             "keep shortest-path trees if 2|V|^2 bytes fit; 0 = two-pass");

namespace {

using cbpgo::mcb::Graph;

double Median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

double Seconds(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start)
      .count();
}

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) == 0) {
      return line.substr(line.find(':') + 2);
    }
  }
  return "unknown";
}

bool LoadTopology(const std::string& path, Graph* graph, std::string* error) {
  cbpgo::PoseGraphFile file;
  if (!cbpgo::ReadPoseGraphFile(path, &file, error)) return false;
  *graph = cbpgo::PoseGraphTopology(file, nullptr);
  return true;
}

// Random walk on a grid, odometry i -> i+1; whenever the walk revisits a grid
// cell, a loop closure to an earlier pose there, until nu/|E| >= ratio. The
// walk prefers going straight so it explores before it loops.
Graph SyntheticGraph(int poses, double ratio, int seed) {
  std::mt19937 rng(seed);
  Graph graph(poses);
  std::vector<std::vector<int>> visits;  // per cell
  const int side = static_cast<int>(std::sqrt(poses / 4.0)) + 2;
  visits.resize(side * side);
  int x = side / 2, y = side / 2, heading = 0;
  const int dx[4] = {1, 0, -1, 0};
  const int dy[4] = {0, 1, 0, -1};
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  int closures = 0;
  for (int i = 0; i < poses; ++i) {
    if (i > 0) graph.AddEdge(i - 1, i);
    std::vector<int>& here = visits[y * side + x];
    // For a connected graph nu = closures, |E| = i + closures so far: add a
    // closure while (closures + 1) / (|E| + 1) stays within the ratio.
    const double edges = i + closures;
    if (!here.empty() && closures + 1 <= ratio * (edges + 1) &&
        here.back() < i - 1) {
      graph.AddEdge(here[std::uniform_int_distribution<int>(
                        0, static_cast<int>(here.size()) - 1)(rng)],
                    i);
      ++closures;
    }
    here.push_back(i);
    if (uniform(rng) < 0.3)
      heading = (heading + (uniform(rng) < 0.5 ? 1 : 3)) % 4;
    int nx = x + dx[heading], ny = y + dy[heading];
    if (nx < 0 || ny < 0 || nx >= side || ny >= side) {
      heading = (heading + 2) % 4;
      nx = x + dx[heading];
      ny = y + dy[heading];
    }
    x = nx;
    y = ny;
  }
  return graph;
}

void Benchmark(const std::string& name, const Graph& graph, int threads) {
  cbpgo::mcb::MinimumCycleBasisOptions options;
  options.num_threads = threads;
  options.max_tree_cache_bytes = FLAGS_max_tree_cache_mb << 20;
  std::vector<double> simplify, apsp, isometric, independence, total, dijkstra,
      lex;
  cbpgo::mcb::MinimumCycleBasisSummary summary;
  for (int r = 0; r < FLAGS_repetitions; ++r) {
    cbpgo::mcb::MinimumCycleBasis(graph, options, &summary);
    if (!summary.success) {
      std::printf("%-16s FAILED: %s\n", name.c_str(), summary.message.c_str());
      return;
    }
    simplify.push_back(summary.simplify_seconds);
    apsp.push_back(summary.apsp_seconds);
    isometric.push_back(summary.isometric_seconds);
    independence.push_back(summary.independence_seconds);
    total.push_back(summary.total_seconds);
  }
  // APSP on the reduced graph: plain Dijkstra vs LexDijkstra, full trees.
  const cbpgo::mcb::SimplifiedGraph reduced = cbpgo::mcb::SimplifyGraph(graph);
  const Graph& g = reduced.graph;
  std::vector<int64_t> checksum(threads, 0);  // keeps the runs observable
  // Definition-3 tie-breaks (exact ties of weight, r and edge count) of the
  // last LexDijkstra APSP: ~0 with the perturbation.
  std::vector<int64_t> tie_breaks(threads, 0);
  for (int r = 0; r < FLAGS_repetitions; ++r) {
    auto start = std::chrono::steady_clock::now();
    cbpgo::mcb::ForEachDijkstraTree(
        g, threads, [&](int t, int, const cbpgo::mcb::Dijkstra& tree) {
          checksum[t] += tree.Distance(0);
        });
    dijkstra.push_back(Seconds(start));
    start = std::chrono::steady_clock::now();
    std::fill(tie_breaks.begin(), tie_breaks.end(), 0);
    cbpgo::mcb::ForEachLexDijkstraTree(
        g, threads, [&](int t, const cbpgo::mcb::LexDijkstra& tree) {
          checksum[t] += tree.Distance(0);
          tie_breaks[t] += tree.num_tie_breaks();
        });
    lex.push_back(Seconds(start));
  }
  const double d = Median(dijkstra), l = Median(lex);
  std::printf(
      "%-16s %7d %7d %7d %7d %9lld %9lld | %9.3e %9.3e %9.3e %9.3e %9.3e | "
      "%9.3e %9.3e %5.2f %9lld | %8lld\n",
      name.c_str(), summary.num_vertices, summary.num_edges, summary.nu,
      summary.reduced_vertices, static_cast<long long>(summary.reduced_edges),
      static_cast<long long>(summary.num_candidates), Median(simplify),
      Median(apsp), Median(isometric), Median(independence), Median(total), d,
      l, l / d,
      static_cast<long long>(
          std::accumulate(tie_breaks.begin(), tie_breaks.end(), int64_t{0})),
      static_cast<long long>(summary.total_weight));
}

}  // namespace

int main(int argc, char** argv) {
  gflags::SetUsageMessage("mcb_benchmark [flags] FILE...");
  cbpgo::ParseToolFlags(__FILE__, &argc, &argv);
  google::InitGoogleLogging(argv[0]);
  const int threads = cbpgo::mcb::ResolveNumThreads(FLAGS_threads);
  std::printf("# machine: %s, threads: %d, repetitions: %d (medians)\n",
              CpuModel().c_str(), threads, FLAGS_repetitions);
  std::printf(
      "%-16s %7s %7s %7s %7s %9s %9s | %9s %9s %9s %9s %9s | %9s %9s %5s %9s | "
      "%8s\n",
      "graph", "|V|", "|E|", "nu", "|Vr|", "|Er|", "cand", "simplify", "apsp",
      "isometric", "independ", "MCB total", "Dijkstra", "LexDijk", "ratio",
      "ties", "weight");
  int status = 0;
  for (int i = 1; i < argc; ++i) {
    Graph graph;
    std::string error;
    if (!LoadTopology(argv[i], &graph, &error)) {
      std::fprintf(stderr, "%s\n", error.c_str());
      status = 1;
      continue;
    }
    std::string name = argv[i];
    name = name.substr(name.find_last_of('/') + 1);
    Benchmark(name, graph, threads);
  }
  if (FLAGS_synthetic_poses > 0) {
    const Graph graph = SyntheticGraph(FLAGS_synthetic_poses,
                                       FLAGS_synthetic_cycle_ratio, FLAGS_seed);
    Benchmark("synthetic" + std::to_string(FLAGS_synthetic_poses), graph,
              threads);
  }
  std::printf("# peak RSS: %.1f MB\n",
              cbpgo::mcb::PeakResidentSetBytes() / 1048576.0);
  return status;
}
