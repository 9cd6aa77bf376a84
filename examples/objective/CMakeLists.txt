# cbpgo_objective: scores any poses file (cbpgo's, Ceres', g2o's) with the one
# objective f every cbpgo method, test and benchmark reports.
add_executable(cbpgo_objective objective_main.cc)
target_compile_options(cbpgo_objective PRIVATE -Wall -Wextra)
target_link_libraries(cbpgo_objective PRIVATE cbpgo::cbpgo cbpgo_tool_flags gflags glog::glog)
if(CBPGO_INSTALL)
  install(TARGETS cbpgo_objective RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
