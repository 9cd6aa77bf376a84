# cbpgo::mcb — graph algorithms only (minimum cycle basis); no Ceres, no Eigen.
add_subdirectory(mcb)

# cbpgo::cbpgo — pose graphs, solvers, I/O. Everything that touches Ceres is
# in ceres_adapter/.
add_library(cbpgo)
add_library(cbpgo::cbpgo ALIAS cbpgo)
set_target_properties(cbpgo PROPERTIES EXPORT_NAME cbpgo VERSION ${PROJECT_VERSION})
target_compile_features(cbpgo PUBLIC cxx_std_17)
target_compile_options(cbpgo PRIVATE -Wall -Wextra)
target_include_directories(cbpgo PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cbpgo
  PUBLIC cbpgo::mcb Ceres::ceres Eigen3::Eigen
  PRIVATE SuiteSparse::CHOLMOD Threads::Threads ${CMAKE_DL_LIBS})

# Core (no Ceres). Owner per block; add new files to your own block.
target_sources(cbpgo PRIVATE
  solver.cc
  method_choice.cc
  rotation_noise_estimate.cc
  io/solver_summary_json.cc
)

target_sources(cbpgo PRIVATE
  objective.cc
)

target_sources(cbpgo PRIVATE
  spanning_tree.cc
  simulation.cc
  false_loop_closures.cc
)

target_sources(cbpgo PRIVATE
  chordal_initialization.cc
  cycle_based_solver.cc
  cycle_space_system.cc
  internal/openmp_team_limit.cc
)

# Hardening (H6): cycle-consistency report.
target_sources(cbpgo PRIVATE
  chi_square.cc
  cycle_consistency.cc
)

add_subdirectory(io)
add_subdirectory(ceres_adapter)
add_subdirectory(robust)
add_subdirectory(incremental)

# ceres_adapter/'s two files that instantiate the autodiff cost functions
# (Jet<double, 7> in 3D): GCC does not inline Eigen's fixed-size loops over a
# Jet's 7 derivatives, and those calls were 40% of CB's linearization (issue
# #12: CB-MCB on tinyGrid3D 0.49 -> 0.20 ms). Forcing them inline changes no
# result. Here, not in ceres_adapter/: a source property is seen only by the
# targets of its directory.
set_source_files_properties(
  ceres_adapter/cycle_linearization.cc ceres_adapter/vertex_based_problem.cc
  PROPERTIES COMPILE_DEFINITIONS
    "EIGEN_STRONG_INLINE=__attribute__((always_inline)) inline")

# H14: fixed vertices and priors contracted into a ground vertex.
target_sources(cbpgo PRIVATE
  ground_contraction.cc
)

# H1: pose-graph topology for the cycle-basis tools.
target_sources(cbpgo PRIVATE
  pose_graph_topology.cc
)

if(CBPGO_INSTALL)
  install(TARGETS cbpgo EXPORT cbpgoTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/
          DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/cbpgo
          FILES_MATCHING PATTERN "*.h")
endif()
