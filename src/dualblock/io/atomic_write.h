#pragma once
#include <filesystem>
#include <string_view>

#include "dualblock/core/error.h"

namespace dualblock {

// Writes `content` to a temporary file beside `path`, flushes it, then renames it over `path`:
// a reader never sees a half-written file. Errors name the path.
Status write_file_atomically(const std::filesystem::path& path, std::string_view content);

// Appends `line` and a newline to `path` (created if missing) in one write, then fsyncs: once it
// returns Ok the line survives a crash. Errors name the path.
Status append_line_synced(const std::filesystem::path& path, std::string_view line);

}  // namespace dualblock
