# Installs the build tree into a fresh prefix, then configures and builds
# examples/consumer against it with find_package(cbpgo), and runs the result
# on a tiny graph: the contract of the CMake package.
#   cmake -DBINARY_DIR=... -DSOURCE_DIR=... -DWORK_DIR=... -P install_consumer_test.cmake
foreach(var BINARY_DIR SOURCE_DIR WORK_DIR)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "${var} not set")
  endif()
endforeach()
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR})

function(run)
  execute_process(COMMAND ${ARGN} WORKING_DIRECTORY ${WORK_DIR}
                  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "failed (${result}): ${ARGN}\n${out}\n${err}")
  endif()
endfunction()

run(${CMAKE_COMMAND} --install ${BINARY_DIR} --prefix ${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/examples/consumer -B ${WORK_DIR}/build
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/build)
file(WRITE ${WORK_DIR}/triangle.g2o
"VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1
VERTEX_SE3:QUAT 1 1 0 0 0 0 0 1
VERTEX_SE3:QUAT 2 1 1 0 0 0 0 1
EDGE_SE3:QUAT 0 1 1 0 0 0 0 0 1 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 1000 0 0 1000 0 1000
EDGE_SE3:QUAT 1 2 0 1 0 0 0 0 1 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 1000 0 0 1000 0 1000
EDGE_SE3:QUAT 0 2 1.1 0.9 0 0 0 0 1 100 0 0 0 0 0 100 0 0 0 0 100 0 0 0 1000 0 0 1000 0 1000
")
run(${WORK_DIR}/build/pose_graph_3d_cbpgo --input=${WORK_DIR}/triangle.g2o)
if(NOT EXISTS ${WORK_DIR}/poses_optimized.txt)
  message(FATAL_ERROR "the consumer wrote no poses_optimized.txt")
endif()
message(STATUS "consumer built against the installed cbpgo and ran")
