# A program of your own that uses an installed cbpgo:
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=/where/cbpgo/is/installed
#   cmake --build build && ./build/pose_graph_3d_cbpgo --input=sphere2500.g2o
cmake_minimum_required(VERSION 3.16)
project(cbpgo_consumer LANGUAGES CXX)

find_package(cbpgo REQUIRED)
find_package(gflags REQUIRED)

add_executable(pose_graph_3d_cbpgo pose_graph_3d_cbpgo.cc)
target_link_libraries(pose_graph_3d_cbpgo PRIVATE cbpgo::cbpgo gflags)
