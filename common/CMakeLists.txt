# munsat_common: what tablegen and runtime share (table schema, scaling, errors, lookup).
file(GLOB MUNSAT_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(munsat_common STATIC ${MUNSAT_COMMON_SOURCES})
target_include_directories(munsat_common PUBLIC ${MUNSAT_SOURCE_ROOT})
target_compile_definitions(munsat_common PUBLIC MUNSAT_VERSION="${PROJECT_VERSION}")
# Public: what its headers include (nlohmann_json in bridge_properties.hpp, hdf5.h in table_hdf5.hpp).
target_link_libraries(munsat_common PUBLIC nlohmann_json::nlohmann_json ${HDF5_C_LIBRARIES}
  PRIVATE fmt::fmt ZLIB::ZLIB)
target_include_directories(munsat_common SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
