# Manifolds, cost functions and the vertex-based solver.
target_sources(cbpgo PRIVATE
  pose_graph_cost_functions.cc
  se2_manifold.cc
  se3_manifold.cc
  robust_loss.cc
  marginal_covariance.cc
  vertex_based_problem.cc
  vertex_based_solver.cc
)

# Linearization of the cycle-based problem (Appendix A).
target_sources(cbpgo PRIVATE
  cycle_linearization.cc
)
