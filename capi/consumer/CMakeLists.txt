# A separate project using the installed munsat library as a user would (the README's C example).
cmake_minimum_required(VERSION 3.20)
project(munsat_consumer LANGUAGES C)
find_package(munsat 0.1 REQUIRED)
add_executable(bridge_example bridge_example.c)
target_link_libraries(bridge_example PRIVATE munsat::capillary)
