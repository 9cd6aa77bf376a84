// The per-edge decisions of a robust solve as CSV (the tools'
// --edge_report): one record per input edge, in input order,
//   edge,id_begin,id_end,decision,reason,odometry_chi2,posterior_chi2,spread,
//   round,s
// decision: trusted / inlier / rejected; reason and the statistics as in
// robust/robust_options.h (EdgeDecision), empty where not computed (round:
// -1 when never accepted). Without
// SolverOptions::robust (a --loss only) every edge is "inlier" or, if in
// SolverSummary::rejected_edges, "rejected" for reason robust_loss. With
// priors, their records follow the edges' (the tools write id_begin = -1).

#ifndef CBPGO_IO_EDGE_REPORT_H_
#define CBPGO_IO_EDGE_REPORT_H_

#include <string>
#include <utility>
#include <vector>

#include "cbpgo/solver.h"

namespace cbpgo {

// `endpoints[k]` = (id_begin, id_end) of edge k (spanning_tree.h's
// EdgeEndpoints); CHECKs that a robust summary has one decision per edge.
std::string EdgeReportCsv(const std::vector<std::pair<int, int>>& endpoints,
                          const SolverSummary& summary);

}  // namespace cbpgo

#endif  // CBPGO_IO_EDGE_REPORT_H_
