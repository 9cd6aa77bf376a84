#include "cbpgo/io/edge_report.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "glog/logging.h"

namespace cbpgo {
namespace {

std::string Number(double value) {
  if (!std::isfinite(value)) return std::isnan(value) ? "" : "inf";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.6g", value);
  return buffer;
}

}  // namespace

std::string EdgeReportCsv(const std::vector<std::pair<int, int>>& endpoints,
                          const SolverSummary& summary) {
  const int num_edges = static_cast<int>(endpoints.size());
  std::vector<EdgeDecision> decisions = summary.edge_decisions;
  if (summary.robust) {
    CHECK_EQ(static_cast<int>(decisions.size()), num_edges);
  } else {
    const double nan = std::nan("");
    EdgeDecision inlier;
    inlier.kind = EdgeDecision::Kind::kInlier;
    inlier.reason = EdgeDecision::Reason::kConsistent;
    inlier.odometry_chi_square = inlier.posterior_chi_square =
        inlier.spread = inlier.s = nan;
    decisions.assign(num_edges, inlier);
    for (const int k : summary.rejected_edges) {
      decisions[k].kind = EdgeDecision::Kind::kRejected;
      decisions[k].reason = EdgeDecision::Reason::kRobustLoss;
    }
  }
  std::ostringstream out;
  out << "edge,id_begin,id_end,decision,reason,odometry_chi2,"
         "posterior_chi2,spread,round,s\n";
  for (int k = 0; k < num_edges; ++k) {
    const EdgeDecision& d = decisions[k];
    out << k << ',' << endpoints[k].first << ',' << endpoints[k].second << ','
        << EdgeDecisionKindToString(d.kind) << ','
        << EdgeDecisionReasonToString(d.reason) << ','
        << Number(d.odometry_chi_square) << ','
        << Number(d.posterior_chi_square) << ',' << Number(d.spread) << ','
        << d.round << ',' << Number(d.s) << '\n';
  }
  return out.str();
}

}  // namespace cbpgo
