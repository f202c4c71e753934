# The LAMMPS styles pair_style capillary/munsat, pair_style gran/hooke/history/capillary/munsat
# (the contact law and the bridges in one pass) and compute capillary/munsat, built two ways:
#  * lmp_munsat: an executable on the system's liblammps (Debian's liblammps-dev) with the styles
#    registered; the few headers liblammps-dev lacks (fix_neigh_history.h, neigh_request.h,
#    fix_dummy.h) come from the source of exactly that LAMMPS version, extracted by
#    scripts/setup.sh into MUNSAT_LAMMPS_HEADERS;
#  * munsatplugin.so: a LAMMPS plugin (`plugin load`), for LAMMPS builds with the PLUGIN package:
#    built against MUNSAT_LAMMPS_SOURCE_DIR (a LAMMPS source tree, the one the cluster's LAMMPS
#    was built from), and as a compile check against the extracted headers of the system's version.
# Both use munsat's C API (capi/), so they need no munsat C++ headers and no C++ ABI match.
find_package(LAMMPS CONFIG QUIET)
find_package(MPI COMPONENTS CXX QUIET)
set(MUNSAT_LAMMPS_HEADERS "/var/cache/munsat/lammps-headers" CACHE PATH
    "LAMMPS source headers of the system's liblammps version (scripts/setup.sh extracts them)")
set(MUNSAT_LAMMPS_SOURCE_DIR "" CACHE PATH "A LAMMPS source tree with the PLUGIN package: builds munsatplugin.so for it")
set(MUNSAT_LAMMPS_SIZES "LAMMPS_SMALLBIG" CACHE STRING "The integer sizes of the target LAMMPS (LAMMPS_SMALLBIG, LAMMPS_BIGBIG, LAMMPS_SMALLSMALL)")

set(MUNSAT_LAMMPS_STYLE_SOURCES
  ${CMAKE_CURRENT_SOURCE_DIR}/pair_capillary_munsat.cpp ${CMAKE_CURRENT_SOURCE_DIR}/pair_gran_hooke_history_capillary_munsat.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/compute_capillary_munsat.cpp)

# neighbor->add_request() replaced neighbor->request() + NeighRequest flags in later LAMMPS versions
function(munsat_lammps_api target header_dir)
  if(EXISTS ${header_dir}/neighbor.h)
    file(STRINGS ${header_dir}/neighbor.h has_add_request REGEX "add_request")
    if(has_add_request)
      target_compile_definitions(${target} PRIVATE MUNSAT_LAMMPS_ADD_REQUEST)
    endif()
  endif()
endfunction()

set(MUNSAT_HAVE_LMP OFF)
if(NOT LAMMPS_FOUND OR NOT MPI_FOUND)
  message(STATUS "munsat: liblammps-dev or MPI not found: lmp_munsat is not built (scripts/setup.sh installs them)")
elseif(NOT EXISTS ${MUNSAT_LAMMPS_HEADERS}/fix_neigh_history.h)
  message(WARNING "munsat: ${MUNSAT_LAMMPS_HEADERS}/fix_neigh_history.h missing: lmp_munsat is not built "
                  "(scripts/setup.sh extracts the headers of the system's LAMMPS version)")
else()
  set(MUNSAT_HAVE_LMP ON)
  add_executable(lmp_munsat lmp_munsat.cpp register_styles.cpp ${MUNSAT_LAMMPS_STYLE_SOURCES})
  # the system's headers first; the extracted ones only supply what liblammps-dev lacks
  get_target_property(lammps_inc LAMMPS::lammps INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(lmp_munsat SYSTEM PRIVATE ${lammps_inc})
  target_include_directories(lmp_munsat SYSTEM PRIVATE ${MUNSAT_LAMMPS_HEADERS})
  target_include_directories(lmp_munsat PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(lmp_munsat PRIVATE LAMMPS::lammps munsat_capillary MPI::MPI_CXX)
  set_target_properties(lmp_munsat PROPERTIES CXX_STANDARD 17)
  target_compile_options(lmp_munsat PRIVATE -Wno-shadow -Wno-conversion -Wno-unused-parameter)
  munsat_lammps_api(lmp_munsat ${lammps_inc})
endif()

# munsatplugin.so for one LAMMPS source tree
function(munsat_lammps_plugin target src_dir)
  add_library(${target} MODULE ${CMAKE_CURRENT_SOURCE_DIR}/munsat_plugin.cpp ${MUNSAT_LAMMPS_STYLE_SOURCES})
  target_include_directories(${target} SYSTEM PRIVATE ${src_dir})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${target} PRIVATE ${MUNSAT_LAMMPS_SIZES})
  target_link_libraries(${target} PRIVATE munsat_capillary MPI::MPI_CXX)
  set_target_properties(${target} PROPERTIES PREFIX "" OUTPUT_NAME munsatplugin CXX_STANDARD 17)
  target_compile_options(${target} PRIVATE -Wno-shadow -Wno-conversion -Wno-unused-parameter)
  munsat_lammps_api(${target} ${src_dir})
endfunction()

if(MUNSAT_LAMMPS_SOURCE_DIR)
  if(NOT EXISTS ${MUNSAT_LAMMPS_SOURCE_DIR}/src/lammpsplugin.h)
    message(FATAL_ERROR "MUNSAT_LAMMPS_SOURCE_DIR = ${MUNSAT_LAMMPS_SOURCE_DIR}: no src/lammpsplugin.h "
                        "(a LAMMPS source tree, 2021 or later, with the PLUGIN package, is required)")
  endif()
  if(NOT MPI_FOUND)
    message(FATAL_ERROR "munsatplugin: MPI (C++) not found")
  endif()
  munsat_lammps_plugin(munsatplugin ${MUNSAT_LAMMPS_SOURCE_DIR}/src)
  install(TARGETS munsatplugin LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/munsat)
elseif(MPI_FOUND AND EXISTS ${MUNSAT_LAMMPS_HEADERS}/lammpsplugin.h)
  # compile check of the plugin against the source headers of the system's LAMMPS version
  # (Debian's lmp has no PLUGIN package, so it cannot load it)
  munsat_lammps_plugin(munsatplugin_check ${MUNSAT_LAMMPS_HEADERS})
  set_target_properties(munsatplugin_check PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/plugin_check)
endif()

if(MUNSAT_HAVE_LMP AND MUNSAT_BUILD_TESTS)
  add_subdirectory(tests)
endif()
