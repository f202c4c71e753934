# libmunsat_capillary: the table lookup of common/ as an installable shared library with the C
# interface munsat/capillary.h (find_package(munsat) -> munsat::capillary; pkg-config munsat).
# The common/ sources are compiled a second time here, position-independent, so the static
# munsat_common that munsat-run links keeps its flags.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

file(GLOB MUNSAT_CAPI_COMMON_SOURCES CONFIGURE_DEPENDS ${MUNSAT_SOURCE_ROOT}/common/*.cpp)
add_library(munsat_capillary SHARED capillary.cpp ${MUNSAT_CAPI_COMMON_SOURCES})
add_library(munsat::capillary ALIAS munsat_capillary)
set_target_properties(munsat_capillary PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  VERSION ${PROJECT_VERSION} SOVERSION 1
  EXPORT_NAME capillary
  LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
target_include_directories(munsat_capillary
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${MUNSAT_SOURCE_ROOT})
target_include_directories(munsat_capillary SYSTEM PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(munsat_capillary PRIVATE MUNSAT_VERSION="${PROJECT_VERSION}")
target_link_libraries(munsat_capillary PRIVATE Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus ${HDF5_CXX_LIBRARIES} ${HDF5_C_LIBRARIES})
# only the munsat_* C functions are exported, under the version node of the API
target_link_options(munsat_capillary PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map"
  "LINKER:--no-undefined")

install(TARGETS munsat_capillary EXPORT munsatTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES munsat/capillary.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/munsat)
install(EXPORT munsatTargets NAMESPACE munsat:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/munsat)
configure_package_config_file(munsatConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/munsatConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/munsat)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/munsatConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/munsatConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/munsatConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/munsat)
file(RELATIVE_PATH MUNSAT_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
configure_file(munsat.pc.in ${CMAKE_CURRENT_BINARY_DIR}/munsat.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/munsat.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

if(MUNSAT_BUILD_TESTS)
  # The README's C example, taken from the README itself, built against the INSTALLED library
  # by a separate CMake project (find_package(munsat)) and by pkg-config, then run on a table.
  add_test(NAME capi_installed_consumer
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer.sh
            ${CMAKE_BINARY_DIR} ${MUNSAT_SOURCE_ROOT} $<TARGET_FILE:munsat-tablegen>)
  set_tests_properties(capi_installed_consumer PROPERTIES TIMEOUT 300)
endif()
