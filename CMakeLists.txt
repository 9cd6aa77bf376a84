cmake_minimum_required(VERSION 3.16)
project(cbpgo VERSION 0.1.0 LANGUAGES CXX)

# Tests, tools and install rules default ON only when cbpgo is the top-level
# project (not when it is pulled in with add_subdirectory()).
if(CMAKE_SOURCE_DIR STREQUAL PROJECT_SOURCE_DIR)
  set(CBPGO_IS_TOP_LEVEL ON)
else()
  set(CBPGO_IS_TOP_LEVEL OFF)
endif()
option(CBPGO_BUILD_TESTS "Build the GoogleTest suite" ${CBPGO_IS_TOP_LEVEL})
option(CBPGO_BUILD_EXAMPLES "Build the command-line tools and examples" ${CBPGO_IS_TOP_LEVEL})
option(CBPGO_INSTALL "Generate install rules" ${CBPGO_IS_TOP_LEVEL})
# Static by default, as Ceres (and Debian's libceres-dev): the tools then load
# two shared objects fewer, 0.5 ms of a 6 ms run on a small graph (issue #12).
option(BUILD_SHARED_LIBS "Build cbpgo as a shared library" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
include(GNUInstallDirs)
# Installed tools and libcbpgo find the libraries installed beside them
# (libcbpgo needs libcbpgo_mcb) without LD_LIBRARY_PATH. Only for shared
# builds: static tools need no RPATH, and CMake pads the build tree's to the
# install one's length with empty entries ("::::"), which the loader reads
# as the working directory: every library was first searched there (110
# failed opens per run of a tool, 3% of a tinyGrid3D run; and a libglog.so.1
# in the working directory would have been loaded).
if(CBPGO_IS_TOP_LEVEL AND BUILD_SHARED_LIBS AND NOT DEFINED CMAKE_INSTALL_RPATH)
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# --- Hardening (docs/hardening.md): sanitizers for the whole build, and the
# libFuzzer targets of fuzz/ (clang only).
option(CBPGO_SANITIZE "Build everything with AddressSanitizer + UBSan" OFF)
option(CBPGO_SANITIZE_THREAD "Build everything with ThreadSanitizer" OFF)
option(CBPGO_FUZZ "Build the libFuzzer targets in fuzz/ (clang only)" OFF)
if(CBPGO_SANITIZE AND CBPGO_SANITIZE_THREAD)
  message(FATAL_ERROR "CBPGO_SANITIZE and CBPGO_SANITIZE_THREAD exclude each other")
endif()
if(CBPGO_SANITIZE_THREAD)
  # cmake/sanitize.sh thread: the concurrency test under TSan. Ceres,
  # SuiteSparse and glog are uninstrumented system libraries; their
  # synchronization through pthreads is still seen (docs/hardening.md).
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()
if(CBPGO_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under gcc's ASan (__SANITIZE_ADDRESS__) Eigen stops trusting glibc's
  # 16-byte-aligned malloc and switches to its handmade aligned allocator, so
  # an Eigen matrix allocated in the (uninstrumented) Ceres library and freed
  # in our code reads a header that is not there. Keep Eigen's allocator the
  # same as in libceres.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()
if(CBPGO_FUZZ AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CBPGO_FUZZ=ON needs clang (CXX=clang++)")
endif()
# The fuzz targets live in the ASan + UBSan build (cmake/asan_build.sh), so
# the instrumented library is compiled once for the fuzzers and the tests.
if(CBPGO_FUZZ AND NOT CBPGO_SANITIZE)
  message(FATAL_ERROR "CBPGO_FUZZ=ON needs CBPGO_SANITIZE=ON")
endif()
# --- end hardening

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)   # also defines SuiteSparse::CHOLMOD, glog::glog, gflags
find_package(Threads REQUIRED)

# The tools link SuiteSparse, glog and gflags from their archives where they
# are installed (cmake/StaticDependencies.cmake): on a 9-pose graph the start-
# up of ~26 shared objects is most of a run (issue #12). Only at the top
# level (it changes the imported targets a parent project shares), not for a
# shared libcbpgo (it would carry its own copies), not in the sanitizer
# builds (their start-up does not matter).
if(CBPGO_IS_TOP_LEVEL AND NOT BUILD_SHARED_LIBS AND NOT CBPGO_SANITIZE
   AND NOT CBPGO_SANITIZE_THREAD)
  set(_cbpgo_static_default ON)
else()
  set(_cbpgo_static_default OFF)
endif()
option(CBPGO_STATIC_DEPENDENCIES
       "Link SuiteSparse, glog and gflags from their static archives where installed"
       ${_cbpgo_static_default})
if(CBPGO_STATIC_DEPENDENCIES)
  include(cmake/StaticDependencies.cmake)
  cbpgo_use_static_dependencies()
endif()

add_subdirectory(cbpgo)

if(CBPGO_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

if(CBPGO_FUZZ)
  add_subdirectory(fuzz)
endif()

if(CBPGO_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()

if(CBPGO_INSTALL)
  include(CMakePackageConfigHelpers)
  install(EXPORT cbpgoTargets
          NAMESPACE cbpgo::
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cbpgo)
  configure_package_config_file(cmake/cbpgoConfig.cmake.in
          ${CMAKE_CURRENT_BINARY_DIR}/cbpgoConfig.cmake
          INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cbpgo)
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/cbpgoConfigVersion.cmake
          COMPATIBILITY SameMajorVersion)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/cbpgoConfig.cmake
                ${CMAKE_CURRENT_BINARY_DIR}/cbpgoConfigVersion.cmake
          DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/cbpgo)
endif()
