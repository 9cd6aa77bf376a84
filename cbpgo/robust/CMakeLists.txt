# The robust back end: loop-closure screening, robust solve, second chance.
target_sources(cbpgo PRIVATE
  odometry_cycles.cc
  pairwise_consistency.cc
  relative_pose_covariance.cc
  robust_options.cc
  robust_solver.cc
  tail_reach.cc
)
