# time_solver: munsat's side of the solver benchmark (bench/solver/bench_solver.py runs it).
add_executable(time_solver time_solver.cpp)
target_link_libraries(time_solver PRIVATE munsat_tablegen)
