// libFuzzer target: a .msh as `load` reads it: the count precheck, gmsh's reader, the tet mesh
// build and its checks (scripts/fuzz). gmsh needs a file: each input is written to one.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <unistd.h>

#include "dualblock/io/load_model.h"

namespace {
std::filesystem::path g_file;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  g_file = std::filesystem::temp_directory_path() / ("dualblock-fuzz-" + std::to_string(::getpid()) + ".msh");
  std::atexit([] {
    std::error_code ec;
    std::filesystem::remove(g_file, ec);
  });
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (FILE* f = std::fopen(g_file.c_str(), "wb")) {
    std::fwrite(data, 1, size, f);
    std::fclose(f);
  }
  dualblock::LoadOptions options;
  (void)dualblock::load_model(g_file, options);
  return 0;
}
