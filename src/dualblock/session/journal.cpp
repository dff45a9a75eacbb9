#include "dualblock/session/journal.h"

#include "dualblock/io/gmsh_loader.h"
#include "dualblock/io/text_scanner.h"

#include <map>
#include <sstream>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace dualblock {

namespace {

enum class FieldType { string, positive_integer, nonnegative_integer, positive_number, number, boolean, vec3, id_list };

struct FieldSpec {
  FieldType type;
  bool required;
  std::vector<std::string> choices = {};  // allowed values of a string field (empty: any)
  std::int64_t max = 0;                   // largest value of an integer field (0: no limit but int64)
};

const std::map<std::string, std::map<std::string, FieldSpec>>& vocabulary() {
  static const std::map<std::string, std::map<std::string, FieldSpec>> commands = {
      {"load",
       {{"path", {FieldType::string, true}},
        {"tets", {FieldType::positive_integer, false, {}, static_cast<std::int64_t>(kMaxTets)}},
        {"size", {FieldType::positive_number, false}},
        {"feature_angle", {FieldType::positive_number, false}},
        {"smooth_angle", {FieldType::positive_number, false}},
        {"trust_geo", {FieldType::boolean, false}},
        {"optimise", {FieldType::string, false, {"gmsh", "extra", "none"}}},
        {"heal", {FieldType::boolean, false}},
        {"thin_walls", {FieldType::boolean, false}},
        {"angles", {FieldType::string, false, {"mesh", "cad"}}}}},
      {"frame",
       {{"source", {FieldType::string, false, {"generate", "file"}}},
        {"iterations", {FieldType::positive_integer, false, {}, kMaxFrameIterations}},
        {"tolerance", {FieldType::positive_number, false}},
        {"tau", {FieldType::positive_number, false}},
        {"weights", {FieldType::string, false, {"uniform", "cotan"}}}}},
      {"sheet", {{"at", {FieldType::vec3, true}}, {"dir", {FieldType::vec3, true}}, {"snap", {FieldType::positive_number, false}}}},
      {"scan",
       {{"at", {FieldType::vec3, true}}, {"dir", {FieldType::vec3, true}}, {"range", {FieldType::positive_number, true}},
        {"step", {FieldType::positive_number, false}}}},
      {"plane_sheet", {{"at", {FieldType::vec3, true}}, {"normal", {FieldType::vec3, true}}}},
      {"boundary_sheet",
       {{"at", {FieldType::vec3, true}}, {"surfaces", {FieldType::id_list, false}}, {"offset", {FieldType::positive_number, false}},
        {"follow_smooth", {FieldType::boolean, false}}}},
      {"remove_sheet", {{"id", {FieldType::positive_integer, true}}}},
      {"check", {{"relax_3_5", {FieldType::boolean, false}}}},
      {"blocks", {}},
      {"hex",
       {{"size", {FieldType::positive_number, false}},
        {"cells", {FieldType::positive_integer, false, {}, kMaxHexCells}},
        {"smooth", {FieldType::boolean, false}},
        {"optimise", {FieldType::boolean, false}}}},
      {"export", {{"path", {FieldType::string, true}}}},
      {"suggest", {{"try", {FieldType::boolean, false}}}},
      {"auto", {{"time_limit", {FieldType::positive_number, false}}}},
      {"undo", {}},
      {"redo", {}},
  };
  return commands;
}

const char* type_name(FieldType t) {
  switch (t) {
    case FieldType::string: return "a string";
    case FieldType::positive_integer: return "a positive integer";
    case FieldType::nonnegative_integer: return "a non-negative integer";
    case FieldType::positive_number: return "a positive number";
    case FieldType::number: return "a number";
    case FieldType::boolean: return "true or false";
    case FieldType::vec3: return "three numbers [x, y, z]";
    case FieldType::id_list: return "a list of non-negative integers [i, j, ...]";
  }
  return "?";
}

// An integer that fits in int64 (an unsigned one above it does not).
bool is_int64(const nlohmann::json& v) {
  return v.is_number_integer() && (!v.is_number_unsigned() || v.get<std::uint64_t>() <= static_cast<std::uint64_t>(INT64_MAX));
}

bool has_type(const nlohmann::json& v, FieldType t) {
  switch (t) {
    case FieldType::string: return v.is_string();
    case FieldType::positive_integer: return is_int64(v) && v.get<std::int64_t>() > 0;
    case FieldType::nonnegative_integer: return is_int64(v) && v.get<std::int64_t>() >= 0;
    case FieldType::positive_number: return v.is_number() && v.get<double>() > 0 && std::isfinite(v.get<double>());
    case FieldType::number: return v.is_number() && std::isfinite(v.get<double>());
    case FieldType::boolean: return v.is_boolean();
    case FieldType::vec3:
      return v.is_array() && v.size() == 3 &&
             std::all_of(v.begin(), v.end(), [](const nlohmann::json& x) { return x.is_number() && std::isfinite(x.get<double>()); });
    case FieldType::id_list:
      return v.is_array() && std::all_of(v.begin(), v.end(), [](const nlohmann::json& x) {
               return is_int64(x) && x.get<std::int64_t>() >= 0 && x.get<std::int64_t>() <= kInvalidIndex - 1;
             });
  }
  return false;
}

}  // namespace

Status validate_command(const nlohmann::json& command) {
  if (!command.is_object()) return input_error("a command must be a JSON object like {\"cmd\":\"load\",...}");
  auto cmd = command.find("cmd");
  if (cmd == command.end() || !cmd->is_string()) return input_error("the command has no \"cmd\" string field");
  const auto& vocab = vocabulary();
  auto spec = vocab.find(cmd->get<std::string>());
  if (spec == vocab.end()) {
    std::string known;
    for (const auto& [name, fields] : vocab) known += (known.empty() ? "" : ", ") + name;
    return input_error(fmt::format("unknown command '{}' (known: {})", cmd->get<std::string>(), known));
  }
  for (const auto& [key, value] : command.items()) {
    if (key == "cmd") continue;
    auto field = spec->second.find(key);
    if (field == spec->second.end()) {
      std::string known;
      for (const auto& [name, f] : spec->second) known += (known.empty() ? "" : ", ") + name;
      return input_error(fmt::format("'{}': unknown field '{}' (fields: {})", spec->first, key, known));
    }
    const bool integer = field->second.type == FieldType::positive_integer ||
                         field->second.type == FieldType::nonnegative_integer;
    if (integer && value.is_number_unsigned() && !is_int64(value))
      return input_error(fmt::format("'{}': field '{}' is out of range, got {} (the largest is {})", spec->first, key,
                                     value.dump(), field->second.max > 0 ? field->second.max : INT64_MAX));
    if (!has_type(value, field->second.type))
      return input_error(fmt::format("'{}': field '{}' must be {}, got {}", spec->first, key,
                                     type_name(field->second.type), value.dump()));
    if (field->second.max > 0 && value.get<std::int64_t>() > field->second.max)
      return input_error(fmt::format("'{}': field '{}' must be at most {}, got {}", spec->first, key, field->second.max,
                                     value.dump()));
    const auto& choices = field->second.choices;
    if (!choices.empty() && std::find(choices.begin(), choices.end(), value.get<std::string>()) == choices.end())
      return input_error(fmt::format("'{}': field '{}' must be one of {}, got {}", spec->first, key,
                                     fmt::join(choices, ", "), value.dump()));
  }
  for (const auto& [name, field] : spec->second)
    if (field.required && !command.contains(name))
      return input_error(fmt::format("'{}': missing field '{}'", spec->first, name));
  if (spec->first == "load" && command.contains("tets") && command.contains("size"))
    return input_error("'load': give either 'tets' or 'size', not both");
  return Ok{};
}

Status check_json_depth(std::string_view text, std::size_t max_depth) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth) return input_error(fmt::format("the JSON is nested deeper than {} levels", max_depth));
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return Ok{};
}

Expected<std::optional<nlohmann::json>> parse_journal_line(const std::string& line) {
  const auto first = line.find_first_not_of(" \t\r");
  if (first == std::string::npos || line[first] == '#') return std::optional<nlohmann::json>{};
  if (auto ok = check_json_depth(line); !ok) return ok.error();
  nlohmann::json command = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
  if (command.is_discarded()) return input_error("not valid JSON: " + shown(std::string_view(line).substr(first, 80)));
  if (auto ok = validate_command(command); !ok) return ok.error();
  return std::optional<nlohmann::json>(std::move(command));
}

bool is_torn_last_line(const std::string& text, std::size_t number) {
  if (text.empty() || text.back() == '\n') return false;
  const std::size_t lines = static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) + 1;
  return number == lines;
}

Expected<std::vector<JournalEntry>> parse_journal(const std::string& text, const std::string& file_name,
                                                  std::size_t* torn_line) {
  std::vector<JournalEntry> entries;
  if (torn_line) *torn_line = 0;
  std::istringstream in(text);
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    auto command = parse_journal_line(line);
    if (!command && torn_line && is_torn_last_line(text, number)) {
      *torn_line = number;
      break;
    }
    if (!command) return input_error(fmt::format("{}:{}: {}", file_name, number, command.error().message));
    if (*command) entries.push_back({number, std::move(**command)});
  }
  return entries;
}

Expected<std::vector<JournalEntry>> read_journal(const std::filesystem::path& path, std::size_t* torn_line) {
  auto text = read_text_file(path);
  if (!text) return text.error();
  return parse_journal(*text, path.string(), torn_line);
}

}  // namespace dualblock
