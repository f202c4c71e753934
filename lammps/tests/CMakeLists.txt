# GoogleTest programs running lmp_munsat (under mpirun for the MPI tests) on small inputs.
include(GoogleTest)
find_program(MUNSAT_MPIEXEC NAMES mpirun mpiexec REQUIRED)
foreach(name test_lammps_pair test_lammps_mpi test_lammps_dense)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE munsat_capillary munsat_tablegen GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${MUNSAT_SOURCE_ROOT})
  target_compile_definitions(${name} PRIVATE
    MUNSAT_SOURCE_DIR="${MUNSAT_SOURCE_ROOT}" MUNSAT_BINARY_DIR="${CMAKE_BINARY_DIR}"
    MUNSAT_LMP="$<TARGET_FILE:lmp_munsat>" MUNSAT_TABLEGEN="$<TARGET_FILE:munsat-tablegen>"
    MUNSAT_MPIEXEC="${MUNSAT_MPIEXEC}")
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60)
endforeach()
