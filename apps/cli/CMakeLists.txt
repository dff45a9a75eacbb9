add_executable(dualblock main.cpp)
target_link_libraries(dualblock PRIVATE dualblock_core dualblock_server CLI11::CLI11)
target_compile_options(dualblock PRIVATE -Wall -Wextra)
