# The scaling benchmark's phase timer (bench/scale/README.md).
if(TARGET munsat_runtime)
  add_executable(phase_times phase_times.cpp)
  target_link_libraries(phase_times PRIVATE munsat_runtime OpenMP::OpenMP_CXX)
endif()
