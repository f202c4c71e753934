cmake_minimum_required(VERSION 3.20)
project(munsat VERSION 0.2.0 LANGUAGES C CXX)  # C: FindHDF5 needs it

# Release by default: the solver and the DEM are numerics; a Debug build is opt-in.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(MUNSAT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(MUNSAT_BUILD_BENCH "Build the Google Benchmark programs in bench/" ON)
option(MUNSAT_NATIVE "Compile for the build machine's CPU (-march=native)" OFF)
option(MUNSAT_BUILD_PYTHON "Build the Python module munsat (python/, pybind11)" ON)

# Every dependency is a Debian package installed by scripts/setup.sh; nothing is fetched.
find_package(SUNDIALS 6 REQUIRED COMPONENTS cvodes)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ZLIB REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(MUNSAT_NATIVE)
  add_compile_options(-march=native)
endif()
if(MUNSAT_BUILD_PYTHON)
  # The libraries also go into the Python extension (a shared object): position-independent
  # code, without ELF symbol interposition so that calls inside them are still inlined.
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  add_compile_options(-fno-semantic-interposition)
endif()

# Sources include each other as "common/...", "tablegen/...", "runtime/...".
set(MUNSAT_SOURCE_ROOT ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(common)
add_subdirectory(tablegen)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/runtime/CMakeLists.txt)
  add_subdirectory(runtime)
endif()

if(MUNSAT_BUILD_TESTS)
  enable_testing()
endif()
if(MUNSAT_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(MUNSAT_BUILD_TESTS)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

# The installable capillary library (C API) and the LAMMPS styles built on it.
add_subdirectory(capi)
option(MUNSAT_BUILD_LAMMPS "Build lmp_munsat and the LAMMPS styles (needs Debian's liblammps-dev)" ON)
if(MUNSAT_BUILD_LAMMPS)
  add_subdirectory(lammps)
endif()

if(MUNSAT_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
