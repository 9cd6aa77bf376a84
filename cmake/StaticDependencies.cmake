# CBPGO_STATIC_DEPENDENCIES: link SuiteSparse, glog and gflags from their
# static archives (Debian's -dev packages install them beside the shared
# objects) instead of loading them at run time. A 9-pose solve is ~0.5 ms of a
# ~8 ms process, and most of the rest is the kernel and the dynamic loader
# mapping ~25 shared libraries, the same ones the stock Ceres example loads
# (issue #12; docs/performance.md). With these archives a tool loads 13
# shared libraries instead of 25.
#
# Each imported target is pointed at the archive beside its shared object
# only if every shared library the archive's code needs is found: an archive
# does not carry the shared object's own DT_NEEDED list, so those are added
# to the target's link interface. Otherwise the target stays as it was.

# The archive beside a shared object (libfoo.so[.N...] -> libfoo.a), or "".
function(_cbpgo_archive_of shared_object out)
  set(${out} "" PARENT_SCOPE)
  if(shared_object MATCHES "^(.*)\\.so(\\.[0-9.]+)?$")
    set(archive "${CMAKE_MATCH_1}.a")
    if(EXISTS "${archive}")
      set(${out} "${archive}" PARENT_SCOPE)
    endif()
  endif()
endfunction()

# Points `target` at its archive and adds `needed` (libraries, all found) to
# its link interface. Handles both a plain IMPORTED_LOCATION (the SuiteSparse
# targets of Ceres' FindSuiteSparse) and per-configuration ones (glog's and
# gflags' exported targets).
function(_cbpgo_use_archive target)
  if(NOT TARGET ${target})
    return()
  endif()
  set(needed ${ARGN})
  foreach(library IN LISTS needed)
    if(NOT library)
      message(STATUS "cbpgo: ${target} stays shared (a library its archive needs is missing)")
      return()
    endif()
  endforeach()
  get_target_property(configurations ${target} IMPORTED_CONFIGURATIONS)
  set(properties IMPORTED_LOCATION)
  if(configurations)
    foreach(configuration IN LISTS configurations)
      list(APPEND properties IMPORTED_LOCATION_${configuration})
    endforeach()
  endif()
  set(changed FALSE)
  foreach(property IN LISTS properties)
    get_target_property(location ${target} ${property})
    if(NOT location)
      continue()
    endif()
    _cbpgo_archive_of("${location}" archive)
    if(NOT archive)
      message(STATUS "cbpgo: ${target} stays shared (no archive beside ${location})")
      return()
    endif()
    list(APPEND replacements ${property} "${archive}")
    get_filename_component(shared_name "${location}" NAME)
    string(REGEX REPLACE "\\.so.*$" ".so" shared_name "${shared_name}")
    list(APPEND shared_names ${shared_name})
    set(changed TRUE)
  endforeach()
  if(NOT changed)
    return()
  endif()
  # The target's type stays (a SHARED IMPORTED one linked by its full path:
  # IMPORTED_NO_SONAME would turn it into -l<name>, the shared object again).
  set_target_properties(${target} PROPERTIES ${replacements})
  # For test/static_dependencies_test.cmake: the shared objects no tool may
  # load any more.
  list(REMOVE_DUPLICATES shared_names)
  set_property(GLOBAL APPEND PROPERTY CBPGO_STATIC_REPLACED ${shared_names})
  if(needed)
    set_property(TARGET ${target} APPEND PROPERTY INTERFACE_LINK_LIBRARIES ${needed})
  endif()
endfunction()

function(cbpgo_use_static_dependencies)
  # Debian's libmetis5 alone has no libmetis.so development link.
  find_library(CBPGO_METIS_LIBRARY NAMES metis libmetis.so.5)
  find_library(CBPGO_UNWIND_LIBRARY NAMES unwind)
  # CHOLMOD's archive is built with OpenMP (GOMP_* symbols) whatever compiler
  # links it.
  find_library(CBPGO_GOMP_LIBRARY NAMES gomp libgomp.so.1
               HINTS ${CMAKE_CXX_IMPLICIT_LINK_DIRECTORIES})
  find_library(CBPGO_MATH_LIBRARY NAMES m)
  mark_as_advanced(CBPGO_METIS_LIBRARY CBPGO_UNWIND_LIBRARY CBPGO_GOMP_LIBRARY
                   CBPGO_MATH_LIBRARY)
  foreach(component Config AMD CAMD COLAMD CCOLAMD)
    _cbpgo_use_archive(SuiteSparse::${component} ${CBPGO_MATH_LIBRARY})
  endforeach()
  _cbpgo_use_archive(SuiteSparse::CHOLMOD ${CBPGO_METIS_LIBRARY}
                     ${CBPGO_GOMP_LIBRARY} ${CBPGO_MATH_LIBRARY})
  _cbpgo_use_archive(SuiteSparse::SPQR ${CBPGO_MATH_LIBRARY})
  _cbpgo_use_archive(CXSparse::CXSparse ${CBPGO_MATH_LIBRARY})
  _cbpgo_use_archive(gflags)
  _cbpgo_use_archive(glog::glog ${CBPGO_UNWIND_LIBRARY})
endfunction()
