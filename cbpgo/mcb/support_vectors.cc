#include "cbpgo/mcb/support_vectors.h"

#include <algorithm>
#include <vector>

#include "cbpgo/mcb/check.h"

namespace cbpgo {
namespace mcb {

SupportVectorIndependenceTest::SupportVectorIndependenceTest(const Graph& graph)
    : graph_(graph),
      forest_parent_(graph.NumVertices()),
      status_(graph.NumEdges(), kUnseen),
      supports_of_edge_(graph.NumEdges()) {
  for (int x = 0; x < graph.NumVertices(); ++x) forest_parent_[x] = x;
}

int SupportVectorIndependenceTest::Find(int x) {
  while (forest_parent_[x] != x) {
    forest_parent_[x] = forest_parent_[forest_parent_[x]];
    x = forest_parent_[x];
  }
  return x;
}

void SupportVectorIndependenceTest::Toggle(int j, int e) {
  std::vector<int>& support = supports_[j];
  auto it = std::lower_bound(support.begin(), support.end(), e);
  std::vector<int>& owners = supports_of_edge_[e];
  if (it != support.end() && *it == e) {
    support.erase(it);
    auto owner = std::find(owners.begin(), owners.end(), j);
    CBPGO_MCB_CHECK(owner != owners.end());
    *owner = owners.back();
    owners.pop_back();
  } else {
    support.insert(it, e);
    owners.push_back(j);
  }
}

void SupportVectorIndependenceTest::UpdateStatus(int e) {
  if (status_[e] == kTree || status_[e] == kUnseen) return;
  status_[e] = supports_of_edge_[e].empty() ? kRetired : kSupported;
}

void SupportVectorIndependenceTest::OddSupports(
    const std::vector<int>& relevant, std::vector<int>* odd) {
  // <C, S_j> mod 2 for every S_j touching C, via the inverted index.
  odd->clear();
  scratch_.clear();
  for (const int e : relevant) {
    for (const int j : supports_of_edge_[e]) {
      if (parity_[j] == 0) scratch_.push_back(j);
      parity_[j] ^= 1;
      parity_[j] |= 2;  // bit 1: seen
    }
  }
  for (const int j : scratch_) {
    if (parity_[j] & 1) odd->push_back(j);
    parity_[j] = 0;
  }
  std::sort(odd->begin(), odd->end());
}

bool SupportVectorIndependenceTest::TestAndAdd(
    const std::vector<int>& cycle_edges) {
  std::vector<int> relevant;  // C ∩ E_S
  std::vector<int> fresh;     // new edges
  for (const int e : cycle_edges) {
    if (status_[e] == kSupported) relevant.push_back(e);
    if (status_[e] == kUnseen) fresh.push_back(e);
  }
  std::vector<int> odd;
  if (!fresh.empty()) {
    ++num_new_edge_shortcuts_;
    std::vector<int> off_tree;
    for (const int e : fresh) {
      const int a = Find(graph_.edge(e).u);
      const int b = Find(graph_.edge(e).v);
      if (a != b) {
        forest_parent_[a] = b;
        status_[e] = kTree;
      } else {
        off_tree.push_back(e);
        status_[e] = kRetired;
      }
    }
    // The new edges of a cycle can never all enter the forest: the forest
    // spans every seen edge's endpoints, so C's new edges close a cycle.
    CBPGO_MCB_CHECK(!off_tree.empty());
    OddSupports(relevant, &odd);
    for (const int j : odd) Toggle(j, off_tree[0]);  // S_j += {e_1}
    for (size_t k = 1; k < off_tree.size(); ++k) {
      supports_.push_back({});
      parity_.push_back(0);
      const int j = static_cast<int>(supports_.size()) - 1;
      Toggle(j, off_tree[k - 1]);
      Toggle(j, off_tree[k]);
      ++num_active_;
    }
    for (const int e : off_tree) UpdateStatus(e);
    ++num_accepted_;
    return true;
  }
  ++num_support_tests_;
  if (relevant.empty()) return false;
  OddSupports(relevant, &odd);
  if (odd.empty()) return false;  // Lemma 3: dependent
  int l = odd[0];
  for (const int j : odd) {
    if (supports_[j].size() < supports_[l].size()) l = j;
  }
  const std::vector<int> evidence = supports_[l];
  for (const int j : odd) {
    if (j == l) continue;
    for (const int e : evidence) Toggle(j, e);  // S_j += S_l
  }
  for (const int e : evidence) Toggle(l, e);  // retire S_l
  --num_active_;
  for (const int e : evidence) UpdateStatus(e);
  ++num_accepted_;
  return true;
}

}  // namespace mcb
}  // namespace cbpgo
