add_executable(mcb_benchmark mcb_benchmark.cc)
target_compile_options(mcb_benchmark PRIVATE -Wall -Wextra)
target_link_libraries(mcb_benchmark PRIVATE cbpgo::cbpgo cbpgo_tool_flags gflags glog::glog)

# --- H5: end-to-end benchmark harness (run_benchmarks.sh, README.md) ---
# cbpgo_monte_carlo: Fig. 5 (success rate vs rotation noise), in-process.
add_executable(cbpgo_monte_carlo monte_carlo.cc)
target_compile_options(cbpgo_monte_carlo PRIVATE -Wall -Wextra)
target_link_libraries(cbpgo_monte_carlo PRIVATE cbpgo::cbpgo cbpgo_tool_flags gflags glog::glog)

# Smoke tests of the harnesses (seconds; no network, no apt, no stock Ceres):
# run_benchmarks.sh --quick, then checks of its output. Skips (77) without
# the datasets. The top level enables testing only after adding examples/, so
# an add_test() here would be dropped; the test goes into a ctest file that
# the top-level directory includes instead.
if(CBPGO_BUILD_TESTS)
  find_program(CBPGO_PYTHON3 python3 HINTS /usr/bin)
  if(CBPGO_PYTHON3)
    set(smoke_file ${CMAKE_CURRENT_BINARY_DIR}/benchmark_smoke_test.cmake)
    file(WRITE ${smoke_file}
         "add_test(benchmark_run_benchmarks_smoke [==[${CBPGO_PYTHON3}]==]\n"
         "  [==[${PROJECT_SOURCE_DIR}/test/benchmark/run_benchmarks_smoke_test.py]==]\n"
         "  --build [==[${PROJECT_BINARY_DIR}]==]\n"
         "  --out [==[${CMAKE_CURRENT_BINARY_DIR}/smoke_results]==])\n"
         "set_tests_properties(benchmark_run_benchmarks_smoke PROPERTIES\n"
         "  SKIP_RETURN_CODE 77 TIMEOUT 600)\n"
         # The robust benchmark (issue #11) on a 200-pose simulated graph with
         # a few false loop closures: seconds, no datasets, no gtsam (~60 s
         # instrumented, 120 s on a loaded machine: the bound is only a hang
         # guard).
         "add_test(benchmark_run_robust_benchmark_smoke [==[${CBPGO_PYTHON3}]==]\n"
         "  [==[${PROJECT_SOURCE_DIR}/test/benchmark/run_robust_benchmark_smoke_test.py]==]\n"
         "  --build [==[${PROJECT_BINARY_DIR}]==]\n"
         "  --out [==[${CMAKE_CURRENT_BINARY_DIR}/robust_smoke_results]==])\n"
         "set_tests_properties(benchmark_run_robust_benchmark_smoke PROPERTIES\n"
         "  TIMEOUT 600)\n")
    set_property(DIRECTORY ${PROJECT_SOURCE_DIR} APPEND PROPERTY
                 TEST_INCLUDE_FILES ${smoke_file})
  endif()
endif()
