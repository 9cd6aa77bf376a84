# cbpgo_pose_graph_2d and cbpgo_pose_graph_3d: drop-in replacements for Ceres'
# pose_graph_2d / pose_graph_3d examples. One source, built once per dimension.
foreach(dimension 2 3)
  set(tool cbpgo_pose_graph_${dimension}d)
  add_executable(${tool} pose_graph_main.cc)
  target_compile_definitions(${tool} PRIVATE CBPGO_TOOL_DIMENSION=${dimension})
  target_compile_options(${tool} PRIVATE -Wall -Wextra)
  target_link_libraries(${tool} PRIVATE cbpgo::cbpgo cbpgo_tool_flags cbpgo_output_directory gflags glog::glog)
  if(CBPGO_INSTALL)
    install(TARGETS ${tool} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
