# munsat_runtime: the DEM (engine, scene, stages, output); munsat-run: its CLI.
add_library(munsat_runtime STATIC engine.cpp neighbour_list.cpp near_pairs.cpp force_pass.cpp force_pass_dry.cpp
  force_pass_wet.cpp integrator.cpp simd_level.cpp scene.cpp runner.cpp stages.cpp output_columns.cpp vtk_output.cpp
  checkpoint.cpp packing.cpp cli.cpp omp_wait.cpp hdf5_series.cpp health_check.cpp wet_coupling.cpp scene_table.cpp)
# Public: Eigen (engine.hpp); the rest is used in the .cpp files only (munsat_tablegen: tables made
# for a scene, scene_table.cpp).
target_link_libraries(munsat_runtime PUBLIC munsat_common Eigen3::Eigen
  PRIVATE munsat_tablegen fmt::fmt tomlplusplus::tomlplusplus OpenMP::OpenMP_CXX CLI11::CLI11 ZLIB::ZLIB)
target_include_directories(munsat_runtime PUBLIC ${MUNSAT_SOURCE_ROOT})
# The hot loops: -O3 in Release (CMake's default Release flags are already -O3; kept explicit).
target_compile_options(munsat_runtime PRIVATE $<$<CONFIG:Release>:-O3> -fno-math-errno)

add_executable(munsat-run main.cpp)
target_link_libraries(munsat-run PRIVATE munsat_runtime)

# Only to measure the health check's cost (bench/faults/health_check_cost.sh): OFF builds without it.
option(MUNSAT_HEALTH_CHECK "Check the run's health after every step (runtime/health_check.hpp)" ON)
if(NOT MUNSAT_HEALTH_CHECK)
  target_compile_definitions(munsat_runtime PRIVATE MUNSAT_NO_HEALTH_CHECK)
endif()
