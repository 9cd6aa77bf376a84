find_package(GTest REQUIRED)
include(GoogleTest)

# Where the dataset tests look for the g2o benchmarks unless $CBPGO_DATA_DIR
# says otherwise: ../shared/datasets beside the checkout.
set(CBPGO_DEFAULT_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/datasets")

# Executables with the longest tests (minutes under the sanitizers): ctest
# starts them first, so that a parallel run does not end waiting on one of
# them (without timings of its own, ctest orders by the COST property).
set(CBPGO_LONG_TESTS tools_pose_graph_tool_outputs_test cycle_based_solver_test
    mcb_minimum_cycle_basis_test mcb_isometric_cycles_test
    robust_robust_solver_test solver_concurrency_test tools_pose_graph_tool_test
    solver_priors_test incremental_incremental_solver_test)

# One executable per *_test.cc, named after the file (test/mcb/graph_test.cc ->
# mcb_graph_test), so a failure names the concept it tests.
file(GLOB_RECURSE CBPGO_TEST_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cc)
foreach(source ${CBPGO_TEST_SOURCES})
  file(RELATIVE_PATH relative ${CMAKE_CURRENT_SOURCE_DIR} ${source})
  string(REGEX REPLACE "\\.cc$" "" name ${relative})
  string(REPLACE "/" "_" name ${name})
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE -Wall -Wextra)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    CBPGO_DEFAULT_DATA_DIR="${CBPGO_DEFAULT_DATA_DIR}"
    CBPGO_BINARY_DIR="${PROJECT_BINARY_DIR}"
    CBPGO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE cbpgo::cbpgo GTest::gmock GTest::gtest_main)
  set(cost 0)
  if(name IN_LIST CBPGO_LONG_TESTS)
    set(cost 1000)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 900 COST ${cost})
endforeach()

# Tests that run the command-line tools need them built first.
if(CBPGO_BUILD_EXAMPLES)
  add_dependencies(tools_pose_graph_tool_test
                   cbpgo_pose_graph_2d cbpgo_pose_graph_3d cbpgo_objective)
  add_dependencies(tools_simulate_tool_test cbpgo_simulate)
  add_dependencies(tools_incremental_tool_test cbpgo_incremental)
  add_dependencies(mcb_cbpgo_mcb_tool_test cbpgo_mcb_tool)
  add_dependencies(tools_tool_help_test cbpgo_pose_graph_2d cbpgo_pose_graph_3d
                   cbpgo_simulate cbpgo_objective cbpgo_mcb_tool mcb_benchmark
                   cbpgo_incremental
                   cbpgo_monte_carlo)
endif()

# The tools load none of the shared objects CBPGO_STATIC_DEPENDENCIES linked
# from archives.
get_property(_cbpgo_replaced GLOBAL PROPERTY CBPGO_STATIC_REPLACED)
if(CBPGO_BUILD_EXAMPLES AND _cbpgo_replaced)
  add_test(NAME static_dependencies
           COMMAND ${CMAKE_COMMAND}
                   -DTOOL=$<TARGET_FILE:cbpgo_pose_graph_3d>
                   "-DREPLACED=${_cbpgo_replaced}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/static_dependencies_test.cmake)
endif()

# The installed CMake package works for another project.
if(CBPGO_INSTALL)
  add_test(NAME install_consumer
           COMMAND ${CMAKE_COMMAND}
                   -DBINARY_DIR=${PROJECT_BINARY_DIR}
                   -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/install_consumer
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer_test.cmake)
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
endif()

# It factorizes with CHOLMOD directly, as the library does inside the limit.
target_link_libraries(internal_openmp_team_limit_test PRIVATE SuiteSparse::CHOLMOD)
