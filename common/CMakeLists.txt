# munsat_common: what tablegen and runtime share (table schema, scaling, errors, lookup).
file(GLOB MUNSAT_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(munsat_common STATIC ${MUNSAT_COMMON_SOURCES})
target_include_directories(munsat_common PUBLIC ${MUNSAT_SOURCE_ROOT})
target_compile_definitions(munsat_common PUBLIC MUNSAT_VERSION="${PROJECT_VERSION}")
target_link_libraries(munsat_common PUBLIC
  Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus
  ${HDF5_CXX_LIBRARIES} ${HDF5_C_LIBRARIES} OpenMP::OpenMP_CXX ZLIB::ZLIB)
target_include_directories(munsat_common SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
