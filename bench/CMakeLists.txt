# Benchmarks (not tests). Each subdirectory with a CMakeLists.txt is one benchmark family.
file(GLOB MUNSAT_BENCH_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${MUNSAT_BENCH_DIRS})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
