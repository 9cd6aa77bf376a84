# Command-line tools (gflags) and example programs. Each folder is one tool.
foreach(dir pose_graph mcb simulate objective benchmark)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
