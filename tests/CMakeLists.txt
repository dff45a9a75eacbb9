find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per stage folder under unit/.
set(DUALBLOCK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared models folder")
file(GLOB STAGE_DIRS LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/unit/*)
foreach(dir ${STAGE_DIRS})
  file(GLOB STAGE_SOURCES CONFIGURE_DEPENDS ${dir}/*_test.cpp)
  if(STAGE_SOURCES)
    get_filename_component(stage ${dir} NAME)
    add_executable(test_${stage} ${STAGE_SOURCES})
    target_link_libraries(test_${stage} PRIVATE dualblock_core GTest::gtest_main GTest::gmock)
    target_include_directories(test_${stage} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_compile_definitions(test_${stage} PRIVATE
      DUALBLOCK_SHARED_DIR="${DUALBLOCK_SHARED_DIR}"
      DUALBLOCK_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
      DUALBLOCK_CLI="$<TARGET_FILE:dualblock>")
    add_dependencies(test_${stage} dualblock)
    gtest_discover_tests(test_${stage} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()
# The server's API tests also link the server; the browser tests run under node.
if(TARGET test_server)
  target_link_libraries(test_server PRIVATE dualblock_server)
endif()
add_subdirectory(e2e/browser)

# A short libFuzzer run of each target (scripts/fuzz, clang from scripts/setup): on by default;
# it builds six sanitized binaries (~3 min on 2 cores) and runs each for 30 s.
find_program(DUALBLOCK_CLANGXX clang++)
if(DUALBLOCK_CLANGXX)
  set(fuzz_default ON)
else()
  set(fuzz_default OFF)
endif()
option(DUALBLOCK_FUZZ_TESTS "Run each libFuzzer target for 30 s in ctest (needs clang++)" ${fuzz_default})
if(DUALBLOCK_FUZZ_TESTS)
  add_test(NAME fuzz_short COMMAND ${PROJECT_SOURCE_DIR}/scripts/fuzz --scratch -max_total_time=30)
  set_tests_properties(fuzz_short PROPERTIES TIMEOUT 1200 ENVIRONMENT "CLANGXX=${DUALBLOCK_CLANGXX}")
endif()

# Includes against the stage table of docs/design.md.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME check_layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers)
