# Browser tests: node's test runner, playwright-core from web/node_modules, Debian's Chromium.
# Skipped (with a message) where node, the npm packages or the browser are missing.
find_program(NODE_EXECUTABLE node)
set(BROWSER_TESTS_OK TRUE)
foreach(need ${PROJECT_SOURCE_DIR}/web/node_modules/playwright-core /usr/bin/chromium)
  if(NOT EXISTS ${need})
    set(BROWSER_TESTS_OK FALSE)
    message(STATUS "browser tests off: ${need} is missing (scripts/setup installs it)")
  endif()
endforeach()
if(NODE_EXECUTABLE AND BROWSER_TESTS_OK AND TARGET dualblock_web)
  file(GLOB BROWSER_TEST_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.test.mjs)
  foreach(file ${BROWSER_TEST_FILES})
    get_filename_component(name ${file} NAME_WE)
    add_test(NAME browser_${name} COMMAND ${NODE_EXECUTABLE} --test ${file})
    set_tests_properties(browser_${name} PROPERTIES TIMEOUT 300 LABELS browser
      ENVIRONMENT "DUALBLOCK_CLI=$<TARGET_FILE:dualblock>;DUALBLOCK_WEB_DIR=${CMAKE_BINARY_DIR}/web")
  endforeach()
endif()
