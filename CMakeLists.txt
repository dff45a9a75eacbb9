cmake_minimum_required(VERSION 3.25)
project(dualblock VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(DUALBLOCK_BUILD_TESTS "Build the tests" ON)
option(DUALBLOCK_BUILD_BENCH "Build the benchmarks" ON)
option(DUALBLOCK_BUILD_PYTHON "Build the Python module (python/, pybind11)" ON)

# Debian packages only (scripts/setup installs them).
find_package(Threads REQUIRED)
find_package(TBB REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
# gmsh 4.8 ships neither a CMake config nor a .pc file.
find_path(GMSH_INCLUDE_DIR gmsh.h REQUIRED)
find_library(GMSH_LIBRARY gmsh REQUIRED)
add_library(gmsh::gmsh UNKNOWN IMPORTED)
set_target_properties(gmsh::gmsh PROPERTIES IMPORTED_LOCATION "${GMSH_LIBRARY}"
                                            INTERFACE_INCLUDE_DIRECTORIES "${GMSH_INCLUDE_DIR}")

add_subdirectory(src)
add_subdirectory(apps/server)
add_subdirectory(apps/cli)
if(DUALBLOCK_BUILD_PYTHON)
  # The core goes into a shared Python module.
  set_property(TARGET dualblock_core PROPERTY POSITION_INDEPENDENT_CODE ON)
endif()

if(DUALBLOCK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DUALBLOCK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# After tests/: the Python tests use DUALBLOCK_SHARED_DIR.
if(DUALBLOCK_BUILD_PYTHON)
  add_subdirectory(python)
endif()
