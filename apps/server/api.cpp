#include "api.h"

#include <cmath>
#include <ctime>
#include <fstream>
#include <optional>
#include <sstream>

#include <fmt/format.h>

#include "buffers.h"
#include "dualblock/assist/trace_command.h"
#include "dualblock/frame/frame_math.h"
#include "dualblock/io/atomic_write.h"
#include "dualblock/io/text_scanner.h"
#include "dualblock/session/demo_model.h"
#include "dualblock/session/journal.h"

namespace dualblock::server {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// Request text (a path, a field) may hold invalid UTF-8: it is replaced, never thrown on.
std::string dump(const json& value) { return value.dump(-1, ' ', false, json::error_handler_t::replace); }

ApiResponse error_response(int status, const std::string& message) {
  ApiResponse r;
  r.status = status;
  r.body = dump(json{{"error", message}});
  return r;
}

ApiResponse json_response(const json& body, int status = 200) {
  ApiResponse r;
  r.status = status;
  r.body = dump(body);
  return r;
}

// Inside the part's bounding box grown by `margin` of its diagonal (a click on the boundary lands
// just outside it); far points are no point of the part, and their squared distances overflow.
bool near_box(const TetMesh& mesh, const Vec3& p, double margin) {
  const auto b = mesh.bounding_box();
  const double d = margin * std::hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]);
  for (int k = 0; k < 3; ++k)
    if (!(p[k] >= b[k] - d && p[k] <= b[k + 3] + d)) return false;
  return true;
}

std::string point_text(const Vec3& p) { return fmt::format("({:.6g}, {:.6g}, {:.6g})", p[0], p[1], p[2]); }

// An optional number field: nullopt when absent, an error message when it is no finite number.
std::optional<std::string> number_field(const json& body, const char* name, double& out) {
  if (!body.contains(name)) return std::nullopt;
  const json& v = body[name];
  if (!v.is_number() || !std::isfinite(v.get<double>())) return fmt::format("'{}' must be a finite number", name);
  out = v.get<double>();
  return std::nullopt;
}

ApiResponse binary_response(std::string bytes) {
  ApiResponse r;
  r.content_type = "application/octet-stream";
  r.body = std::move(bytes);
  return r;
}

int status_for(const Error& error) { return error.kind == ErrorKind::internal ? 500 : 400; }

std::optional<Vec3> vec3_field(const json& body, const char* name) {
  if (!body.contains(name)) return std::nullopt;
  const json& v = body[name];
  if (!v.is_array() || v.size() != 3) return std::nullopt;
  Vec3 out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number()) return std::nullopt;
    out[i] = v[i].get<double>();
    if (!std::isfinite(out[i])) return std::nullopt;
  }
  return out;
}

// Verdict's scaled Jacobian per hex, as the report counts them (HexQuality), so the UI colours
// what the report calls inverted.
std::vector<double> hex_jacobians_of(const HexStage& hex) {
  if (hex.quality.scaled_jacobian.size() == hex.mesh.hexes.size()) return hex.quality.scaled_jacobian;
  return hex_min_scaled_jacobians(hex.mesh.points, hex.mesh.hexes);
}

// The endpoints that run a session command of the same name (or another).
constexpr std::pair<const char*, const char*> kCommandAliases[] = {
    {"/api/load", "load"},     {"/api/frame", "frame"}, {"/api/remove", "remove_sheet"},
    {"/api/undo", "undo"},     {"/api/redo", "redo"},   {"/api/check", "check"},
    {"/api/blocks", "blocks"}, {"/api/hex", "hex"},     {"/api/export", "export"}, {"/api/scan", "scan"},
    // assist: `suggest` answers with state.report.suggestions (each entry's command posts to /api/command);
    // `auto` runs the search (progress "auto", cancellable) and answers with state.report.auto.
    {"/api/suggest", "suggest"}, {"/api/auto", "auto"}};

}  // namespace

// Display buffers, built on demand and kept while the stage they show is current.
struct Api::Caches {
  // Cleared after every command: a stage cannot change between two commands.
  std::optional<std::string> boundary, lines, zones, blocks, hex;
  void clear_display() { boundary.reset(), lines.reset(), zones.reset(), blocks.reset(), hex.reset(); }
};

Api::Api(ApiOptions options) : options_(std::move(options)), caches_(std::make_unique<Caches>()) {
  work_dir_ = options_.work_dir.empty() ? fs::current_path() : options_.work_dir;
  std::error_code ec;
  work_dir_ = fs::weakly_canonical(fs::absolute(work_dir_), ec);
  SessionOptions session_options = options_.session;
  const Callbacks outer = session_options.callbacks;
  session_options.callbacks.progress = [this, outer](const std::string& step, double fraction) {
    // Progress steps are where a long command can stop: the session puts its state back.
    if (cancel_requested_) throw CommandCancelled{};
    {
      std::lock_guard lock(progress_mutex_);
      progress_.step = step;
      progress_.fraction = fraction;
    }
    if (outer.progress) outer.progress(step, fraction);
  };
  session_options.callbacks.log = [this, outer](LogLevel level, const std::string& text) {
    if (level == LogLevel::warning) {
      std::lock_guard lock(progress_mutex_);
      messages_.push_back(text);
      if (messages_.size() > 50) messages_.erase(messages_.begin());
    }
    if (outer.log) outer.log(level, text);
  };
  session_ = std::make_unique<Session>(std::move(session_options));
}

Api::~Api() = default;

ApiResponse Api::handle(const ApiRequest& request) {
  try {
    if (request.body.size() > options_.max_body_bytes)
      return error_response(413, fmt::format("request body of {} bytes is over the limit of {} bytes", request.body.size(),
                                             options_.max_body_bytes));
    return route(request);
  } catch (const std::exception& e) {
    return error_response(500, std::string("unexpected failure: ") + e.what());
  } catch (...) {
    return error_response(500, "unexpected failure");
  }
}

ApiResponse Api::busy_response() {
  std::lock_guard lock(progress_mutex_);
  ApiResponse r = error_response(
      409, progress_.command.empty()
               ? std::string("busy: another request is using the session; try again")
               : fmt::format("busy: '{}' is running ({}); one command at a time", progress_.command,
                             progress_.fraction < 0 ? progress_.step : fmt::format("{} {:.0f}%", progress_.step, 100 * progress_.fraction)));
  r.body = dump(json{{"error", json::parse(r.body)["error"]}, {"busy", true}});
  return r;
}

Expected<std::string> Api::confine(const std::string& path) const {
  if (path.empty()) return input_error("the path is empty");
  if (path.find('\0') != std::string::npos) return input_error("the path holds a NUL character");
  fs::path p = path;
  const fs::path full = (p.is_absolute() ? p : work_dir_ / p).lexically_normal();
  std::error_code ec;
  // Resolve symbolic links of what exists, so that a link cannot lead outside.
  const fs::path resolved = fs::weakly_canonical(full, ec);
  const fs::path rel = (ec ? full : resolved).lexically_relative(work_dir_);
  if (rel.empty() || *rel.begin() == ".." || rel.is_absolute())
    return input_error(fmt::format("'{}' is outside the working folder {}", path, work_dir_.string()));
  return rel.generic_string();
}

Status Api::execute_locked(const json& command) { return session_->execute(command, work_dir_); }

ApiResponse Api::run_command(json command) {
  if (!command.is_object() || !command.contains("cmd") || !command["cmd"].is_string())
    return error_response(400, "a command is a JSON object with a string field 'cmd'");
  const std::string cmd = command["cmd"];
  // A browser may not lift what the person who started the server decided about model scripts.
  if (cmd == "load" && command.contains("trust_geo") && command["trust_geo"] == true && !options_.session.load.trust_geo)
    return error_response(403, "'load': 'trust_geo' is refused: start the server with --trust-geo to let models run commands");
  if ((cmd == "load" || cmd == "export") && command.contains("path") && command["path"].is_string()) {
    auto rel = confine(command["path"].get<std::string>());
    if (!rel) return error_response(403, fmt::format("'{}': {}", cmd, rel.error().message));
    command["path"] = *rel;
  }
  if (running_) return busy_response();
  std::unique_lock lock(session_mutex_, std::defer_lock);
  if (!lock.try_lock_for(options_.lock_wait)) return busy_response();
  running_ = true;
  cancel_requested_ = false;
  {
    std::lock_guard plock(progress_mutex_);
    progress_ = {cmd, "", -1, std::chrono::steady_clock::now()};
  }
  // Whatever happens below, the server is not left busy.
  struct Idle {
    Api& api;
    ~Idle() {
      api.running_ = false;
      api.cancel_requested_ = false;
      std::lock_guard plock(api.progress_mutex_);
      api.progress_.command.clear();
    }
  } idle{*this};
  const auto start = std::chrono::steady_clock::now();
  Status ok = Ok{};
  try {
    ok = execute_locked(command);
  } catch (const CommandCancelled&) {
    ok = input_error(fmt::format("'{}' was cancelled; nothing changed", cmd));
  } catch (const std::exception& e) {
    ok = internal_error(fmt::format("'{}': unexpected failure: {}", cmd, e.what()));
  } catch (...) {
    ok = internal_error(fmt::format("'{}': unexpected failure", cmd));
  }
  const bool cancelled = cancel_requested_.load();
  caches_->clear_display();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (cmd == "sheet" || cmd == "boundary_sheet" || cmd == "plane_sheet" || cmd == "load" || cmd == "frame" || cmd == "undo" || cmd == "redo")
    preview_.reset();
  json state = state_locked();
  if (!ok) {
    json body = {{"error", ok.error().message}, {"command", command}, {"state", state}};
    // A cancelled load fails in gmsh's own words: the flag says why.
    if (cancelled) {
      body["cancelled"] = true;
      return json_response(body, 409);
    }
    return json_response(body, status_for(ok.error()));
  }
  // changed: false for a command whose inputs did not change (a second check): its results stay.
  json body = {{"ok", true}, {"command", command}, {"changed", session_->changed()}, {"seconds", seconds}, {"state", state}};
  // A cancel that came after the command's last progress step: it is done, and says so.
  if (cancelled) body["cancel_too_late"] = true;
  return json_response(body);
}

json Api::state_locked() {
  const Session& s = *session_;
  json report = s.report();
  json state = {{"model", s.model() != nullptr},
                {"frames", s.frames() != nullptr},
                {"check", s.check() != nullptr},
                {"blocks", s.blocks() != nullptr},
                {"hex", s.hex() != nullptr},
                {"can_undo", s.can_undo()},
                {"can_redo", s.can_redo()},
                {"journal_length", s.journal().size()},
                {"preview", preview_.has_value()},
                {"work_dir", work_dir_.string()},
                {"report", report}};
  // The pending preview's command (a reloaded page traces it again), and what undo and redo would do.
  if (preview_) state["preview_command"] = preview_->command;
  json undo = json::array(), redo = json::array();
  for (const HistoryStep& step : s.undo_history()) undo.push_back({{"label", step.label}, {"command", step.command}});
  for (const HistoryStep& step : s.redo_history()) redo.push_back({{"label", step.label}, {"command", step.command}});
  state["history"] = {{"undo", undo}, {"redo", redo}};
  std::lock_guard plock(progress_mutex_);
  state["messages"] = messages_;
  return state;
}

ApiResponse Api::state_json() {
  std::unique_lock lock(session_mutex_, std::defer_lock);
  if (!lock.try_lock_for(options_.lock_wait)) return busy_response();
  return json_response(state_locked());
}

std::string Api::progress_json_command() const {
  std::lock_guard lock(progress_mutex_);
  return progress_.command;
}

ApiResponse Api::progress_json() {
  std::lock_guard lock(progress_mutex_);
  const bool busy = running_ && !progress_.command.empty();
  json body = {{"busy", busy}};
  if (busy) {
    body["command"] = progress_.command;
    body["step"] = progress_.step;
    body["fraction"] = progress_.fraction;
    body["elapsed_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - progress_.started).count();
  }
  return json_response(body);
}

ApiResponse Api::journal_text(bool absolute) {
  std::unique_lock lock(session_mutex_, std::defer_lock);
  if (!lock.try_lock_for(options_.lock_wait)) return busy_response();
  std::string text = fmt::format("# dualblock journal from `dualblock serve`; paths relative to {}\n",
                                 absolute ? std::string("nothing (absolute)") : work_dir_.string());
  for (json command : session_->journal()) {
    if (absolute && command.contains("path") && command["path"].is_string()) {
      const fs::path p = command["path"].get<std::string>();
      if (p.is_relative()) command["path"] = (work_dir_ / p).lexically_normal().string();
    }
    text += dump(command) + "\n";
  }
  ApiResponse r;
  r.content_type = "application/x-ndjson";
  r.body = std::move(text);
  r.headers.push_back({"Content-Disposition", "attachment; filename=\"session.jsonl\""});
  return r;
}

ApiResponse Api::pick(const json& body) {
  const auto at = vec3_field(body, "at");
  if (!at) return error_response(400, "'pick': 'at' must be three finite numbers");
  const Model* model = session_->model();
  if (!model) return error_response(409, "'pick': no model is loaded");
  const TetMesh& mesh = model->mesh;
  if (!near_box(mesh, *at, 0.05)) return error_response(400, fmt::format("'pick': the point {} is outside the part", point_text(*at)));
  const TetLocator& locator = session_->tet_locator();
  const bool was_inside = locator.inside(*at);
  TetId tet = locator.locate(*at);
  if (!tet.valid() || tet.index() >= mesh.num_tets())
    return error_response(400, fmt::format("'pick': the point {} is outside the part", point_text(*at)));
  Vec3 point = *at;
  if (!was_inside) {
    // A click on the boundary lands on or just outside a face: step towards the nearest tet's centre.
    const Vec3 c = mesh.tet_centroid(tet);
    for (double s : {0.001, 0.01, 0.05, 0.2, 1.0}) {
      point = *at + s * (c - *at);
      if (locator.inside(point)) break;
    }
    tet = locator.locate(point);
    if (!tet.valid() || tet.index() >= mesh.num_tets())
      return error_response(400, fmt::format("'pick': the point {} is outside the part", point_text(*at)));
  }
  const auto v = mesh.tet_vertices(tet);
  std::array<Vec3, 4> x;
  for (int i = 0; i < 4; ++i) x[i] = mesh.point(v[i]);
  json result = {{"tet", tet.index()}, {"at", point}, {"inside", was_inside}, {"centroid", mesh.tet_centroid(tet)}};
  result["tet_vertices"] = x;
  double edge = 0;
  for (const auto& e : kLocalEdgeVertices) edge += norm(x[e[1]] - x[e[0]]) / 6;
  result["edge_length"] = edge;
  const FrameStage* frames = session_->frames();
  if (frames) {
    const std::array<double, 4> w = interpolation_weights(mesh, tet, point);
    std::array<Eigen::Quaterniond, 4> q;
    for (int i = 0; i < 4; ++i) q[i] = frames->field.rotations[v[i].index()];
    const Eigen::Matrix3d m = interpolate_frames(q, w).toRotationMatrix();
    json axes = json::array();
    for (int k = 0; k < 3; ++k) axes.push_back({m(0, k), m(1, k), m(2, k)});
    result["axes"] = axes;
    const auto cls = frames->singularities.tet_class[tet.index()];
    result["singular"] = cls != TetSingularity::regular;
    if (cls != TetSingularity::regular) {
      const TetId regular = nearest_regular_tet(mesh, frames->singularities, tet);
      if (regular.valid()) result["nearest_regular"] = {{"tet", regular.index()}, {"at", mesh.tet_centroid(regular)}};
    }
  }
  return json_response(result);
}

namespace {
json sheet_summary(const DualSheet& sheet) {
  json stops = json::array();
  for (const auto& stop : sheet.stops)
    stops.push_back({{"reason", to_string(stop.reason)}, {"at", stop.at}, {"message", stop.message}, {"tets", stop.tets}});
  json summary = {{"kind", to_string(sheet.kind)},
                  {"status", sheet.status == SheetStatus::closed ? "closed" : "stopped"},
                  {"tets", sheet.tets().size()},
                  {"triangles", sheet.surface_triangles.size()},
                  {"stops", stops},
                  {"self_intersections", sheet.self_intersections},
                  {"time_ms", 1000 * sheet.seconds}};
  if (sheet.kind == SheetKind::boundary) summary["offset"] = sheet.boundary_offset;
  return summary;
}

// A quick preview of a field sheet (no snap): the trace ends after the wave of its first stop, when
// the verdict (stopped) is known; nullopt when the pick is not one a trace takes (the session's own
// trace then says why). The sheet is the whole one when it meets no stop.
std::optional<DualSheet> quick_field_sheet(Session& session, const SheetOptions& sheet_options, const json& command) {
  if (command["cmd"] != "sheet" || command.contains("snap") || !session.frames()) return std::nullopt;
  const auto at = vec3_field(command, "at"), dir = vec3_field(command, "dir");
  if (!at || !dir) return std::nullopt;
  const TetMesh& mesh = session.model()->mesh;
  const TetLocator& locator = session.tet_locator();
  if (!near_the_part(mesh, *at) || !(norm(*dir) > 0) || !locator.inside(*at)) return std::nullopt;
  SheetOptions options = sheet_options;
  options.end_at_first_stop = true;
  const FrameStage& frames = *session.frames();
  auto sheet = trace_sheet(mesh, frames.field, frames.singularities, locator, *at, *dir, options);
  if (!sheet) return std::nullopt;
  return std::move(*sheet);
}
}  // namespace

ApiResponse Api::preview(const json& request) {
  if (!request.is_object() || !request.contains("cmd") || !request["cmd"].is_string())
    return error_response(400, "'preview': give a 'sheet' or 'boundary_sheet' command");
  const std::string cmd = request["cmd"];
  if (cmd != "sheet" && cmd != "boundary_sheet" && cmd != "plane_sheet")
    return error_response(400, fmt::format("'preview': '{}' is not a sheet command (sheet, boundary_sheet)", cmd));
  // "quick" asks for the verdict first; it is no field of the command.
  json body = request;
  bool quick = false;
  if (body.contains("quick")) {
    if (!body["quick"].is_boolean()) return error_response(400, "'preview': 'quick' must be true or false");
    quick = body["quick"].get<bool>();
    body.erase("quick");
  }
  if (auto ok = validate_command(body); !ok) return error_response(400, ok.error().message);
  // Wall and CPU time (the process's: a snap traces in parallel) of the trace, then of the encoding.
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  std::shared_ptr<const DualSheet> sheet;
  if (quick)
    if (auto q = quick_field_sheet(*session_, options_.session.sheet, body)) sheet = std::make_shared<const DualSheet>(std::move(*q));
  if (!sheet) {
    // The session remembers it: accepting this command takes it as is.
    auto traced = session_->preview_sheet(body);
    if (!traced) return error_response(status_for(traced.error()), traced.error().message);
    sheet = *traced;
  }
  const double trace_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  const double cpu_ms = 1000.0 * static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  preview_ = Preview{body, sheet};
  json summary = sheet_summary(*sheet);
  summary["command"] = body;
  summary["partial"] = sheet->partial;
  summary["trace_ms"] = trace_ms;
  summary["trace_cpu_ms"] = cpu_ms;
  summary["waves"] = sheet->waves;
  summary["face_traces"] = sheet->face_traces;
  ApiResponse r = binary_response(sheet_buffer(*sheet, 0, summary));
  const double encode_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() - trace_ms;
  r.headers.push_back({"Server-Timing", fmt::format("trace;dur={:.2f}, encode;dur={:.2f}", trace_ms, encode_ms)});
  return r;
}

ApiResponse Api::sheet_surface(std::uint64_t id) {
  for (const auto& s : session_->sheets())
    if (s.id == id) return binary_response(sheet_buffer(*s.sheet, id, sheet_summary(*s.sheet)));
  std::string ids;
  for (const auto& s : session_->sheets()) ids += (ids.empty() ? "" : ", ") + std::to_string(s.id);
  return error_response(404, fmt::format("there is no sheet {} (sheets: {})", id, ids.empty() ? "none" : ids));
}

ApiResponse Api::load_demo(const json& body) {
  const fs::path path = work_dir_ / kDemoModelName;
  std::error_code ec;
  if (fs::exists(fs::symlink_status(path, ec))) {
    auto text = read_text_file(path);  // a FIFO or a device put there is refused, not waited on
    if (!text || *text != kDemoModelGeo)
      return error_response(409, fmt::format("{} exists in the working folder and is not the demo part; load it by name",
                                             kDemoModelName));
  } else if (auto ok = write_file_atomically(path, kDemoModelGeo); !ok) {
    return error_response(500, ok.error().message);
  }
  json command = {{"cmd", "load"}, {"path", kDemoModelName}, {"tets", 30000}};
  if (body.is_object() && body.contains("tets")) command["tets"] = body["tets"];
  return run_command(command);
}

Status Api::open(const fs::path& model_or_journal) {
  const std::string ext = model_or_journal.extension().string();
  std::vector<json> commands;
  const fs::path absolute = fs::absolute(model_or_journal);
  auto relative = [&](const fs::path& p) {
    // Inside the working folder: relative, so the downloaded journal replays from there; else absolute.
    const fs::path rel = fs::weakly_canonical(p).lexically_relative(work_dir_);
    return (!rel.empty() && *rel.begin() != "..") ? rel.generic_string() : fs::weakly_canonical(p).string();
  };
  if (ext == ".jsonl" || ext == ".journal") {
    std::size_t torn = 0;
    auto entries = read_journal(absolute, &torn);
    if (!entries) return entries.error();
    if (torn) {
      std::lock_guard plock(progress_mutex_);
      messages_.push_back(fmt::format("{}:{}: the last line is incomplete (a write cut short) and was skipped",
                                      absolute.string(), torn));
    }
    for (auto& entry : *entries) {
      json command = entry.command;
      if (command.contains("path") && command["path"].is_string()) {
        fs::path p = command["path"].get<std::string>();
        if (p.is_relative()) p = absolute.parent_path() / p;
        command["path"] = relative(p);
      }
      commands.push_back(command);
    }
  } else {
    commands.push_back({{"cmd", "load"}, {"path", relative(absolute)}});
    commands.push_back({{"cmd", "frame"}});
  }
  std::lock_guard lock(session_mutex_);
  caches_->clear_display();
  for (const auto& command : commands)
    if (auto ok = execute_locked(command); !ok) return ok;
  return Ok{};
}

// One request being routed: its parsed body, and (for reads) the held session lock.
struct Api::RouteCall {
  const ApiRequest& request;
  json& body;
  std::unique_lock<std::timed_mutex>& lock;
};

// What a route needs before its handler runs.
enum class Api::Access {
  free,     // nothing: answered even while a command runs, before the body is read
  command,  // a JSON body; the handler takes the session lock itself (run_command)
  read,     // a JSON body (for POST) and the session lock, waited for up to lock_wait
};

struct Api::Route {
  const char* method;
  const char* path;  // exact, or a prefix when it ends with '/'
  Access access;
  ApiResponse (*handler)(Api&, RouteCall&);
  const char* command = nullptr;  // for an alias (no handler): the session command it runs
  bool matches(const std::string& p) const {
    const std::string_view route(path);
    return route.back() == '/' ? p.rfind(route, 0) == 0 : p == route;
  }
};

// Every endpoint once: dispatch, and the 405 for a known path asked with another method.
const std::vector<Api::Route>& Api::routes() {
  using A = Access;
  static const std::vector<Route> table = [] {
    std::vector<Route> t = {
        {"GET", "/api/progress", A::free, [](Api& api, RouteCall&) { return api.progress_json(); }},
        {"POST", "/api/cancel", A::free,
         [](Api& api, RouteCall&) {
           if (!api.running_) return error_response(409, "'cancel': no command is running");
           api.cancel_requested_ = true;
           return json_response({{"ok", true}, {"cancelling", api.progress_json_command()}});
         }},
        {"GET", "/api/version", A::free, [](Api&, RouteCall&) { return json_response({{"dualblock", DUALBLOCK_VERSION}}); }},
        {"POST", "/api/command", A::command, [](Api& api, RouteCall& c) { return api.run_command(c.body); }},
        {"POST", "/api/load_demo", A::command, [](Api& api, RouteCall& c) { return api.load_demo(c.body); }},
        {"POST", "/api/accept", A::command, [](Api& api, RouteCall& c) { return api.accept(c.body); }},
        {"GET", "/api/state", A::read, [](Api& api, RouteCall&) { return json_response(api.state_locked()); }},
        {"GET", "/api/report", A::read, [](Api& api, RouteCall&) { return json_response(api.session_->report()); }},
        {"GET", "/api/journal", A::read,
         [](Api& api, RouteCall& c) {
           c.lock.unlock();
           const auto& q = c.request.query;
           return api.journal_text(q.count("absolute") && q.at("absolute") == "1");
         }},
        {"GET", "/api/boundary", A::read, [](Api& api, RouteCall&) { return api.boundary_view(); }},
        {"GET", "/api/singularities", A::read, [](Api& api, RouteCall&) { return api.singularities_view(); }},
        {"POST", "/api/frames", A::read, [](Api& api, RouteCall& c) { return api.frames_view(c.body); }},
        {"POST", "/api/pick", A::read, [](Api& api, RouteCall& c) { return api.pick(c.body); }},
        {"POST", "/api/preview", A::read,
         [](Api& api, RouteCall& c) {
           if (!api.session_->model()) return error_response(409, "no model is loaded");
           return api.preview(c.body);
         }},
        {"POST", "/api/discard", A::read,
         [](Api& api, RouteCall&) {
           const bool had = api.preview_.has_value();
           api.preview_.reset();
           return json_response({{"ok", true}, {"discarded", had}});
         }},
        {"GET", "/api/sheets", A::read,
         [](Api& api, RouteCall&) {
           const Session& s = *api.session_;
           return json_response(s.model() && s.frames() ? s.report()["sheets"] : json::array());
         }},
        {"GET", "/api/sheets/", A::read, [](Api& api, RouteCall& c) { return api.sheet_view(c.request.path.substr(12)); }},
        {"GET", "/api/zones", A::read, [](Api& api, RouteCall&) { return api.zones_view(); }},
        {"POST", "/api/section", A::read, [](Api& api, RouteCall& c) { return api.section_view(c.body); }},
        {"GET", "/api/blocks", A::read, [](Api& api, RouteCall&) { return api.blocks_view(); }},
        {"GET", "/api/hex", A::read, [](Api& api, RouteCall&) { return api.hex_view(); }},
        {"POST", "/api/hex_section", A::read,
         [](Api& api, RouteCall& c) {
           const HexStage* hex = api.session_->hex();
           if (!hex) return error_response(409, "no hex mesh yet (run 'hex' first)");
           const auto origin = vec3_field(c.body, "origin"), normal = vec3_field(c.body, "normal");
           if (!origin || !normal || !(norm(*normal) > 0) || !std::isfinite(norm(*normal)))
             return error_response(400, "'hex_section': 'origin' and a non-zero 'normal' must be three finite numbers each");
           return binary_response(hex_section_buffer(hex->mesh, *origin, *normal));
         }},
    };
    // State-changing commands, each through the session (and so into its journal).
    for (const auto& [path, cmd] : kCommandAliases) t.push_back({"POST", path, A::command, nullptr, cmd});
    return t;
  }();
  return table;
}

ApiResponse Api::route(const ApiRequest& request) {
  const std::string& p = request.path;
  const bool get = request.method == "GET", post = request.method == "POST";
  if (!get && !post) return error_response(405, "only GET and POST are served");
  const Route* route = nullptr;
  bool known_path = false;
  for (const Route& r : routes())
    if (r.matches(p)) {
      known_path = true;
      if (request.method == r.method) {
        route = &r;
        break;
      }
    }
  if (!route) {
    if (known_path) return error_response(405, fmt::format("{} is not served for {}", request.method, p));
    return error_response(404, fmt::format("no such endpoint: {} {}", request.method, p));
  }
  json body = json::object();
  std::unique_lock lock(session_mutex_, std::defer_lock);
  RouteCall call{request, body, lock};
  if (route->access == Access::free) return route->handler(*this, call);

  if (post) {
    // JSON only: a cross-site form cannot send it without a preflight this server never answers.
    if (request.content_type.rfind("application/json", 0) != 0)
      return error_response(415, "POST bodies must be JSON (Content-Type: application/json)");
    if (!request.body.empty()) {
      if (auto ok = check_json_depth(request.body); !ok) return error_response(400, "the request body: " + ok.error().message);
      body = json::parse(request.body, nullptr, false);
      if (body.is_discarded()) return error_response(400, "the request body is not valid JSON");
      if (!body.is_object()) return error_response(400, "the request body must be a JSON object");
    }
  }
  if (route->access == Access::command) {
    if (route->handler) return route->handler(*this, call);
    body["cmd"] = route->command;
    return run_command(body);
  }
  // Reads wait up to lock_wait for the command running, then 409.
  if (!lock.try_lock_for(options_.lock_wait)) return busy_response();
  return route->handler(*this, call);
}

ApiResponse Api::accept(const json& body) {
  // The previewed command (or the one given): the session accepts the previewed sheet as is.
  json command = body.contains("cmd") ? body : json();
  if (command.is_null()) {
    std::unique_lock lock(session_mutex_, std::defer_lock);
    if (running_ || !lock.try_lock_for(options_.lock_wait)) return busy_response();
    if (!preview_) return error_response(409, "'accept': there is no sheet preview to accept");
    command = preview_->command;
  }
  if (command["cmd"] != "sheet" && command["cmd"] != "boundary_sheet" && command["cmd"] != "plane_sheet")
    return error_response(400, "'accept': only sheet and boundary_sheet commands are accepted");
  return run_command(command);
}

// The read views below run under the session lock.

ApiResponse Api::boundary_view() {
  const Session& s = *session_;
  if (!s.model()) return error_response(409, "no model is loaded");
  if (!caches_->boundary) caches_->boundary = boundary_buffer(*s.model());
  return binary_response(*caches_->boundary);
}

ApiResponse Api::singularities_view() {
  const Session& s = *session_;
  if (!s.model()) return error_response(409, "no model is loaded");
  if (!s.frames()) return error_response(409, "no frame field (run 'frame' first)");
  if (!caches_->lines) caches_->lines = singularity_buffer(s.model()->mesh, s.frames()->singularities);
  return binary_response(*caches_->lines);
}

ApiResponse Api::frames_view(const json& body) {
  const Session& s = *session_;
  if (!s.model()) return error_response(409, "no model is loaded");
  if (!s.frames()) return error_response(409, "no frame field (run 'frame' first)");
  const auto at = vec3_field(body, "at");
  if (!at) return error_response(400, "'frames': 'at' must be three finite numbers");
  double radius = 0, max = 2000;
  if (auto bad = number_field(body, "radius", radius)) return error_response(400, "'frames': " + *bad);
  if (auto bad = number_field(body, "max", max)) return error_response(400, "'frames': " + *bad);
  if (!(radius > 0)) return error_response(400, "'frames': 'radius' must be a positive number");
  if (!(max >= 1 && max <= 200000) || max != std::floor(max))
    return error_response(400, "'frames': 'max' must be an integer in [1, 200000]");
  return binary_response(frames_buffer(s.model()->mesh, s.frames()->field, *at, radius, static_cast<std::size_t>(max)));
}

ApiResponse Api::sheet_view(const std::string& id_text) {
  if (id_text.empty() || id_text.size() > 19 || id_text.find_first_not_of("0123456789") != std::string::npos)
    return error_response(400, fmt::format("'{}' is not a sheet id", id_text));
  // All 64 bits: 4294967297 is no sheet 1.
  return sheet_surface(std::stoull(id_text));
}

ApiResponse Api::zones_view() {
  const Session& s = *session_;
  if (!s.model()) return error_response(409, "no model is loaded");
  if (!s.check()) return error_response(409, "no dual zones yet (run 'check' first)");
  if (!caches_->zones) caches_->zones = zones_buffer(s.model()->mesh, s.check()->dual, s.report()["validity"]);
  return binary_response(*caches_->zones);
}

ApiResponse Api::section_view(const json& body) {
  const Session& s = *session_;
  if (!s.model()) return error_response(409, "no model is loaded");
  const auto origin = vec3_field(body, "origin");
  const auto normal = vec3_field(body, "normal");
  if (!origin || !normal || !(norm(*normal) > 0) || !std::isfinite(norm(*normal)))
    return error_response(400, "'section': 'origin' and a non-zero 'normal' must be three finite numbers each");
  return binary_response(section_buffer(s.model()->mesh, *origin, *normal, s.check() ? &s.check()->dual : nullptr));
}

ApiResponse Api::blocks_view() {
  const Session& s = *session_;
  if (!s.blocks()) return error_response(409, "no blocks yet (run 'blocks' first)");
  if (!caches_->blocks) caches_->blocks = blocks_buffer(s.blocks()->blocks, s.report()["blocks"]);
  return binary_response(*caches_->blocks);
}

ApiResponse Api::hex_view() {
  const Session& s = *session_;
  if (!s.hex()) return error_response(409, "no hex mesh yet (run 'hex' first)");
  if (!caches_->hex) {
    const HexStage& hex = *s.hex();
    const json report = s.report();
    caches_->hex = hex_buffer(hex.mesh, hex_jacobians_of(hex), report.contains("hex") ? report["hex"] : json::object());
  }
  return binary_response(*caches_->hex);
}

}  // namespace dualblock::server
