# cbpgo_incremental: replays a pose graph file through cbpgo::IncrementalSolver
# (2D and 3D from one binary: the file says which).
add_executable(cbpgo_incremental incremental_main.cc)
target_compile_options(cbpgo_incremental PRIVATE -Wall -Wextra)
target_link_libraries(cbpgo_incremental PRIVATE cbpgo::cbpgo cbpgo_tool_flags cbpgo_output_directory gflags glog::glog)
if(CBPGO_INSTALL)
  install(TARGETS cbpgo_incremental RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
