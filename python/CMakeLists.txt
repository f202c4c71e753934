# The Python module munsat (pybind11): the package folder ${CMAKE_CURRENT_BINARY_DIR}/munsat holds
# the compiled core (_core*.so) next to copies of python/munsat/*.py, so that
#   PYTHONPATH=<build>/python /usr/bin/python3 -c "import munsat"
# works from a build folder; scripts/install_python.sh puts that folder on the system's path.
set(PYBIND11_FINDPYTHON ON)
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python interpreter the module is built for")
endif()
find_package(pybind11 2.6 CONFIG REQUIRED)

file(GLOB MUNSAT_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
pybind11_add_module(munsat_python MODULE ${MUNSAT_PYTHON_SOURCES})
set(MUNSAT_PYTHON_PACKAGE_DIR ${CMAKE_CURRENT_BINARY_DIR}/munsat)
set_target_properties(munsat_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY ${MUNSAT_PYTHON_PACKAGE_DIR})
target_link_libraries(munsat_python PRIVATE munsat_tablegen munsat_common OpenMP::OpenMP_CXX fmt::fmt)
if(TARGET munsat_runtime)
  target_link_libraries(munsat_python PRIVATE munsat_runtime)
endif()

file(GLOB MUNSAT_PYTHON_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/munsat/*.py)
foreach(f ${MUNSAT_PYTHON_FILES})
  get_filename_component(name ${f} NAME)
  configure_file(${f} ${MUNSAT_PYTHON_PACKAGE_DIR}/${name} COPYONLY)
endforeach()

# The pytest suite (python/tests), run by ctest with the build's module and programs.
if(MUNSAT_BUILD_TESTS)
  add_test(NAME python_pytest
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/tests)
  set_tests_properties(python_pytest PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};MUNSAT_BUILD_DIR=${CMAKE_BINARY_DIR};MUNSAT_SOURCE_DIR=${MUNSAT_SOURCE_ROOT};OMP_WAIT_POLICY=passive"
    TIMEOUT 600)
endif()
