# The Python module `dualblock` (pybind11 from Debian): build/<preset>/python/dualblock, importable
# with PYTHONPATH=build/<preset>/python (scripts/dualblock python sets it). Built for Debian's
# interpreter, which has python3-numpy and python3-vtk9, unless Python_EXECUTABLE says otherwise.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the module is built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(DUALBLOCK_PYTHON_DIR ${PROJECT_BINARY_DIR}/python)
pybind11_add_module(dualblock_python MODULE dualblock_module.cpp)
target_link_libraries(dualblock_python PRIVATE dualblock_core)
set_target_properties(dualblock_python PROPERTIES OUTPUT_NAME _core
                      LIBRARY_OUTPUT_DIRECTORY ${DUALBLOCK_PYTHON_DIR}/dualblock)
configure_file(dualblock/__init__.py ${DUALBLOCK_PYTHON_DIR}/dualblock/__init__.py COPYONLY)

if(DUALBLOCK_BUILD_TESTS)
  file(GLOB PYTHON_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test ${PYTHON_TESTS})
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python_${name} COMMAND ${Python_EXECUTABLE} -m unittest -v ${name}
             WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/tests)
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 600 LABELS integration ENVIRONMENT
      "PYTHONPATH=${DUALBLOCK_PYTHON_DIR};DUALBLOCK_SHARED_DIR=${DUALBLOCK_SHARED_DIR};DUALBLOCK_TEST_DATA_DIR=${PROJECT_SOURCE_DIR}/tests/data;DUALBLOCK_SOURCE_DIR=${PROJECT_SOURCE_DIR};DUALBLOCK_CLI=$<TARGET_FILE:dualblock>;PYTHONDONTWRITEBYTECODE=1")
  endforeach()
endif()
