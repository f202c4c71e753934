# Two-sphere impacts with the Hertz-Mindlin law (compared with LIGGGHTS by oblique_impact.py).
if(TARGET munsat_runtime)
  add_executable(two_sphere_impact two_sphere_impact.cpp)
  target_link_libraries(two_sphere_impact PRIVATE munsat_runtime)
endif()
