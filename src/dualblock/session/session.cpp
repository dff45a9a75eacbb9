#include "dualblock/session/session.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include <fmt/format.h>

#include "dualblock/assist/trace_command.h"
#include "dualblock/hex/block_angles.h"
#include "dualblock/hex/hex_volume.h"
#include "dualblock/io/atomic_write.h"
#include "dualblock/io/export_hex_mesh.h"
#include "dualblock/io/vtk_writer.h"
#include "dualblock/io/text_scanner.h"
#include "dualblock/session/journal.h"
#include "dualblock/session/report.h"

namespace dualblock {

Session::Session(SessionOptions options) : options_(std::move(options)) {}

namespace {

bool same_sheets(const std::vector<SessionSheet>& a, const std::vector<SessionSheet>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i].id != b[i].id || a[i].sheet != b[i].sheet) return false;
  return true;
}

// Stages are immutable and shared: the same pointers are the same state.
bool same_state(const SessionState& a, const SessionState& b) {
  return a.model == b.model && a.frames == b.frames && same_sheets(a.sheets, b.sheets) &&
         a.next_sheet_id == b.next_sheet_id && a.scans == b.scans && a.check == b.check && a.blocks == b.blocks &&
         a.hex == b.hex && a.auto_run == b.auto_run;
}

// What undoing the command that led to `after` does, in the words of the UI's Undo button.
std::string step_label(const std::string& cmd, const nlohmann::json& command, const SessionState& after) {
  if (cmd == "sheet" || cmd == "boundary_sheet" || cmd == "plane_sheet") {
    const char* kind = cmd == "sheet" ? "sheet" : cmd == "boundary_sheet" ? "boundary sheet" : "plane sheet";
    return after.sheets.empty() ? kind : fmt::format("{} #{}", kind, after.sheets.back().id);
  }
  if (cmd == "remove_sheet") return fmt::format("remove sheet #{}", command.at("id").get<std::uint64_t>());
  if (cmd == "load") return "load " + std::filesystem::path(command.at("path").get<std::string>()).filename().string();
  if (cmd == "frame") return "frame field";
  if (cmd == "hex") return "hex mesh";
  if (cmd == "auto") return "auto blocking";
  return cmd;  // check, blocks
}

}  // namespace

Status Session::execute(const nlohmann::json& command, const std::filesystem::path& base_dir) {
  if (auto ok = validate_command(command); !ok) return ok;
  const std::string cmd = command.at("cmd").get<std::string>();
  if (cmd == "undo" || cmd == "redo") {
    auto& from = cmd == "undo" ? undo_ : redo_;
    auto& to = cmd == "undo" ? redo_ : undo_;
    if (from.empty())
      return input_error(cmd == "undo" && dropped_undo_
                             ? fmt::format("'undo': there is nothing more to undo (the last {} states are kept)",
                                           options_.undo_depth)
                             : fmt::format("'{}': there is nothing to {}", cmd, cmd));
    if (auto ok = append_to_journal_file(command); !ok) return ok;
    const std::uint32_t next_sheet_id = state_.next_sheet_id;
    to.push_back({std::move(state_), from.back().step});
    state_ = std::move(from.back().state);
    from.pop_back();
    // Sheet ids are never reused: a script holding one from before the undo must not reach another sheet.
    state_.next_sheet_id = std::max(state_.next_sheet_id, next_sheet_id);
    journal_.push_back(command);
    changed_ = true;
    return Ok{};
  }
  // Commands work on the live state; on failure the snapshot is put back, so nothing changes.
  SessionState before = state_;
  Status ok = Ok{};
  try {
    ok = dispatch(cmd, command, base_dir);
  } catch (...) {
    state_ = std::move(before);  // a callback that throws (a cancel) changes nothing either
    throw;
  }
  if (ok) ok = append_to_journal_file(command);
  if (!ok) {
    state_ = std::move(before);
    return ok;
  }
  changed_ = !same_state(before, state_);
  // Nothing changed (a check of the same sheets): no step to undo, and what could be redone stays.
  if (cmd != "export" && cmd != "scan" && cmd != "suggest" && changed_) {
    undo_.push_back({std::move(before), {step_label(cmd, command, state_), command}});
    redo_.clear();
    if (undo_.size() > std::max<std::size_t>(options_.undo_depth, 1)) {
      undo_.erase(undo_.begin());
      dropped_undo_ = true;
    }
  }
  journal_.push_back(command);
  return Ok{};
}

std::vector<HistoryStep> Session::undo_history() const {
  std::vector<HistoryStep> steps;
  for (const Snapshot& s : undo_) steps.push_back(s.step);
  return steps;
}

std::vector<HistoryStep> Session::redo_history() const {
  std::vector<HistoryStep> steps;
  for (auto it = redo_.rbegin(); it != redo_.rend(); ++it) steps.push_back(it->step);
  return steps;
}

Status Session::dispatch(const std::string& cmd, const nlohmann::json& command, const std::filesystem::path& base_dir) {
  if (cmd == "load") return load(command, base_dir);
  if (cmd == "frame") return frame(command);
  if (cmd == "sheet" || cmd == "boundary_sheet" || cmd == "plane_sheet") return add_sheet(command);
  if (cmd == "remove_sheet") return remove_sheet(command);
  if (cmd == "scan") return run_scan(command);
  if (cmd == "check") return run_check(command);
  if (cmd == "blocks") return run_blocks();
  if (cmd == "hex") return run_hex(command);
  if (cmd == "export") return run_export(command, base_dir);
  if (cmd == "suggest") return run_suggest(command);
  if (cmd == "auto") return run_auto(command);
  return internal_error("command '" + cmd + "' is validated but not implemented");
}

Status Session::append_to_journal_file(const nlohmann::json& command) {
  if (!options_.journal_path) return Ok{};
  return append_line_synced(*options_.journal_path, command.dump());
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
  if (options_.load_tets) {
    options.target_tets = *options_.load_tets;
    options.size.reset();
  } else if (options_.load_tets_scale) {
    const double scale = *options_.load_tets_scale;
    // Tets go as size^-3, so a size scales by scale^(-1/3).
    if (options.size) *options.size /= std::cbrt(scale);
    else options.target_tets = static_cast<std::size_t>(std::llround(
             scale * static_cast<double>(options.target_tets.value_or(options.default_target_tets))));
  }
  if (command.contains("trust_geo")) {
    options.trust_geo = command.at("trust_geo").get<bool>();
    if (options.trust_geo && !options_.commands_may_trust_geo && !options_.load.trust_geo)
      return input_error("'load': 'trust_geo' is refused: pass --trust-geo to let the models a journal names run commands");
  }
  if (command.contains("heal")) options.heal = command.at("heal").get<bool>();
  if (command.contains("thin_walls")) options.refine_thin_walls = command.at("thin_walls").get<bool>();
  if (command.contains("angles")) options.features.exact_angles = command.at("angles").get<std::string>() != "mesh";
  if (command.contains("optimise")) {
    const std::string o = command.at("optimise").get<std::string>();
    options.optimise = o == "none" ? TetOptimiser::none : o == "extra" ? TetOptimiser::extra : TetOptimiser::gmsh;
  }
  if (command.contains("feature_angle")) options.feature_angle_deg = command.at("feature_angle").get<double>();
  if (command.contains("smooth_angle")) {
    const double angle = command.at("smooth_angle").get<double>();
    if (!(angle < 180)) return input_error(fmt::format("'load': 'smooth_angle' must be below 180 degrees, got {}", angle));
    options.features.smooth_angle_deg = angle;
  }
  auto model = load_model(path, options, options_.callbacks);
  if (!model) return model.error();
  state_.model = std::make_shared<const Model>(std::move(*model));
  state_.frames.reset();
  state_.sheets.clear();
  state_.scans.clear();
  state_.check.reset();
  state_.blocks.reset();
  state_.hex.reset();
  state_.suggest.reset();
  state_.auto_run.reset();
  return Ok{};
}

Status Session::frame(const nlohmann::json& command) {
  if (!state_.model) return input_error("'frame': no model is loaded (run 'load' first)");
  const auto start = std::chrono::steady_clock::now();
  const std::string source = command.value("source", std::string("generate"));
  auto stage = std::make_shared<FrameStage>();
  if (source == "file") {
    if (!state_.model->frame_axes)
      return input_error(fmt::format("'frame': source 'file' but {} carries no frames (a GMDS .vtk with "
                                     "FF_X_POS/FF_Y_POS/FF_Z_POS vectors does)",
                                     state_.model->info.path));
    auto field = frame_field_from_axes(*state_.model->frame_axes, &stage->max_file_deviation_deg);
    if (!field) return input_error(state_.model->info.path + ": " + field.error().message);
    stage->field = std::move(*field);
    stage->metrics = measure_frame_field(state_.model->mesh, state_.model->geometry, stage->field);
  } else {
    FrameFieldOptions options = options_.frame;
    if (command.contains("iterations")) options.max_iterations = command.at("iterations").get<int>();
    if (command.contains("tolerance")) options.tolerance = command.at("tolerance").get<double>();
    if (command.contains("tau")) options.tau_factor = command.at("tau").get<double>();
    if (command.contains("weights"))
      options.weights = command.at("weights").get<std::string>() == "cotan" ? EdgeWeights::cotan : EdgeWeights::uniform;
    stage->tau = options.tau_factor;
    auto result = generate_frame_field(state_.model->mesh, state_.model->geometry, options, options_.callbacks);
    if (!result) return result.error();
    stage->field = std::move(result->field);
    stage->metrics = result->metrics;
  }
  stage->singularities = detect_singularities(state_.model->mesh, stage->field);
  state_.frames = stage;
  state_.scans.clear();
  state_.suggest.reset();
  state_.auto_run.reset();
  if (auto ok = retrace_sheets(*stage); !ok) return ok;
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state_.check.reset();
  state_.blocks.reset();
  state_.hex.reset();
  return Ok{};
}

namespace {
Vec3 vec3_of(const nlohmann::json& v) { return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()}; }
std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p[0], p[1], p[2]); }
}  // namespace

// The sheets belong to the picks, not to the field: a new field traces each again from its command,
// keeping its id. One that cannot be traced at all fails the frame command (nothing changes); one
// that now stops is kept, reported in frame.retraced and told through the callbacks.
Status Session::retrace_sheets(FrameStage& stage) {
  stage.retraced.clear();
  std::vector<SessionSheet> traced;
  std::vector<std::string> warnings;
  for (std::size_t i = 0; i < state_.sheets.size(); ++i) {
    const SessionSheet& old = state_.sheets[i];
    options_.callbacks.report_progress("frame: sheets", static_cast<double>(i) / static_cast<double>(state_.sheets.size()));
    auto sheet = trace(old.command);
    if (!sheet)
      return Error{sheet.error().kind,
                   fmt::format("'frame': sheet {} cannot be traced on the new field, so the field is not taken "
                               "(nothing changed): {}; remove the sheet first ('remove_sheet', id {}) to take the field",
                               old.id, sheet.error().message, old.id)};
    RetracedSheet r{old.id, old.sheet->status, sheet->status, old.sheet->tets().size(), sheet->tets().size()};
    if (r.status == SheetStatus::stopped && r.was == SheetStatus::closed)
      warnings.push_back(fmt::format("'frame': sheet {} ({}) now stops on the new field ({} tets, {} before): {}", old.id,
                                     old.command.value("cmd", std::string("sheet")), r.tets, r.tets_before,
                                     sheet->stops.empty() ? std::string("?") : sheet->stops.front().message));
    for (const std::string& w : sheet->warnings) warnings.push_back(fmt::format("sheet {}: {}", old.id, w));
    stage.retraced.push_back(r);
    traced.push_back({old.id, old.command, std::make_shared<const DualSheet>(std::move(*sheet))});
  }
  if (!state_.sheets.empty()) options_.callbacks.report_progress("frame: sheets", 1);
  state_.sheets = std::move(traced);
  for (const std::string& w : warnings) options_.callbacks.message(LogLevel::warning, w);
  return Ok{};
}

const TetLocator& Session::locator() {
  if (searches_model_ != state_.model.get()) {
    locator_.reset();
    projector_.reset();
    searches_model_ = state_.model.get();
  }
  if (!locator_) locator_ = std::make_shared<TetLocator>(state_.model->mesh);
  return *locator_;
}

const BoundaryProjector& Session::projector() {
  if (searches_model_ != state_.model.get()) {
    locator_.reset();
    projector_.reset();
    searches_model_ = state_.model.get();
  }
  if (!projector_) projector_ = std::make_shared<BoundaryProjector>(state_.model->mesh, state_.model->geometry);
  return *projector_;
}

Expected<DualSheet> Session::trace(const nlohmann::json& command) {
  const std::string cmd = command.at("cmd").get<std::string>();
  if (!state_.model) return input_error(fmt::format("'{}': no model is loaded (run 'load' first)", cmd));
  if (!state_.frames) return input_error(fmt::format("'{}': no frame field (run 'frame' first)", cmd));
  return trace_sheet_command(command, tracer());
}

SheetTracer Session::tracer() {
  return SheetTracer{state_.model->mesh, state_.model->geometry, state_.frames->field, state_.frames->singularities,
                     locator(), projector(), options_.sheet};
}

Expected<std::shared_ptr<const DualSheet>> Session::preview_sheet(const nlohmann::json& command) {
  if (auto ok = validate_command(command); !ok) return ok.error();
  const std::string cmd = command.at("cmd").get<std::string>();
  if (cmd != "sheet" && cmd != "boundary_sheet" && cmd != "plane_sheet")
    return input_error(fmt::format("a preview traces a 'sheet', 'boundary_sheet' or 'plane_sheet' command, not '{}'", cmd));
  auto sheet = trace(command);
  if (!sheet) return sheet.error();
  auto shared = std::make_shared<const DualSheet>(std::move(*sheet));
  preview_ = Preview{command, shared, state_.frames};
  return std::shared_ptr<const DualSheet>(shared);
}

Status Session::add_sheet(const nlohmann::json& command) {
  const std::string cmd = command.at("cmd").get<std::string>();
  // The sheet just previewed for this command on this field: tracing is deterministic, so it is the
  // sheet a new trace would give.
  if (preview_ && preview_->command == command && preview_->frames == state_.frames && state_.frames) {
    state_.sheets.push_back({state_.next_sheet_id++, command, preview_->sheet});
    preview_.reset();
  } else {
    options_.callbacks.report_progress(cmd, -1);
    auto sheet = trace(command);
    if (!sheet) return sheet.error();
    state_.sheets.push_back({state_.next_sheet_id++, command, std::make_shared<const DualSheet>(std::move(*sheet))});
    options_.callbacks.report_progress(cmd, 1);
  }
  for (const std::string& w : state_.sheets.back().sheet->warnings)
    options_.callbacks.message(LogLevel::warning, fmt::format("sheet {}: {}", state_.sheets.back().id, w));
  state_.check.reset();
  state_.blocks.reset();
  state_.hex.reset();
  return Ok{};
}

Status Session::remove_sheet(const nlohmann::json& command) {
  const auto id = command.at("id").get<std::uint64_t>();  // all 64 bits: 2^32 + 1 is no sheet 1
  auto it = std::find_if(state_.sheets.begin(), state_.sheets.end(), [&](const SessionSheet& s) { return s.id == id; });
  if (it == state_.sheets.end()) {
    std::string ids;
    for (const auto& s : state_.sheets) ids += (ids.empty() ? "" : ", ") + std::to_string(s.id);
    return input_error(fmt::format("'remove_sheet': there is no sheet {} (sheets: {})", id, ids.empty() ? "none" : ids));
  }
  state_.sheets.erase(it);
  state_.check.reset();
  state_.blocks.reset();
  state_.hex.reset();
  return Ok{};
}

// A report, not a sheet: the pick traced at offsets along its axis (scan_sheet), kept for the report
// until the field changes.
Status Session::run_scan(const nlohmann::json& command) {
  if (!state_.model) return input_error("'scan': no model is loaded (run 'load' first)");
  if (!state_.frames) return input_error("'scan': no frame field (run 'frame' first)");
  const Vec3 at = vec3_of(command.at("at")), dir = vec3_of(command.at("dir"));
  if (!(norm(dir) > 0)) return input_error("'scan': 'dir' must not be the zero vector");
  if (!near_the_part(state_.model->mesh, at) || !locator().inside(at))
    return input_error(fmt::format("'scan': the point {} is outside the part", point_text(at)));
  ScanOptions scan;
  scan.range = command.at("range").get<double>();
  scan.step = command.value("step", 0.0);
  options_.callbacks.report_progress("scan", -1);
  const auto start = std::chrono::steady_clock::now();
  auto result = scan_sheet(state_.model->mesh, state_.frames->field, state_.frames->singularities, locator(), at, dir,
                           scan, options_.sheet);
  if (!result) return Error{result.error().kind, fmt::format("'scan' at {}: {}", point_text(at), result.error().message)};
  auto stage = std::make_shared<ScanStage>();
  stage->command = command;
  stage->scan = std::move(*result);
  stage->range = scan.range;
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state_.scans.push_back(std::move(stage));
  options_.callbacks.report_progress("scan", 1);
  return Ok{};
}

std::vector<SheetRef> Session::sheet_refs() const {
  std::vector<SheetRef> refs;
  for (const auto& s : state_.sheets) refs.push_back({s.id, s.sheet.get()});
  return refs;
}

Status Session::run_check(const nlohmann::json& command) {
  if (!state_.model) return input_error("'check': no model is loaded (run 'load' first)");
  if (!state_.frames) return input_error("'check': no frame field (run 'frame' first)");
  const bool relax = command.value("relax_3_5", false);
  // The check of these sheets with this option is there (any change of sheets, field or model drops
  // it): keep it, and the blocks and hex mesh built on it.
  if (state_.check && state_.check->relax_3_5 == relax) return Ok{};
  options_.callbacks.report_progress("check", -1);
  const auto start = std::chrono::steady_clock::now();
  auto stage = std::make_shared<CheckStage>();
  const auto refs = sheet_refs();
  stage->dual = build_dual_structure(state_.model->mesh, state_.model->geometry, state_.frames->singularities, refs);
  ValidityOptions options;
  options.relax_3_5_lines = relax;
  stage->relax_3_5 = relax;
  stage->validity = check_validity(state_.model->mesh, state_.model->geometry, state_.frames->singularities, refs, stage->dual, options);
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state_.check = std::move(stage);
  options_.callbacks.report_progress("check", 1);
  state_.blocks.reset();
  state_.hex.reset();
  return Ok{};
}

Status Session::run_blocks() {
  if (!state_.model) return input_error("'blocks': no model is loaded (run 'load' first)");
  if (!state_.frames) return input_error("'blocks': no frame field (run 'frame' first)");
  if (state_.blocks) return Ok{};  // the blocks of this check are there
  if (!state_.check) {
    if (auto ok = run_check(nlohmann::json::object()); !ok) return ok;
  }
  if (!state_.check->validity.valid) {
    const auto& first = state_.check->validity.violations.front();
    return input_error(fmt::format("'blocks': the dual structure is invalid ({} violation{}; first, rule {}: {})",
                                   state_.check->validity.violations.size(), state_.check->validity.violations.size() > 1 ? "s" : "",
                                   first.rule, first.message));
  }
  const auto start = std::chrono::steady_clock::now();
  options_.callbacks.report_progress("blocks", -1);
  auto blocks = extract_blocks(state_.model->mesh, state_.model->geometry, projector(), state_.check->dual,
                               state_.check->validity.topology, &locator());
  if (!blocks) return blocks.error();
  auto stage = std::make_shared<BlockStage>();
  stage->blocks = std::move(*blocks);
  for (const BlockAngleProblem& problem : find_flat_block_angles(stage->blocks)) stage->angle_problems.push_back(problem.message);
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state_.blocks = std::move(stage);
  state_.hex.reset();
  options_.callbacks.report_progress("blocks", 1);
  return Ok{};
}

Status Session::run_hex(const nlohmann::json& command) {
  if (!state_.model) return input_error("'hex': no model is loaded (run 'load' first)");
  if (!state_.blocks) {
    if (!state_.frames) return input_error("'hex': no frame field (run 'frame' first)");
    if (auto ok = run_blocks(); !ok) return ok;
  }
  HexMeshOptions options;
  if (command.contains("size") && command.contains("cells"))
    return input_error("'hex': give 'size' or 'cells', not both");
  if (command.contains("size")) {
    // At most about kMaxHexCells cells along a block edge, as for 'cells'.
    const auto b = state_.model->mesh.bounding_box();
    const double smallest = std::hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]) / kMaxHexCells;
    options.size = command.at("size").get<double>();
    if (!(*options.size >= smallest))
      return input_error(fmt::format("'hex': size {:g} is below the limit {:g} (the part's diagonal / {}: at most {} "
                                     "cells along a block edge)",
                                     *options.size, smallest, kMaxHexCells, kMaxHexCells));
  }
  if (command.contains("cells")) options.cells = command.at("cells").get<std::uint32_t>();
  options.smooth = command.value("smooth", true);
  options.optimise = command.value("optimise", true);
  // The hex mesh of these blocks with these options is there.
  if (state_.hex && state_.hex->options.size == options.size && state_.hex->options.cells == options.cells &&
      state_.hex->options.smooth == options.smooth && state_.hex->options.optimise == options.optimise)
    return Ok{};
  HexMeshPasses passes;
  const auto start = std::chrono::steady_clock::now();
  auto mesh = generate_hex_mesh(state_.model->mesh, state_.model->geometry, projector(), state_.blocks->blocks, options,
                                options_.callbacks, &passes);
  if (!mesh) return Error{mesh.error().kind, "'hex': " + mesh.error().message};
  auto stage = std::make_shared<HexStage>();
  stage->mesh = std::move(*mesh);
  stage->quality = measure_hex_quality(stage->mesh, &projector());
  stage->volume = hex_mesh_volume(stage->mesh);
  stage->covered_volume = hex_mesh_volume_to_facets(stage->mesh, projector());
  for (std::size_t t = 0; t < state_.model->mesh.num_tets(); ++t) stage->part_volume += state_.model->mesh.tet_volume(TetId(t));
  stage->options = options;
  stage->passes = passes;
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state_.hex = std::move(stage);
  return Ok{};
}

Status Session::run_export(const nlohmann::json& command, const std::filesystem::path& base_dir) const {
  std::filesystem::path path = command.at("path").get<std::string>();
  if (path.is_relative()) path = base_dir / path;
  // Folders are the user's to make (`run --out` makes the one it names): say which one is missing.
  if (const std::filesystem::path folder = path.parent_path(); !folder.empty()) {
    std::error_code ec;
    if (!std::filesystem::is_directory(folder, ec))
      return input_error(fmt::format("'export' {}: the folder {} does not exist (create it, or export into the "
                                     "`run --out` folder, which is created first)",
                                     path.string(), folder.string()));
  }
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  // Legacy VTK: what the dual and block stages hold (zones, blocks, sheets).
  if (ext == ".vtk") {
    const std::string stem = path.stem().string();
    if (stem.find("zones") != std::string::npos) {
      if (!state_.check) return input_error("'export' " + path.string() + ": no dual zones (run 'check' first)");
      return write_zones_vtk(path, state_.model->mesh, state_.check->dual);
    }
    if (stem.find("blocks") != std::string::npos) {
      if (!state_.blocks) return input_error("'export' " + path.string() + ": no blocks (run 'blocks' first)");
      return write_blocks_vtk(path, state_.blocks->blocks);
    }
    if (stem.find("sheets") != std::string::npos) {
      std::vector<SheetSurfaceRef> all;
      for (const auto& s : state_.sheets) all.push_back({s.id, s.sheet.get()});
      return write_sheets_vtk(path, all);
    }
    return input_error("'export' " + path.string() +
                       ": a .vtk export is named after what it holds: zones, blocks or sheets (e.g. zones.vtk)");
  }
  if (!state_.hex) return input_error("'export' " + path.string() + ": no hex mesh (run 'hex' first)");
  HexMeshExport data;
  data.mesh = &state_.hex->mesh;
  data.scaled_jacobian = &state_.hex->quality.scaled_jacobian;
  data.geometry = &state_.model->geometry;
  if (auto ok = export_hex_mesh(path, data); !ok) return Error{ok.error().kind, "'export': " + ok.error().message};
  return Ok{};
}

nlohmann::json Session::report() const {
  nlohmann::json r = nlohmann::json::object();
  if (state_.model) r = model_report(*state_.model);
  if (state_.frames) {
    const auto stage_report = frame_report(*state_.frames);
    for (const auto& [key, value] : stage_report.items()) r[key] = value;
    r["timings_s"]["frame"] = state_.frames->seconds;
  }
  if (state_.model && state_.frames) r["sheets"] = sheets_report(state_.sheets);
  if (!state_.scans.empty()) r["scans"] = scans_report(state_.scans);
  if (state_.check) {
    r["validity"] = validity_report(*state_.check);
    r["timings_s"]["check"] = state_.check->seconds;
  }
  if (state_.blocks) {
    r["blocks"] = blocks_report(state_.blocks->blocks);
    // Blocks exist only when every zone is a block corner: what check found is the blocks' coverage.
    r["blocks"]["uncovered"] = state_.check ? r["validity"]["uncovered"] : nlohmann::json::array();
    r["blocks"]["angle_problems"] = state_.blocks->angle_problems;
    r["timings_s"]["blocks"] = state_.blocks->seconds;
  }
  if (state_.hex) {
    r["hex"] = hex_report(*state_.hex);
    r["timings_s"]["hex"] = state_.hex->seconds;
  }
  if (state_.suggest && state_.suggest->frames == state_.frames.get()) {
    std::vector<std::uint32_t> ids;
    for (const auto& s : state_.sheets) ids.push_back(s.id);
    if (ids == state_.suggest->sheet_ids) r["suggestions"] = suggestions_report(*state_.suggest);
  }
  if (state_.auto_run) r["auto"] = auto_report(*state_.auto_run);
  return r;
}

JournalRunResult run_journal(Session& session, const std::filesystem::path& journal) {
  JournalRunResult result;
  auto text = read_text_file(journal);
  if (!text) {
    result.status = text.error();
    result.failed_message = text.error().message;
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
    if (!command && is_torn_last_line(*text, number)) {
      // A write cut short (a crash, a full disk): every complete line ran; this one was never accepted.
      result.torn_line = number;
      result.torn_message = fmt::format("{}:{}: the last line is incomplete (a write cut short) and was skipped: {}",
                                        journal.string(), number, command.error().message);
      return result;
    }
    Status ok = Ok{};
    if (!command) ok = command.error();
    else if (*command) ok = session.execute(**command, base);
    else continue;
    if (!ok) {
      result.failed_line = number;
      if (command && *command) result.failed_command = **command;
      result.failed_message = ok.error().message;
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
