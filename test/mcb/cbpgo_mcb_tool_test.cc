// Runs the cbpgo_mcb binary on datasets and checks its --cycles_out file with
// an independent checker: the edges are read again from the g2o file itself
// (not through the library's reader), every line must be a closed walk with
// no repeated edge, the lines GF(2)-independent (dense elimination on bit
// rows), ν of them, and their total length the MCB weight of REFERENCE.md.

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "gtest/gtest.h"
#include "test/mcb/cycle_basis_checks.h"
#include "test/test_data.h"

namespace cbpgo {
namespace {

// Edge lines of a g2o file, in file order: (first id, second id).
std::vector<std::pair<int, int>> ReadEdgeLines(const std::string& path) {
  std::vector<std::pair<int, int>> edges;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::string tag;
    fields >> tag;
    if (tag.rfind("EDGE", 0) != 0) continue;
    int a, b;
    fields >> a >> b;
    edges.emplace_back(a, b);
  }
  return edges;
}

struct Check {
  int cycles = 0;
  int64_t total_length = 0;
  int rank = 0;
  std::string error;
};

Check CheckCyclesFile(const std::string& cycles_path,
                      const std::vector<std::pair<int, int>>& edges) {
  Check check;
  std::ifstream in(cycles_path);
  std::string line;
  std::vector<std::vector<int>> sets;
  while (std::getline(in, line) && check.error.empty()) {
    std::istringstream tokens(line);
    std::string token;
    std::vector<std::pair<int, int>> walk;  // (from id, to id)
    std::vector<int> set;
    while (tokens >> token) {
      const char dir = token.back();
      const int e = std::stoi(token.substr(0, token.size() - 1));
      if ((dir != '+' && dir != '-') || e < 0 ||
          e >= static_cast<int>(edges.size())) {
        check.error = "bad token " + token;
        break;
      }
      const auto& edge = edges[e];
      walk.push_back(dir == '+' ? edge
                                : std::make_pair(edge.second, edge.first));
      set.push_back(e);
    }
    std::vector<int> sorted = set;
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end()) {
      check.error = "repeated edge in line " + std::to_string(check.cycles + 1);
    }
    for (size_t i = 0; i < walk.size() && check.error.empty(); ++i) {
      if (walk[i].second != walk[(i + 1) % walk.size()].first) {
        check.error = "walk breaks in line " + std::to_string(check.cycles + 1);
      }
    }
    if (walk.empty()) check.error = "empty line";
    check.total_length += static_cast<int64_t>(set.size());
    sets.push_back(std::move(set));
    ++check.cycles;
  }
  check.rank = mcb::testing::Gf2Rank(sets, static_cast<int>(edges.size()));
  return check;
}

struct ToolCase {
  const char* file;
  int nu;
  int64_t mcb_weight;
};

class CbpgoMcbToolTest : public ::testing::TestWithParam<ToolCase> {};

TEST_P(CbpgoMcbToolTest, CyclesFileIsAMinimumCycleBasis) {
  const ToolCase& c = GetParam();
  CBPGO_REQUIRE_DATASET(c.file);
  const std::string input = cbpgo::testing::DatasetPath(c.file);
  const std::string out =
      std::string(CBPGO_BINARY_DIR) + "/test_mcb_tool_" + c.file + ".cycles";
  const std::string json = out + ".json";
  const std::string command = std::string(CBPGO_BINARY_DIR) +
                              "/examples/mcb/cbpgo_mcb --input=" + input +
                              " --cycles_out=" + out + " --json=" + json +
                              " > /dev/null";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const Check check = CheckCyclesFile(out, ReadEdgeLines(input));
  EXPECT_TRUE(check.error.empty()) << check.error;
  EXPECT_EQ(check.cycles, c.nu);
  EXPECT_EQ(check.rank, c.nu);
  EXPECT_EQ(check.total_length, c.mcb_weight);
  std::ifstream summary(json);
  std::stringstream text;
  text << summary.rdbuf();
  EXPECT_NE(text.str().find("\"total_weight\":" + std::to_string(c.mcb_weight)),
            std::string::npos)
      << text.str();
  EXPECT_NE(text.str().find("\"peak_rss_mb\":"), std::string::npos);
  std::remove(out.c_str());
  std::remove(json.c_str());
}

INSTANTIATE_TEST_SUITE_P(Datasets, CbpgoMcbToolTest,
                         ::testing::Values(ToolCase{"MIT.g2o", 20, 1059},
                                           ToolCase{"kitti_00.g2o", 137, 6391},
                                           ToolCase{"intel.g2o", 785, 4412},
                                           ToolCase{"smallGrid3D.g2o", 173,
                                                    692}),
                         [](const ::testing::TestParamInfo<ToolCase>& info) {
                           std::string name = info.param.file;
                           return name.substr(0, name.find('.'));
                         });

TEST(CbpgoMcbTool, BadInputExitsNonZero) {
  const std::string tool =
      std::string(CBPGO_BINARY_DIR) + "/examples/mcb/cbpgo_mcb";
  EXPECT_NE(
      std::system((tool + " --input=/nonexistent.g2o 2> /dev/null").c_str()),
      0);
  EXPECT_NE(std::system((tool + " 2> /dev/null").c_str()), 0);
  EXPECT_NE(
      std::system((tool + " --input=x --basis=other 2> /dev/null").c_str()), 0);
}

}  // namespace
}  // namespace cbpgo
