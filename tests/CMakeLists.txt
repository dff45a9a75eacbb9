find_package(GTest REQUIRED)
include(GoogleTest)

# One test binary per folder: unit/<stage>/ (hand-built fixtures, seconds: `ctest -L unit`) and
# integration/<area>/ (the CLI, the server, whole pipelines and the shared models: `ctest -L integration`).
set(DUALBLOCK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared models folder")
function(dualblock_test_binaries kind)
  file(GLOB dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/${kind}/*)
  foreach(dir ${dirs})
    file(GLOB sources CONFIGURE_DEPENDS ${dir}/*_test.cpp)
    if(sources)
      get_filename_component(name ${dir} NAME)
      add_executable(test_${name} ${sources})
      target_link_libraries(test_${name} PRIVATE dualblock_core GTest::gtest_main GTest::gmock)
      target_include_directories(test_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
      target_compile_definitions(test_${name} PRIVATE
        DUALBLOCK_SHARED_DIR="${DUALBLOCK_SHARED_DIR}"
        DUALBLOCK_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
        DUALBLOCK_CLI="$<TARGET_FILE:dualblock>")
      add_dependencies(test_${name} dualblock)
      gtest_discover_tests(test_${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${kind})
    endif()
  endforeach()
endfunction()
dualblock_test_binaries(unit)
dualblock_test_binaries(integration)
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
  set_tests_properties(fuzz_short PROPERTIES TIMEOUT 1200 LABELS integration ENVIRONMENT "CLANGXX=${DUALBLOCK_CLANGXX}")
endif()

# Includes against the stage table of docs/design.md.
find_package(Python3 COMPONENTS Interpreter REQUIRED)
add_test(NAME check_layers COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/scripts/check_layers)
set_tests_properties(check_layers PROPERTIES LABELS unit)
