# Benchmarks print their figures; they are not part of scripts/test.
set(DUALBLOCK_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared models folder")
add_executable(bench_load load_model_bench.cpp)
target_link_libraries(bench_load PRIVATE dualblock_core)
target_compile_definitions(bench_load PRIVATE DUALBLOCK_SHARED_DIR="${DUALBLOCK_SHARED_DIR}")

add_executable(bench_frame frame_field_bench.cpp)
target_link_libraries(bench_frame PRIVATE dualblock_core)
target_compile_definitions(bench_frame PRIVATE DUALBLOCK_SHARED_DIR="${DUALBLOCK_SHARED_DIR}")

add_executable(bench_sheets sheet_bench.cpp)
target_link_libraries(bench_sheets PRIVATE dualblock_core)
target_compile_definitions(bench_sheets PRIVATE DUALBLOCK_SHARED_DIR="${DUALBLOCK_SHARED_DIR}")

add_executable(bench_export export_bench.cpp)
target_link_libraries(bench_export PRIVATE dualblock_core)

add_executable(bench_hex hex_mesh_bench.cpp)
target_link_libraries(bench_hex PRIVATE dualblock_core)
target_compile_definitions(bench_hex PRIVATE DUALBLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Table 21 of the paper on the MAMBO journals (tests/e2e/mambo); its smallest case is a smoke test.
add_executable(bench_table21 table21.cpp)
target_link_libraries(bench_table21 PRIVATE dualblock_core)
target_compile_definitions(bench_table21 PRIVATE DUALBLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(DUALBLOCK_BUILD_TESTS)
  add_test(NAME bench_table21_smoke COMMAND bench_table21 --smoke)
  set_tests_properties(bench_table21_smoke PROPERTIES TIMEOUT 120 LABELS integration)
endif()

# Validity check and block extraction on S7 with its blocking journal, 134k and 350k tets.
add_executable(bench_blocks blocks_bench.cpp)
target_link_libraries(bench_blocks PRIVATE dualblock_core)
target_compile_definitions(bench_blocks PRIVATE DUALBLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Singular graphs of the shared models at tau 1, 4, 16: lines, points, loops, spurious features.
add_executable(bench_singularities singularity_bench.cpp)
target_link_libraries(bench_singularities PRIVATE dualblock_core)
target_compile_definitions(bench_singularities PRIVATE DUALBLOCK_SHARED_DIR="${DUALBLOCK_SHARED_DIR}")

# report.html's hex mesh picture at 100k hexes (issue 22: <= 1 s).
add_executable(bench_report report_bench.cpp)
target_link_libraries(bench_report PRIVATE dualblock_core)

# `auto` over every shared model: blocked or not, sheets, blocks, min SJ, seconds (issue 18).
add_executable(bench_auto auto_bench.cpp)
target_link_libraries(bench_auto PRIVATE dualblock_core)
target_compile_definitions(bench_auto PRIVATE DUALBLOCK_SHARED_DIR="${DUALBLOCK_SHARED_DIR}"
                                              DUALBLOCK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
