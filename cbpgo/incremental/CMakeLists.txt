# The incremental solver (issue #13): online PGO in the cycle space.
target_sources(cbpgo PRIVATE
  arrival_order.cc
  incremental_solver.cc
  loop_closure_gate.cc
)
