# munsat_tablegen: Laplace-Young bridge solver (CVODES), families, table generation.
# The executable is main.cpp plus the cli_*.cpp files (one per group of subcommands).
file(GLOB MUNSAT_TABLEGEN_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB MUNSAT_TABLEGEN_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli_*.cpp)
list(REMOVE_ITEM MUNSAT_TABLEGEN_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp ${MUNSAT_TABLEGEN_CLI_SOURCES})
add_library(munsat_tablegen STATIC ${MUNSAT_TABLEGEN_SOURCES})
# SUNDIALS, OpenMP, toml++ and fmt are used in the .cpp files only.
target_link_libraries(munsat_tablegen PUBLIC munsat_common
  PRIVATE SUNDIALS::cvodes_shared SUNDIALS::nvecserial_shared OpenMP::OpenMP_CXX tomlplusplus::tomlplusplus fmt::fmt)

add_executable(munsat-tablegen main.cpp ${MUNSAT_TABLEGEN_CLI_SOURCES})
target_link_libraries(munsat-tablegen PRIVATE munsat_tablegen CLI11::CLI11 fmt::fmt)
