// libFuzzer target: the journal parser and the command validator on any bytes (scripts/fuzz).
#include <cstddef>
#include <cstdint>
#include <string>

#include "dualblock/session/journal.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::size_t torn = 0;
  (void)dualblock::parse_journal(text, "fuzz.jsonl", &torn);
  (void)dualblock::parse_journal(text, "fuzz.jsonl");
  return 0;
}
