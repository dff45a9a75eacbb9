#pragma once
// The journal: JSON lines, one command per line (docs/journal.md). Blank lines and lines
// starting with '#' are skipped. Paths are relative to the journal's folder.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "dualblock/core/error.h"

namespace dualblock {

struct JournalEntry {
  std::size_t line = 0;  // 1-based line in the file
  nlohmann::json command;
};

// Checks one command against the vocabulary: a known "cmd", only known fields, right types.
// The message names the command and the field.
Status validate_command(const nlohmann::json& command);

// Limits of the numbers in commands (docs/journal.md): counts beyond them are refused with a message
// before anything runs, so that no count overflows and no command runs for hours.
inline constexpr std::int64_t kMaxFrameIterations = 100'000;
inline constexpr std::int64_t kMaxHexCells = 1'000;       // cells per block edge

// JSON nested deeper than this is refused before it is parsed (a deep document would overflow the
// stack of whoever copies it); commands are 3 deep. Errors (input): "... nested deeper than N levels".
inline constexpr std::size_t kMaxJsonDepth = 32;
Status check_json_depth(std::string_view text, std::size_t max_depth = kMaxJsonDepth);

// One line: nullopt for a blank or comment line, else the validated command (errors without position).
Expected<std::optional<nlohmann::json>> parse_journal_line(const std::string& line);

// Parses the text (not the commands' meaning beyond validate_command). Errors: "FILE:LINE: ...".
// A last line without its newline that does not parse is what a write cut short leaves (a crash, a
// full disk): with `torn_line`, it is skipped and its number stored there (0 when there is none);
// without, it is an error like any other.
Expected<std::vector<JournalEntry>> parse_journal(const std::string& text, const std::string& file_name,
                                                  std::size_t* torn_line = nullptr);
Expected<std::vector<JournalEntry>> read_journal(const std::filesystem::path& path, std::size_t* torn_line = nullptr);

// Whether line `number` (1-based) of `text`, which failed to parse, is a torn last line as above.
bool is_torn_last_line(const std::string& text, std::size_t number);


}  // namespace dualblock
