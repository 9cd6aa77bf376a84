#include "cbpgo/cycle_consistency.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <tuple>
#include <utility>

#include "Eigen/Cholesky"
#include "cbpgo/ceres_adapter/cycle_linearization.h"
#include "cbpgo/chi_square.h"
#include "cbpgo/mcb/minimum_cycle_basis.h"
#include "cbpgo/robust/innovation.h"
#include "cbpgo/spanning_tree.h"
#include "glog/logging.h"

namespace cbpgo {

namespace {

mcb::MinimumCycleBasisOptions BasisOptions(
    const CycleConsistencyOptions& options) {
  mcb::MinimumCycleBasisOptions basis;
  basis.num_threads = options.num_threads;
  basis.max_memory_bytes = options.max_memory_bytes;
  return basis;
}

}  // namespace

bool CycleConsistencyOptions::IsValid(std::string* error) const {
  if (!(confidence > 0.0 && confidence < 1.0)) {
    *error = "confidence must be in (0, 1), got " + std::to_string(confidence);
    return false;
  }
  return BasisOptions(*this).IsValid(error);
}

namespace {

// Greedy set cover of the flagged cycles (see the header comment).
std::vector<SuspectEdge> RankSuspects(
    const std::vector<CycleCheck>& cycles,
    const std::vector<std::pair<int, int>>& endpoints) {
  const int num_edges = static_cast<int>(endpoints.size());
  std::vector<int> num_cycles(num_edges, 0), num_flagged(num_edges, 0);
  std::vector<double> flagged_chi_square(num_edges, 0.0);
  for (const CycleCheck& check : cycles) {
    for (const mcb::OrientedEdge& entry : check.cycle) {
      ++num_cycles[entry.edge];
      if (check.flagged) {
        ++num_flagged[entry.edge];
        flagged_chi_square[entry.edge] += check.chi_square;
      }
    }
  }
  std::vector<bool> explained(cycles.size(), false);
  std::vector<SuspectEdge> suspects;
  std::vector<int> unexplained(num_edges, 0);
  while (true) {
    std::fill(unexplained.begin(), unexplained.end(), 0);
    for (size_t i = 0; i < cycles.size(); ++i) {
      if (!cycles[i].flagged || explained[i]) continue;
      for (const mcb::OrientedEdge& entry : cycles[i].cycle) {
        ++unexplained[entry.edge];
      }
    }
    // Key: more unexplained flagged cycles, fewer consistent cycles, a loop
    // closure, larger flagged chi2; then the lower index.
    auto key = [&](int k) {
      const bool loop_closure =
          !IsOdometry(endpoints[k].first, endpoints[k].second);
      return std::make_tuple(unexplained[k], -(num_cycles[k] - num_flagged[k]),
                             loop_closure, flagged_chi_square[k]);
    };
    int best = -1;
    for (int k = 0; k < num_edges; ++k) {
      if (unexplained[k] == 0) continue;
      if (best < 0 || key(k) > key(best)) best = k;
    }
    if (best < 0) break;
    SuspectEdge suspect;
    suspect.constraint = best;
    suspect.id_begin = endpoints[best].first;
    suspect.id_end = endpoints[best].second;
    suspect.num_cycles = num_cycles[best];
    suspect.num_flagged = num_flagged[best];
    suspect.num_explained = unexplained[best];
    suspects.push_back(suspect);
    for (size_t i = 0; i < cycles.size(); ++i) {
      if (!cycles[i].flagged || explained[i]) continue;
      for (const mcb::OrientedEdge& entry : cycles[i].cycle) {
        if (entry.edge == best) explained[i] = true;
      }
    }
  }
  return suspects;
}

template <typename Traits>
bool Check(const CycleConsistencyOptions& options,
           const typename Traits::Constraints& constraints,
           CycleConsistencyReport* report, std::string* error) {
  using Group = typename Traits::Group;
  using Jacobian = typename Traits::Jacobian;
  using Tangent = typename Traits::Tangent;
  constexpr int kDim = Traits::kTangentSize;
  CHECK(report != nullptr);
  CHECK(error != nullptr);
  *report = CycleConsistencyReport();
  if (!options.IsValid(error)) return false;

  // Omega_k^-1 and Z_k per edge.
  const int num_edges = static_cast<int>(constraints.size());
  std::vector<Jacobian, Eigen::aligned_allocator<Jacobian>> covariances(
      num_edges);
  std::vector<Group> measurements(num_edges);
  for (int k = 0; k < num_edges; ++k) {
    if (!ConstraintCovariance(constraints[k], k, &covariances[k], error)) {
      return false;
    }
    measurements[k] = Traits::Measurement(constraints[k]);
  }

  const std::vector<std::pair<int, int>> endpoints = EdgeEndpoints(constraints);
  const mcb::Graph graph = mcb::GraphFromIdPairs(endpoints, {}, nullptr);
  const mcb::MinimumCycleBasisOptions basis_options = BasisOptions(options);
  mcb::MinimumCycleBasisSummary basis_summary;
  std::vector<mcb::Cycle> basis =
      options.minimum_cycle_basis
          ? mcb::MinimumCycleBasis(graph, basis_options, &basis_summary)
          : mcb::FundamentalCycleBasis(graph, basis_options, &basis_summary);
  if (!basis_summary.success) {
    *error = "cycle basis: " + basis_summary.message;
    return false;
  }

  report->dimension = Traits::kDimension;
  report->degrees_of_freedom = kDim;
  report->confidence = options.confidence;
  report->threshold = ChiSquareQuantile(options.confidence, kDim);
  report->cycles.resize(basis.size());
  std::vector<Jacobian, Eigen::aligned_allocator<Jacobian>> blocks;
  for (size_t i = 0; i < basis.size(); ++i) {
    CycleCheck& check = report->cycles[i];
    check.cycle = std::move(basis[i]);
    Tangent beta;
    if (!LinearizeCycle<Traits>(check.cycle, measurements, &beta, &blocks)) {
      *error = "cycle " + std::to_string(i) + ": linearization failed";
      return false;
    }
    // Sigma_beta = sum_h G_h Omega_(k_h)^-1 G_h^T (first-order propagation
    // of the measurement noise along the cycle).
    Jacobian sigma = Jacobian::Zero();
    for (size_t h = 0; h < check.cycle.size(); ++h) {
      sigma +=
          blocks[h] * covariances[check.cycle[h].edge] * blocks[h].transpose();
    }
    Eigen::LDLT<Jacobian> ldlt(sigma);
    check.error = beta;
    check.chi_square = beta.dot(ldlt.solve(beta));
    if (ldlt.info() != Eigen::Success || !std::isfinite(check.chi_square)) {
      *error = "cycle " + std::to_string(i) +
               ": its covariance is singular or not finite";
      return false;
    }
    check.flagged = check.chi_square > report->threshold;
    if (check.flagged) ++report->num_flagged;
  }
  report->suspects = RankSuspects(report->cycles, endpoints);
  return true;
}

}  // namespace

std::string CycleConsistencyReport::BriefReport() const {
  char buffer[256];
  std::snprintf(buffer, sizeof(buffer),
                "cycle consistency: %zu cycles, %d flagged (chi2(%d) > %.6g at "
                "confidence %.6g), %zu suspect edges",
                cycles.size(), num_flagged, degrees_of_freedom, threshold,
                confidence, suspects.size());
  return buffer;
}

std::string CycleConsistencyReport::ToCsv() const {
  std::string out = "# " + BriefReport() + "\n";
  out +=
      "# cycle,index,length,chi_square,flagged,beta (';'-separated),edges "
      "(constraint index and direction, ';'-separated)\n"
      "# suspect,rank,constraint,id_begin,id_end,num_cycles,num_flagged,"
      "num_explained\n";
  char buffer[64];
  for (size_t i = 0; i < cycles.size(); ++i) {
    const CycleCheck& check = cycles[i];
    std::snprintf(buffer, sizeof(buffer), "%.17g", check.chi_square);
    out += "cycle," + std::to_string(i) + "," +
           std::to_string(check.cycle.size()) + "," + buffer + "," +
           (check.flagged ? "1" : "0") + ",";
    for (int r = 0; r < check.error.size(); ++r) {
      std::snprintf(buffer, sizeof(buffer), "%s%.17g", r > 0 ? ";" : "",
                    check.error[r]);
      out += buffer;
    }
    out += ",";
    for (size_t h = 0; h < check.cycle.size(); ++h) {
      if (h > 0) out += ";";
      out += std::to_string(check.cycle[h].edge) +
             (check.cycle[h].direction > 0 ? "+" : "-");
    }
    out += "\n";
  }
  for (size_t r = 0; r < suspects.size(); ++r) {
    const SuspectEdge& s = suspects[r];
    out += "suspect," + std::to_string(r + 1) + "," +
           std::to_string(s.constraint) + "," + std::to_string(s.id_begin) +
           "," + std::to_string(s.id_end) + "," + std::to_string(s.num_cycles) +
           "," + std::to_string(s.num_flagged) + "," +
           std::to_string(s.num_explained) + "\n";
  }
  return out;
}

bool CheckCycleConsistency(const CycleConsistencyOptions& options,
                           const VectorOfConstraints& constraints,
                           CycleConsistencyReport* report, std::string* error) {
  return Check<CycleTraits3d>(options, constraints, report, error);
}

bool CheckCycleConsistency(const CycleConsistencyOptions& options,
                           const VectorOfConstraints2d& constraints,
                           CycleConsistencyReport* report, std::string* error) {
  return Check<CycleTraits2d>(options, constraints, report, error);
}

}  // namespace cbpgo
