// libFuzzer target: the .msh count precheck alone, fast enough for millions of runs (scripts/fuzz);
// msh_loader runs it with gmsh's reader behind it.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dualblock/io/msh_precheck.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)dualblock::check_msh_counts(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.msh");
  return 0;
}
