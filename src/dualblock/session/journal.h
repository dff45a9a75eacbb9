#pragma once
// The journal: JSON lines, one command per line (docs/journal.md). Blank lines and lines
// starting with '#' are skipped. Paths are relative to the journal's folder.
#include <filesystem>
#include <optional>
#include <string>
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

// One line: nullopt for a blank or comment line, else the validated command (errors without position).
Expected<std::optional<nlohmann::json>> parse_journal_line(const std::string& line);

// Parses the text (not the commands' meaning beyond validate_command). Errors: "FILE:LINE: ...".
Expected<std::vector<JournalEntry>> parse_journal(const std::string& text, const std::string& file_name);
Expected<std::vector<JournalEntry>> read_journal(const std::filesystem::path& path);


}  // namespace dualblock
