# libFuzzer targets (CBPGO_FUZZ=ON, clang only): the readers and the solver.
# Run them with fuzz/run_fuzzers.sh.
#
# The readers need only Eigen and glog, so the fuzz build compiles the reader
# sources themselves, instrumented, rather than the whole (Ceres) library: the
# fuzz build stays a few files, and coverage feedback covers only the code
# under test.
set(CBPGO_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined -g -O1)
add_library(cbpgo_fuzz_readers STATIC
  ${PROJECT_SOURCE_DIR}/cbpgo/io/pose_graph_reader.cc
  ${PROJECT_SOURCE_DIR}/cbpgo/spanning_tree.cc)
target_compile_features(cbpgo_fuzz_readers PUBLIC cxx_std_17)
target_compile_options(cbpgo_fuzz_readers PRIVATE ${CBPGO_FUZZ_FLAGS})
target_include_directories(cbpgo_fuzz_readers PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cbpgo_fuzz_readers PUBLIC Eigen3::Eigen glog::glog)

foreach(target pose_graph_fuzzer poses_fuzzer)
  add_executable(${target} ${target}.cc)
  target_compile_options(${target} PRIVATE ${CBPGO_FUZZ_FLAGS} -Wall -Wextra)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${target} PRIVATE cbpgo_fuzz_readers)
endforeach()

# The solver fuzzer links the whole library (Ceres, SuiteSparse and glog stay
# uninstrumented system libraries): cbpgo and cbpgo_mcb are compiled with the
# fuzz flags in this build, so coverage and ASan/UBSan reach the solvers.
# Eigen's allocator must match libceres' (see CBPGO_SANITIZE in the top
# CMakeLists.txt).
foreach(library cbpgo cbpgo_mcb)
  target_compile_options(${library} PRIVATE ${CBPGO_FUZZ_FLAGS})
endforeach()
target_compile_definitions(cbpgo PUBLIC EIGEN_MALLOC_ALREADY_ALIGNED=1)
add_executable(solver_fuzzer solver_fuzzer.cc)
target_compile_options(solver_fuzzer PRIVATE ${CBPGO_FUZZ_FLAGS} -Wall -Wextra)
target_link_options(solver_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(solver_fuzzer PRIVATE cbpgo::cbpgo glog::glog)
