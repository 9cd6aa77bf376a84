# Command-line tools (gflags) and example programs, one folder each.
# (examples/consumer is a separate project built against the installed
# package; see test/install_consumer_test.cmake.)
add_subdirectory(common)       # cbpgo_tool_flags: --help of every tool
add_subdirectory(pose_graph)   # cbpgo_pose_graph_2d / _3d
add_subdirectory(mcb)          # cbpgo_mcb
add_subdirectory(simulate)     # cbpgo_simulate
add_subdirectory(objective)    # cbpgo_objective
add_subdirectory(incremental)  # cbpgo_incremental
add_subdirectory(benchmark)    # benchmarks (print numbers; not tests)
