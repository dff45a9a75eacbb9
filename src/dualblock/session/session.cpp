#include "dualblock/session/session.h"

#include <algorithm>
#include <chrono>
#include <sstream>

#include <fmt/format.h>

#include "dualblock/io/text_scanner.h"
#include "dualblock/session/journal.h"
#include "dualblock/session/report.h"

namespace dualblock {

Session::Session(SessionOptions options) : options_(std::move(options)) {}

Status Session::execute(const nlohmann::json& command, const std::filesystem::path& base_dir) {
  if (auto ok = validate_command(command); !ok) return ok;
  const std::string cmd = command.at("cmd").get<std::string>();
  if (cmd == "load") return load(command, base_dir);
  if (cmd == "frame") return frame(command);
  if (cmd == "sheet") return add_sheet(command, false);
  if (cmd == "boundary_sheet") return add_sheet(command, true);
  if (cmd == "remove_sheet") return remove_sheet(command);
  if (cmd == "check") return run_check(command);
  if (cmd == "blocks") return run_blocks();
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
  sheets_.clear();
  check_.reset();
  blocks_.reset();
  locator_.reset();
  projector_.reset();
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
  sheets_.clear();
  check_.reset();
  blocks_.reset();
  return Ok{};
}

namespace {
Vec3 vec3_of(const nlohmann::json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }
std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p[0], p[1], p[2]); }
}  // namespace

const TetLocator& Session::locator() {
  if (!locator_) locator_ = std::make_shared<TetLocator>(model_->mesh);
  return *locator_;
}

const BoundaryProjector& Session::projector() {
  if (!projector_) projector_ = std::make_shared<BoundaryProjector>(model_->mesh, model_->geometry);
  return *projector_;
}

Status Session::add_sheet(const nlohmann::json& command, bool boundary) {
  const char* name = boundary ? "boundary_sheet" : "sheet";
  if (!model_) return input_error(fmt::format("'{}': no model is loaded (run 'load' first)", name));
  if (!frames_) return input_error(fmt::format("'{}': no frame field (run 'frame' first)", name));
  const Vec3 at = vec3_of(command.at("at"));
  Expected<DualSheet> sheet = input_error("");
  if (boundary) {
    const BoundaryProjectionResult nearest = projector().project_on_boundary(at);
    if (!nearest.face.valid()) return input_error("'boundary_sheet': the model has no boundary faces");
    sheet = trace_boundary_sheet(model_->mesh, model_->geometry, frames_->field, frames_->singularities, nearest.face,
                                 options_.sheet);
  } else {
    const Vec3 dir = vec3_of(command.at("dir"));
    if (!(norm(dir) > 0)) return input_error("'sheet': 'dir' must not be the zero vector");
    if (!locator().inside(at))
      return input_error(fmt::format("'sheet': the point {} is outside the part", point_text(at)));
    // Through the picked point itself (not its tet's centre): the journal's points are the sheet's.
    sheet = trace_sheet(model_->mesh, frames_->field, frames_->singularities, locator(), at, dir, options_.sheet);
  }
  if (!sheet) return Error{sheet.error().kind, fmt::format("'{}' at {}: {}", name, point_text(at), sheet.error().message)};
  sheets_.push_back({next_sheet_id_++, std::make_shared<const DualSheet>(std::move(*sheet))});
  check_.reset();
  blocks_.reset();
  return Ok{};
}

Status Session::remove_sheet(const nlohmann::json& command) {
  const auto id = command.at("id").get<std::uint32_t>();
  auto it = std::find_if(sheets_.begin(), sheets_.end(), [&](const SessionSheet& s) { return s.id == id; });
  if (it == sheets_.end()) {
    std::string ids;
    for (const auto& s : sheets_) ids += (ids.empty() ? "" : ", ") + std::to_string(s.id);
    return input_error(fmt::format("'remove_sheet': there is no sheet {} (sheets: {})", id, ids.empty() ? "none" : ids));
  }
  sheets_.erase(it);
  check_.reset();
  blocks_.reset();
  return Ok{};
}

std::vector<SheetRef> Session::sheet_refs() const {
  std::vector<SheetRef> refs;
  for (const auto& s : sheets_) refs.push_back({s.id, s.sheet.get()});
  return refs;
}

Status Session::run_check(const nlohmann::json& command) {
  if (!frames_) return input_error("'check': no frame field (run 'frame' first)");
  const auto start = std::chrono::steady_clock::now();
  auto stage = std::make_shared<CheckStage>();
  const auto refs = sheet_refs();
  stage->dual = build_dual_structure(model_->mesh, model_->geometry, frames_->singularities, refs);
  ValidityOptions options;
  options.relax_3_5_lines = command.value("relax_3_5", false);
  stage->validity = check_validity(model_->mesh, model_->geometry, frames_->singularities, refs, stage->dual, options);
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  check_ = std::move(stage);
  blocks_.reset();
  return Ok{};
}

Status Session::run_blocks() {
  if (!frames_) return input_error("'blocks': no frame field (run 'frame' first)");
  if (!check_) {
    if (auto ok = run_check(nlohmann::json::object()); !ok) return ok;
  }
  if (!check_->validity.valid) {
    const auto& first = check_->validity.violations.front();
    return input_error(fmt::format("'blocks': the dual structure is invalid ({} violation{}; first, rule {}: {})",
                                   check_->validity.violations.size(), check_->validity.violations.size() > 1 ? "s" : "",
                                   first.rule, first.message));
  }
  const auto start = std::chrono::steady_clock::now();
  auto blocks = extract_blocks(model_->mesh, model_->geometry, projector(), sheet_refs(), check_->dual);
  if (!blocks) return blocks.error();
  auto stage = std::make_shared<BlockStage>();
  stage->blocks = std::move(*blocks);
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  blocks_ = std::move(stage);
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
  if (model_ && frames_) r["sheets"] = sheets_report(sheets_);
  if (check_) {
    r["validity"] = validity_report(*check_);
    r["timings_s"]["check"] = check_->seconds;
  }
  if (blocks_) {
    r["blocks"] = blocks_report(blocks_->blocks);
    r["timings_s"]["blocks"] = blocks_->seconds;
  }
  return r;
}

JournalRunResult run_journal(Session& session, const std::filesystem::path& journal) {
  JournalRunResult result;
  auto text = read_text_file(journal);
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
