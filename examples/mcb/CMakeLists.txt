# The cbpgo_mcb tool. Its target is cbpgo_mcb_tool because the MCB library
# target already owns the name cbpgo_mcb; the binary is still cbpgo_mcb.
add_executable(cbpgo_mcb_tool cbpgo_mcb.cc)
set_target_properties(cbpgo_mcb_tool PROPERTIES OUTPUT_NAME cbpgo_mcb)
target_compile_options(cbpgo_mcb_tool PRIVATE -Wall -Wextra)
target_link_libraries(cbpgo_mcb_tool PRIVATE cbpgo::cbpgo cbpgo_tool_flags gflags glog::glog)
if(CBPGO_INSTALL)
  install(TARGETS cbpgo_mcb_tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
