# One library for the core; a folder per pipeline stage under dualblock/.
file(GLOB_RECURSE DUALBLOCK_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dualblock/*.cpp)
add_library(dualblock_core STATIC ${DUALBLOCK_CORE_SOURCES})
target_include_directories(dualblock_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(dualblock_core PUBLIC TBB::tbb nlohmann_json::nlohmann_json fmt::fmt Eigen3::Eigen
                                      PRIVATE gmsh::gmsh Threads::Threads)
target_compile_options(dualblock_core PRIVATE -Wall -Wextra)
# CHOLMOD (SuiteSparse, through Eigen/CholmodSupport) for the frame field's sparse solves.
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
target_include_directories(dualblock_core PRIVATE ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(dualblock_core PRIVATE ${CHOLMOD_LIBRARY})

# The embedded default model, compiled into the library so `dualblock demo` needs no file.
file(READ ${PROJECT_SOURCE_DIR}/data/demo/part.geo DUALBLOCK_DEMO_GEO)
file(READ ${PROJECT_SOURCE_DIR}/data/demo/demo.jsonl DUALBLOCK_DEMO_JOURNAL)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/data/demo/part.geo
             ${PROJECT_SOURCE_DIR}/data/demo/demo.jsonl)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/dualblock/session/demo_model.h.in
               ${CMAKE_CURRENT_BINARY_DIR}/dualblock/session/demo_model.h @ONLY)
target_compile_definitions(dualblock_core PUBLIC DUALBLOCK_VERSION="${PROJECT_VERSION}")
# libcgns (HDF5 backend) for the CGNS hex mesh export.
find_library(CGNS_LIBRARY cgns REQUIRED)
find_path(CGNS_INCLUDE_DIR cgnslib.h REQUIRED)
target_include_directories(dualblock_core PRIVATE ${CGNS_INCLUDE_DIR})
target_link_libraries(dualblock_core PRIVATE ${CGNS_LIBRARY})
# libexodusii (netCDF) for the Exodus II hex mesh export; Debian ships neither a CMake config nor a .pc.
find_library(EXODUS_LIBRARY NAMES exoIIv2c exodus REQUIRED)
find_path(EXODUS_INCLUDE_DIR exodusII.h REQUIRED)
target_include_directories(dualblock_core PUBLIC ${EXODUS_INCLUDE_DIR})
target_link_libraries(dualblock_core PUBLIC ${EXODUS_LIBRARY})
