# libFuzzer targets (CBPGO_FUZZ=ON, clang only): the readers and the solver.
# Run them with fuzz/run_fuzzers.sh.
#
# They are part of the ASan + UBSan build (CBPGO_SANITIZE=ON, which
# instruments everything): the same instrumented library serves the fuzzers
# and the sanitizer test suite, so CI compiles it once. Only cbpgo and
# cbpgo_mcb get libFuzzer's coverage instrumentation (fuzzer-no-link), so the
# feedback is the library's code; the tests linked against it ignore it (the
# sanitizer runtime provides the coverage hooks), and only the fuzz
# executables link libFuzzer itself. Ceres, SuiteSparse and glog stay
# uninstrumented system libraries.
foreach(library cbpgo cbpgo_mcb)
  target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

foreach(target pose_graph_fuzzer poses_fuzzer solver_fuzzer)
  add_executable(${target} ${target}.cc)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link -Wall -Wextra)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${target} PRIVATE cbpgo::cbpgo glog::glog)
endforeach()
