add_executable(mcb_benchmark mcb_benchmark.cc)
target_compile_options(mcb_benchmark PRIVATE -Wall -Wextra)
target_link_libraries(mcb_benchmark PRIVATE cbpgo::cbpgo gflags glog::glog)
