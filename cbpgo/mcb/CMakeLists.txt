add_library(cbpgo_mcb)
add_library(cbpgo::mcb ALIAS cbpgo_mcb)
set_target_properties(cbpgo_mcb PROPERTIES EXPORT_NAME mcb VERSION ${PROJECT_VERSION})
target_compile_features(cbpgo_mcb PUBLIC cxx_std_17)
target_compile_options(cbpgo_mcb PRIVATE -Wall -Wextra)
target_include_directories(cbpgo_mcb PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(cbpgo_mcb PRIVATE Threads::Threads)
target_sources(cbpgo_mcb PRIVATE
  fundamental_cycle_basis.cc
  graph.cc
  incremental_cycle_basis.cc
  isometric_cycles.cc
  lex_dijkstra.cc
  minimum_cycle_basis.cc
  monotone_queue.cc
  parallel_for.cc
  peak_memory.cc
  simplify_graph.cc
  support_vectors.cc
)

if(CBPGO_INSTALL)
  install(TARGETS cbpgo_mcb EXPORT cbpgoTargets
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
          ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
          RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
