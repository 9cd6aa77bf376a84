# cbpgo_simulate: writes simulated pose graphs with known ground truth.
add_executable(cbpgo_simulate simulate_main.cc)
target_compile_options(cbpgo_simulate PRIVATE -Wall -Wextra)
target_link_libraries(cbpgo_simulate PRIVATE cbpgo::cbpgo cbpgo_tool_flags gflags glog::glog)
if(CBPGO_INSTALL)
  install(TARGETS cbpgo_simulate RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
