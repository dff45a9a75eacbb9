# The HTTP server of `dualblock serve` (a library: the CLI and the tests link it).
find_package(PkgConfig REQUIRED)
# Debian's cpp-httplib is compiled: its defines (OpenSSL, zlib, brotli) must match the library's.
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)

add_library(dualblock_server STATIC api.cpp buffers.cpp server.cpp)
target_include_directories(dualblock_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(dualblock_server PUBLIC dualblock_core PkgConfig::HTTPLIB PRIVATE Threads::Threads)
target_compile_options(dualblock_server PRIVATE -Wall -Wextra)

# The browser UI: vite builds web/ into the build tree when its sources change (node_modules come
# from `npm ci` in scripts/setup). Without them the server still runs, with the API only.
set(DUALBLOCK_WEB_OUT ${CMAKE_BINARY_DIR}/web)
target_compile_definitions(dualblock_server PRIVATE
  DUALBLOCK_WEB_BUILD_DIR="${DUALBLOCK_WEB_OUT}"
  DUALBLOCK_WEB_SOURCE_DIST="${PROJECT_SOURCE_DIR}/web/dist")
set(WEB_SRC ${PROJECT_SOURCE_DIR}/web)
find_program(NPM_EXECUTABLE npm)
if(NPM_EXECUTABLE AND EXISTS ${WEB_SRC}/node_modules/vite)
  file(GLOB_RECURSE WEB_SOURCES CONFIGURE_DEPENDS ${WEB_SRC}/src/* ${WEB_SRC}/public/*)
  add_custom_command(
    OUTPUT ${DUALBLOCK_WEB_OUT}/index.html
    COMMAND ${NPM_EXECUTABLE} exec --offline -- vite build --logLevel warn --outDir ${DUALBLOCK_WEB_OUT} --emptyOutDir
    WORKING_DIRECTORY ${WEB_SRC}
    DEPENDS ${WEB_SOURCES} ${WEB_SRC}/index.html ${WEB_SRC}/vite.config.js ${WEB_SRC}/package-lock.json
    COMMENT "Building the browser UI (vite)")
  add_custom_target(dualblock_web ALL DEPENDS ${DUALBLOCK_WEB_OUT}/index.html)
else()
  message(STATUS "web/node_modules missing: the browser UI is not built (run scripts/setup)")
endif()

# What scripts/fuzz links its clang-built targets against (the library as built here, and its
# dependencies), one path per line.
file(GENERATE OUTPUT ${CMAKE_BINARY_DIR}/fuzz/link_libraries.txt CONTENT
"$<TARGET_FILE:dualblock_core>
$<TARGET_LINKER_FILE:TBB::tbb>
$<TARGET_LINKER_FILE:fmt::fmt>
${GMSH_LIBRARY}
${CHOLMOD_LIBRARY}
${CGNS_LIBRARY}
${EXODUS_LIBRARY}
$<JOIN:${HTTPLIB_LINK_LIBRARIES},
>
")
