# One GoogleTest executable per tests/test_*.cpp; each links every munsat library that exists.
include(GoogleTest)
file(GLOB MUNSAT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
set(MUNSAT_TEST_LIBS munsat_common munsat_tablegen)
if(TARGET munsat_runtime)
  list(APPEND MUNSAT_TEST_LIBS munsat_runtime)
endif()
foreach(src ${MUNSAT_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ${MUNSAT_TEST_LIBS} fmt::fmt OpenMP::OpenMP_CXX GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    MUNSAT_SOURCE_DIR="${MUNSAT_SOURCE_ROOT}" MUNSAT_BINARY_DIR="${CMAKE_BINARY_DIR}")
  # Tables made for wet scenes (material.table = "auto") go to a cache in the build tree.
  # Passive OpenMP waiting: the suite checks results (bitwise the same at any wait policy), not
  # speed, and spinning threads starve each other when the machine is busy (on 2 cores under a
  # load of 13, a 2-thread run took 5.5 s passive, 31.6 s with libgomp's default spinning).
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "OMP_WAIT_POLICY=passive;MUNSAT_TABLE_CACHE=${CMAKE_BINARY_DIR}/test_cache/scene_tables")
endforeach()
