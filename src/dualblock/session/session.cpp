#include "dualblock/session/session.h"

#include <sstream>

#include <fmt/format.h>

#include "dualblock/session/journal.h"
#include "dualblock/session/report.h"

namespace dualblock {

Session::Session(SessionOptions options) : options_(std::move(options)) {}

Status Session::execute(const nlohmann::json& command, const std::filesystem::path& base_dir) {
  if (auto ok = validate_command(command); !ok) return ok;
  const std::string cmd = command.at("cmd").get<std::string>();
  if (cmd == "load") return load(command, base_dir);
  return internal_error("command '" + cmd + "' is validated but not implemented");
}

Status Session::load(const nlohmann::json& command, const std::filesystem::path& base_dir) {
  std::filesystem::path path = command.at("path").get<std::string>();
  if (path.is_relative()) path = base_dir / path;
  LoadOptions options = options_.load;
  if (command.contains("tets")) {
    options.target_tets = command.at("tets").get<std::size_t>();
    options.size.reset();
  }
  if (command.contains("size")) {
    options.size = command.at("size").get<double>();
    options.target_tets.reset();
  }
  if (command.contains("feature_angle")) options.feature_angle_deg = command.at("feature_angle").get<double>();
  auto model = load_model(path, options, options_.callbacks);
  if (!model) return model.error();
  model_ = std::make_shared<const Model>(std::move(*model));
  return Ok{};
}

nlohmann::json Session::report() const {
  nlohmann::json r = nlohmann::json::object();
  if (model_) r = model_report(*model_);
  return r;
}

JournalRunResult run_journal(Session& session, const std::filesystem::path& journal) {
  JournalRunResult result;
  auto text = read_text_file(journal, "a journal");
  if (!text) {
    result.status = text.error();
    return result;
  }
  const std::filesystem::path base = journal.parent_path().empty() ? std::filesystem::path(".") : journal.parent_path();
  std::istringstream in(*text);
  std::string line;
  std::size_t number = 0;
  // Line by line: commands before a bad line run and their results stay.
  while (std::getline(in, line)) {
    ++number;
    auto command = parse_journal_line(line);
    Status ok = Ok{};
    if (!command) ok = command.error();
    else if (*command) ok = session.execute(**command, base);
    else continue;
    if (!ok) {
      result.failed_line = number;
      Error error = ok.error();
      error.message = fmt::format("{}:{}: {}", journal.string(), number, error.message);
      result.status = error;
      return result;
    }
    ++result.commands_run;
  }
  return result;
}

}  // namespace dualblock
