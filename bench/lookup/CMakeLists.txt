# Table lookup: speed (Google Benchmark) and accuracy against the direct solve.
add_executable(bench_lookup bench_lookup.cpp)
target_link_libraries(bench_lookup PRIVATE munsat_tablegen benchmark::benchmark)
add_executable(lookup_accuracy lookup_accuracy.cpp closed_forms.hpp)
target_link_libraries(lookup_accuracy PRIVATE munsat_tablegen OpenMP::OpenMP_CXX)
add_executable(tensor_accuracy tensor_accuracy.cpp)
target_link_libraries(tensor_accuracy PRIVATE munsat_tablegen OpenMP::OpenMP_CXX)
add_executable(certificate_check certificate_check.cpp)
target_link_libraries(certificate_check PRIVATE munsat_tablegen OpenMP::OpenMP_CXX)
