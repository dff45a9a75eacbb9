#include "dualblock/session/session.h"

#include <chrono>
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
  if (cmd == "frame") return frame(command);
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
  frames_.reset();
  return Ok{};
}

Status Session::frame(const nlohmann::json& command) {
  if (!model_) return input_error("'frame': no model is loaded (run 'load' first)");
  const auto start = std::chrono::steady_clock::now();
  const std::string source = command.value("source", std::string("generate"));
  auto stage = std::make_shared<FrameStage>();
  if (source == "file") {
    if (!model_->frame_axes)
      return input_error(fmt::format("'frame': source 'file' but {} carries no frames (a GMDS .vtk with "
                                     "FF_X_POS/FF_Y_POS/FF_Z_POS vectors does)",
                                     model_->info.path));
    auto field = frame_field_from_axes(*model_->frame_axes, &stage->max_file_deviation_deg);
    if (!field) return input_error(model_->info.path + ": " + field.error().message);
    stage->field = std::move(*field);
    stage->metrics = measure_frame_field(model_->mesh, model_->geometry, stage->field);
  } else {
    FrameFieldOptions options = options_.frame;
    if (command.contains("iterations")) options.max_iterations = command.at("iterations").get<int>();
    if (command.contains("tolerance")) options.tolerance = command.at("tolerance").get<double>();
    if (command.contains("tau")) options.tau_factor = command.at("tau").get<double>();
    if (command.contains("weights"))
      options.weights = command.at("weights").get<std::string>() == "cotan" ? EdgeWeights::cotan : EdgeWeights::uniform;
    auto result = generate_frame_field(model_->mesh, model_->geometry, options, options_.callbacks);
    if (!result) return result.error();
    stage->field = std::move(result->field);
    stage->metrics = result->metrics;
  }
  stage->singularities = detect_singularities(model_->mesh, stage->field);
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  frames_ = std::move(stage);
  return Ok{};
}

nlohmann::json Session::report() const {
  nlohmann::json r = nlohmann::json::object();
  if (model_) r = model_report(*model_);
  if (frames_) {
    const auto stage_report = frame_report(*frames_);
    for (const auto& [key, value] : stage_report.items()) r[key] = value;
    r["timings_s"]["frame"] = frames_->seconds;
  }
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
