// libFuzzer target: the MEDIT reader on any bytes (scripts/fuzz).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "dualblock/io/medit_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)dualblock::parse_medit_text(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.mesh");
  return 0;
}
