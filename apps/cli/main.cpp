// dualblock command line: argument parsing, progress on stderr, exit codes.
// Exit codes: 0 ok, 2 usage, 3 input error, 4 internal error.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "dualblock/io/atomic_write.h"
#include "dualblock/io/vtk_writer.h"
#include "dualblock/session/demo_model.h"
#include "dualblock/session/report.h"
#include "dualblock/session/report_html.h"
#include "dualblock/session/session.h"
#include "server.h"

namespace fs = std::filesystem;
using namespace dualblock;

namespace {

constexpr int kExitOk = 0, kExitUsage = 2, kExitInput = 3, kExitInternal = 4;
// `auto` that ends partial (not blocked): the report is written and printed, but a script must see it.
constexpr int kExitNotBlocked = 1;

int exit_code_for(const Error& error) {
  switch (error.kind) {
    case ErrorKind::usage: return kExitUsage;
    case ErrorKind::input: return kExitInput;
    case ErrorKind::internal: return kExitInternal;
  }
  return kExitInternal;
}

int report_error(const Error& error) {
  std::cerr << "dualblock: error: " << error.message << "\n";
  return exit_code_for(error);
}

// Progress on stderr: a bar redrawn in place on a terminal, plain lines (at most one a second per
// step, and its end) otherwise.
Callbacks make_callbacks(bool quiet) {
  Callbacks callbacks;
  if (quiet) return callbacks;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  callbacks.log = [](LogLevel level, const std::string& text) {
    if (level == LogLevel::warning) std::cerr << "warning: " << text << "\n";
  };
  struct State {
    std::string step;
    bool finished = false;  // the step reached 100%: its next report starts it again (serve's second load)
    std::chrono::steady_clock::time_point step_start, last_line;
  };
  auto state = std::make_shared<State>();
  callbacks.progress = [state, tty](const std::string& step, double fraction) {
    const auto now = std::chrono::steady_clock::now();
    // Steps named "hex: faces", "hex: blocks" are parts of one step ("hex").
    const std::string group = step.substr(0, step.find(':'));
    if (group != state->step || state->finished) {
      state->step = group;
      state->step_start = now;
      state->last_line = now - std::chrono::seconds(10);
    }
    const double elapsed = std::chrono::duration<double>(now - state->step_start).count();
    const bool done = fraction >= 1;
    state->finished = done;
    // Quick steps (a sheet, a check) leave no line behind; the long ones always do.
    const bool long_step = group == "mesh" || group == "frame" || group == "hex" || elapsed >= 1.0;
    if (tty && done && !long_step) {
      std::cerr << "\r\033[K" << std::flush;
    } else if (tty) {
      constexpr int kWidth = 30;
      std::string bar;
      if (fraction < 0) {
        const int at = static_cast<int>(elapsed * 8) % kWidth;
        bar = std::string(at, ' ') + "<=>" + std::string(kWidth - at, ' ');
        bar.resize(kWidth);
      } else {
        const int filled = static_cast<int>(std::round(std::min(fraction, 1.0) * kWidth));
        bar = std::string(filled, '#') + std::string(kWidth - filled, '.');
      }
      const std::string pct = fraction < 0 ? std::string("   ") : fmt::format("{:3.0f}", 100 * std::min(fraction, 1.0));
      // The part of the step ("faces" of "hex: faces"), not the step again.
      const std::string part = step == group ? std::string() : step.substr(std::min(step.size(), group.size() + 2));
      std::cerr << fmt::format("\r{:<8} [{}] {}% {:6.1f} s  {:<16}", group, bar, pct, elapsed, part) << (done ? "\n" : "")
                << std::flush;
    } else if ((done && long_step) || (!done && now - state->last_line >= std::chrono::seconds(1) &&
                                        (long_step || elapsed > 0))) {
      state->last_line = now;
      const std::string pct = fraction < 0 ? std::string("...") : fmt::format("{:.0f}%", 100 * std::min(fraction, 1.0));
      std::cerr << fmt::format("{} {} {:.1f} s\n", step, pct, elapsed);
    }
  };
  return callbacks;
}

struct CommonOptions {
  bool json = false;
  bool quiet = false;
  bool trust_geo = false;           // --trust-geo: a .geo may run commands (geo_safety.h)
  double geo_time_limit_s = 60;     // --geo-time-limit
  std::string optimise = "gmsh";    // --optimise: tet optimisation after gmsh meshes CAD
  bool no_heal = false;             // --no-heal: keep CAD defects as read
  std::optional<std::size_t> replay_tets;  // run --tets: every load meshes with this many tets
  std::optional<double> replay_tets_scale;  // run --tets-scale: every load's tets times this
};

// The session's options for one CLI command: progress, and how models load.
SessionOptions session_options(const CommonOptions& common) {
  SessionOptions options;
  options.callbacks = make_callbacks(common.quiet);
  options.load.trust_geo = common.trust_geo;
  options.commands_may_trust_geo = false;  // only --trust-geo lets a journal's model run commands
  options.load.geo_time_limit_s = common.geo_time_limit_s;
  options.load.optimise = common.optimise == "none"    ? TetOptimiser::none
                          : common.optimise == "extra" ? TetOptimiser::extra
                                                       : TetOptimiser::gmsh;
  options.load.heal = !common.no_heal;
  options.load_tets = common.replay_tets;
  options.load_tets_scale = common.replay_tets_scale;
  return options;
}

// Numbers CLI11's own checks let through: nan passes "positive" and range checks.
const CLI::Validator kFinite(
    [](std::string& text) -> std::string {
      try {
        std::size_t used = 0;
        const double v = std::stod(text, &used);
        if (used == text.size() && std::isfinite(v)) return {};
      } catch (...) {
      }
      return "must be a finite number, got " + text;
    },
    "FINITE");

void print_report(const nlohmann::json& report, bool json) {
  if (json)
    std::cout << report.dump(2) << "\n";
  else if (report.contains("mesh"))
    std::cout << format_model_report(report);
}

int run_info(const std::string& model_path, std::optional<std::size_t> tets, std::optional<double> size,
             double feature_angle, std::optional<double> smooth_angle, bool entities, const CommonOptions& common) {
  SessionOptions options = session_options(common);
  Session session(options);
  nlohmann::json command = {{"cmd", "load"}, {"path", fs::absolute(model_path).string()}};
  if (tets) command["tets"] = *tets;
  if (size) command["size"] = *size;
  command["feature_angle"] = feature_angle;
  if (smooth_angle) command["smooth_angle"] = *smooth_angle;
  if (auto ok = session.execute(command, fs::current_path()); !ok) return report_error(ok.error());
  nlohmann::json report = session.report();
  if (entities) {
    report["entities"] = geometry_entities_report(*session.model());
    if (!common.json) {
      std::cout << format_model_report(report) << "\n" << format_geometry_entities(report["entities"]);
      return kExitOk;
    }
  }
  print_report(report, common.json);
  return kExitOk;
}

int run_frame(const std::string& model_path, std::optional<std::size_t> tets, std::optional<double> size,
              std::optional<double> smooth_angle, const std::string& source, std::optional<double> tau,
              const std::string& output, const std::string& lines_output, const CommonOptions& common) {
  SessionOptions options = session_options(common);
  Session session(options);
  nlohmann::json load = {{"cmd", "load"}, {"path", fs::absolute(model_path).string()}};
  if (tets) load["tets"] = *tets;
  if (size) load["size"] = *size;
  if (smooth_angle) load["smooth_angle"] = *smooth_angle;
  if (auto ok = session.execute(load, fs::current_path()); !ok) return report_error(ok.error());
  nlohmann::json frame = {{"cmd", "frame"}, {"source", source}};
  if (tau) frame["tau"] = *tau;
  if (auto ok = session.execute(frame, fs::current_path()); !ok) return report_error(ok.error());
  const Model& model = *session.model();
  const FrameStage& frames = *session.frames();
  if (!output.empty())
    if (auto ok = write_frame_field_vtk(output, model.mesh, model.geometry, frames.field, &frames.singularities); !ok)
      return report_error(ok.error());
  if (!lines_output.empty())
    if (auto ok = write_singularity_graph_vtk(lines_output, model.mesh, frames.singularities); !ok)
      return report_error(ok.error());
  print_report(session.report(), common.json);
  return kExitOk;
}

// "x,y,z" -> [x, y, z].
std::optional<nlohmann::json> parse_vec3(const std::string& text) {
  nlohmann::json out = nlohmann::json::array();
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t end = k < 2 ? text.find(',', start) : text.size();
    if (end == std::string::npos) return std::nullopt;
    try {
      std::size_t used = 0;
      const std::string part = text.substr(start, end - start);
      const double value = std::stod(part, &used);
      if (used != part.size() || !std::isfinite(value)) return std::nullopt;
      out.push_back(value);
    } catch (...) {
      return std::nullopt;
    }
    start = end + 1;
  }
  return out;
}

int run_sheet(const std::string& model_path, std::optional<std::size_t> tets, const std::string& at, const std::string& dir,
              bool boundary, const std::string& output, const CommonOptions& common) {
  const auto at_v = parse_vec3(at);
  if (!at_v) return report_error({ErrorKind::usage, "--at must be three numbers X,Y,Z, got '" + at + "'"});
  std::optional<nlohmann::json> dir_v;
  if (!boundary) {
    dir_v = parse_vec3(dir);
    if (!dir_v) return report_error({ErrorKind::usage, "--dir must be three numbers DX,DY,DZ, got '" + dir + "'"});
  }
  SessionOptions options = session_options(common);
  Session session(options);
  nlohmann::json load = {{"cmd", "load"}, {"path", fs::absolute(model_path).string()}};
  if (tets) load["tets"] = *tets;
  if (auto ok = session.execute(load, fs::current_path()); !ok) return report_error(ok.error());
  if (auto ok = session.execute({{"cmd", "frame"}}, fs::current_path()); !ok) return report_error(ok.error());
  nlohmann::json command = boundary ? nlohmann::json{{"cmd", "boundary_sheet"}, {"at", *at_v}}
                                    : nlohmann::json{{"cmd", "sheet"}, {"at", *at_v}, {"dir", *dir_v}};
  if (auto ok = session.execute(command, fs::current_path()); !ok) return report_error(ok.error());
  if (!output.empty()) {
    const auto& sheet = session.sheets().back();
    if (auto ok = write_sheets_vtk(output, {{sheet.id, sheet.sheet.get()}}); !ok) return report_error(ok.error());
  }
  print_report(session.report(), common.json);
  return kExitOk;
}

// One line per offset of the scan, and a strip of ticks (+ closed, x stopped, . no sheet).
void print_scan(const nlohmann::json& scan) {
  std::string strip;
  for (const auto& e : scan.at("offsets")) strip += e.at("status") == "closed" ? '+' : e.at("status") == "stopped" ? 'x' : '.';
  std::cout << fmt::format("scan along axis ({:.3f}, {:.3f}, {:.3f}), step {:g}: {} of {} offsets close\n",
                           scan["axis"][0].get<double>(), scan["axis"][1].get<double>(), scan["axis"][2].get<double>(),
                           scan["step"].get<double>(), scan["closed"].get<std::size_t>(), scan["offsets"].size());
  std::cout << fmt::format("  {:g} [{}] {:g}\n", scan["offsets"].front()["offset"].get<double>(), strip,
                           scan["offsets"].back()["offset"].get<double>());
  for (const auto& e : scan.at("offsets")) {
    std::string where;
    if (e.contains("error")) where = e["error"].get<std::string>();
    for (const auto& stop : e.value("stops", nlohmann::json::array())) {
      where += where.empty() ? "" : "; ";
      where += stop["reason"].get<std::string>();
      if (stop.contains("line")) where += fmt::format(" {}", stop["line"].get<std::size_t>());
      if (stop.contains("point")) where += fmt::format(" {}", stop["point"].get<std::size_t>());
      where += fmt::format(" at ({:.4g}, {:.4g}, {:.4g})", stop["at"][0].get<double>(), stop["at"][1].get<double>(),
                           stop["at"][2].get<double>());
    }
    std::cout << fmt::format("  {:>10.4g}  {:<7}  {:>8}  {}\n", e["offset"].get<double>(), e["status"].get<std::string>(),
                             e.value("tets", std::size_t(0)), where);
  }
}

int run_scan(const std::string& model_path, std::optional<std::size_t> tets, std::optional<double> tau,
             const std::string& at, const std::string& dir, double range, std::optional<double> step,
             const CommonOptions& common) {
  const auto at_v = parse_vec3(at);
  if (!at_v) return report_error({ErrorKind::usage, "--at must be three numbers X,Y,Z, got '" + at + "'"});
  const auto dir_v = parse_vec3(dir);
  if (!dir_v) return report_error({ErrorKind::usage, "--dir must be three numbers DX,DY,DZ, got '" + dir + "'"});
  Session session(session_options(common));
  nlohmann::json load = {{"cmd", "load"}, {"path", fs::absolute(model_path).string()}};
  if (tets) load["tets"] = *tets;
  if (auto ok = session.execute(load, fs::current_path()); !ok) return report_error(ok.error());
  nlohmann::json frame = {{"cmd", "frame"}};
  if (tau) frame["tau"] = *tau;
  if (auto ok = session.execute(frame, fs::current_path()); !ok) return report_error(ok.error());
  nlohmann::json command = {{"cmd", "scan"}, {"at", *at_v}, {"dir", *dir_v}, {"range", range}};
  if (step) command["step"] = *step;
  if (auto ok = session.execute(command, fs::current_path()); !ok) return report_error(ok.error());
  const nlohmann::json report = session.report();
  if (common.json)
    std::cout << report.dump(2) << "\n";
  else
    print_scan(report.at("scans").back());
  return kExitOk;
}

// report.json and report.html (with pictures of the session's stages when `state` is given).
int write_report(const fs::path& out_dir, const nlohmann::json& report, const SessionState* state = nullptr) {
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return report_error(input_error(out_dir.string() + ": cannot create the folder: " + ec.message()));
  if (auto ok = write_file_atomically(out_dir / "report.json", report.dump(2) + "\n"); !ok) return report_error(ok.error());
  const std::string title = "dualblock report: " + report.value("model", nlohmann::json::object()).value("path", std::string("session"));
  if (auto ok = write_file_atomically(out_dir / "report.html", format_report_html(report, title, state)); !ok)
    return report_error(ok.error());
  return kExitOk;
}

int run_journal_command(const std::string& journal, const std::string& out_dir, const CommonOptions& common) {
  // The folder the user named exists before the journal runs: its exports may write into it.
  // Only that folder: an export into a folder nobody created is the export's error.
  if (!out_dir.empty()) {
    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (ec || !fs::is_directory(out_dir))
      return report_error(input_error(fmt::format("--out {}: cannot create the folder: {}", out_dir,
                                                  ec ? ec.message() : std::string("a file of that name exists"))));
  }
  // What exports killed before their rename left there (kill -9) goes first: the journal's exports
  // land beside the journal, the report in --out.
  remove_stale_temporaries(fs::path(journal).parent_path().empty() ? fs::path(".") : fs::path(journal).parent_path());
  if (!out_dir.empty()) remove_stale_temporaries(out_dir);
  SessionOptions options = session_options(common);
  Session session(options);
  const JournalRunResult result = run_journal(session, journal);
  if (result.torn_line) std::cerr << "warning: " << result.torn_message << "\n";
  nlohmann::json report = session.report();
  // A script reading the report learns what failed from the report itself, not only from stderr.
  if (!result.status)
    report["error"] = {{"line", result.failed_line > 0 ? nlohmann::json(result.failed_line) : nlohmann::json()},
                       {"command", result.failed_command},
                       {"message", result.failed_message}};
  // What ran before a failure is kept: its report and sheets are still written.
  if (!out_dir.empty()) {
    if (int rc = write_report(out_dir, report, &session.state()); rc != kExitOk) return rc;
    if (!session.sheets().empty()) {
      std::vector<SheetSurfaceRef> all;
      for (const auto& s : session.sheets()) {
        all.push_back({s.id, s.sheet.get()});
        if (auto ok = write_sheets_vtk(fs::path(out_dir) / fmt::format("sheet_{}.vtk", s.id), {all.back()}); !ok)
          return report_error(ok.error());
      }
      if (auto ok = write_sheets_vtk(fs::path(out_dir) / "sheets.vtk", all); !ok) return report_error(ok.error());
    }
    if (session.check())
      if (auto ok = write_zones_vtk(fs::path(out_dir) / "zones.vtk", session.model()->mesh, session.check()->dual); !ok)
        return report_error(ok.error());
    if (session.blocks())
      if (auto ok = write_blocks_vtk(fs::path(out_dir) / "blocks.vtk", session.blocks()->blocks); !ok)
        return report_error(ok.error());
  }
  if (!result.status) {
    // A script reading --json still gets the state the accepted commands reached.
    if (common.json) print_report(report, true);
    return report_error(result.status.error());
  }
  print_report(report, common.json);
  return kExitOk;
}

// The journal's state, then `suggest`: one line per suggestion (or the report with --json).
int run_suggest_command(const std::string& journal, const CommonOptions& common) {
  Session session(session_options(common));
  const JournalRunResult result = run_journal(session, journal);
  // As `run --json`: a script gets the report of what ran, with the error in it.
  const auto fail = [&](const Error& error, const nlohmann::json& line, const nlohmann::json& command) {
    if (common.json) {
      nlohmann::json report = session.report();
      report["error"] = {{"line", line}, {"command", command}, {"message", error.message}};
      std::cout << report.dump(2) << "\n";
    }
    return report_error(error);
  };
  if (!result.status)
    return fail(result.status.error(), result.failed_line > 0 ? nlohmann::json(result.failed_line) : nlohmann::json(),
                result.failed_command);
  const fs::path base = fs::path(journal).parent_path().empty() ? fs::path(".") : fs::path(journal).parent_path();
  if (auto ok = session.execute({{"cmd", "suggest"}}, base); !ok) return fail(ok.error(), nullptr, {{"cmd", "suggest"}});
  const nlohmann::json report = session.report();
  if (common.json) {
    std::cout << report.dump(2) << "\n";
    return kExitOk;
  }
  const nlohmann::json& s = report.at("suggestions");
  std::cout << fmt::format("{} sheets, {} violations now; {} suggestions ({} tried):\n", s["sheets"].size(),
                           s["violations"].get<std::size_t>(), s["list"].size(), s["tried"].get<std::size_t>());
  for (const auto& e : s["list"]) {
    const nlohmann::json trial = e.value("trial", nlohmann::json::object());
    const std::string tried = trial.empty() ? std::string("untried")
                                            : fmt::format("{} -> {} violations", trial["status"].get<std::string>(),
                                                          trial["violations"].get<std::size_t>());
    std::cout << fmt::format("{:>3}. {}  [{}]\n     {}\n", e["rank"].get<std::size_t>(), e["command"].dump(), tried,
                             e["reason"].get<std::string>());
  }
  return kExitOk;
}

// load, frame, auto; DIR/auto.jsonl is the plain journal of what auto chose (`dualblock run` replays it).
int run_auto_command(const std::string& part, std::optional<std::size_t> tets, std::optional<double> tau,
                     const std::string& source, double time_limit, const std::string& out_dir, const CommonOptions& common) {
  Session session(session_options(common));
  nlohmann::json load = {{"cmd", "load"}, {"path", fs::absolute(part).string()}};
  if (tets) load["tets"] = *tets;
  nlohmann::json frame = {{"cmd", "frame"}};
  if (source == "file") frame["source"] = "file";
  if (tau) frame["tau"] = *tau;
  for (const nlohmann::json& c : {load, frame, nlohmann::json{{"cmd", "auto"}, {"time_limit", time_limit}}})
    if (auto ok = session.execute(c, fs::current_path()); !ok) return report_error(ok.error());
  const nlohmann::json report = session.report();
  const nlohmann::json& a = report.at("auto");
  if (!out_dir.empty()) {
    if (int rc = write_report(out_dir, report, &session.state()); rc != kExitOk) return rc;
    std::error_code ec;
    const fs::path dir = fs::absolute(out_dir);
    const fs::path rel = fs::relative(fs::absolute(part), dir, ec);
    load["path"] = (ec || rel.empty() ? fs::absolute(part) : rel).generic_string();
    std::string text = fmt::format("# dualblock auto {}: {} ({} sheets, {:.1f} s{})\n", part, a["status"].get<std::string>(),
                                   a["sheets"].get<std::size_t>(), a["seconds"].get<double>(),
                                   a.value("timed_out", false) ? ", stopped at its time limit" : "");
    text += load.dump() + "\n" + frame.dump() + "\n";
    for (const auto& c : a["commands"]) text += c.dump() + "\n";
    if (auto ok = write_file_atomically(dir / "auto.jsonl", text); !ok) return report_error(ok.error());
  }
  const int rc = a["status"] == "blocked" ? kExitOk : kExitNotBlocked;
  if (common.json) {
    std::cout << report.dump(2) << "\n";
    return rc;
  }
  std::cout << fmt::format("auto: {} with {} sheets in {:.1f} s ({} tried, {} accepted, {} backtracks)\n",
                           a["status"].get<std::string>(), a["sheets"].get<std::size_t>(), a["seconds"].get<double>(),
                           a["tried"].get<std::size_t>(), a["accepted"].get<std::size_t>(), a["backtracks"].get<std::size_t>());
  if (report.contains("validity"))
    std::cout << fmt::format("  valid: {}, violations: {}\n", report["validity"]["valid"].get<bool>(),
                             report["validity"]["violations"].size());
  if (report.contains("blocks"))
    std::cout << fmt::format("  blocks: {}, conforming: {}\n", report["blocks"]["count"].get<std::size_t>(),
                             report["blocks"]["conforming"].get<bool>());
  if (report.contains("hex"))
    std::cout << fmt::format("  hex: {} cells, {} inverted, min scaled Jacobian {:.3f}, covering: {}\n",
                             report["hex"]["cells"].get<std::size_t>(), report["hex"]["inverted"].get<std::size_t>(),
                             report["hex"]["min_scaled_jacobian"].get<double>(), report["hex"]["covering"].get<bool>());
  if (report.contains("blocks") && !report["blocks"]["angle_problems"].empty())
    std::cout << fmt::format("  {} block corners at 180 degrees or more (blocks.angle_problems): not blocked\n",
                             report["blocks"]["angle_problems"].size());
  if (!out_dir.empty()) std::cout << "  journal: " << (fs::path(out_dir) / "auto.jsonl").string() << "\n";
  return rc;
}

int run_demo(const std::string& out_dir, const CommonOptions& common) {
  const fs::path out = out_dir;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return report_error(input_error(out.string() + ": cannot create the folder: " + ec.message()));
  if (auto ok = write_file_atomically(out / kDemoModelName, kDemoModelGeo); !ok) return report_error(ok.error());
  if (auto ok = write_file_atomically(out / kDemoJournalName, kDemoJournal); !ok) return report_error(ok.error());
  if (!common.quiet && !common.json)
    std::cerr << "dualblock demo: blocking the embedded part (a block with a through hole) with "
              << (out / kDemoJournalName).string() << "\n";
  CommonOptions quiet_report = common;
  quiet_report.json = true;
  std::ostringstream captured;
  auto* old = std::cout.rdbuf(captured.rdbuf());
  const int rc = run_journal_command((out / kDemoJournalName).string(), out.string(), quiet_report);
  std::cout.rdbuf(old);
  if (rc != kExitOk) return rc;
  const nlohmann::json report = nlohmann::json::parse(captured.str());
  if (common.json) {
    std::cout << report.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << format_model_report(report);
  std::cout << "\nwritten in " << out.string() << "/:\n"
            << "  part.vtu part.msh part.cgns part.exo   the hex mesh (ParaView, gmsh, CFD and FEM solvers)\n"
            << "  blocks.vtk zones.vtk sheets.vtk   blocks, dual zones, sheets (ParaView)\n"
            << "  report.html report.json       the report (open report.html in a browser: blocks, hexes)\n"
            << "  demo.jsonl part.geo           the journal and the part: dualblock run " << (out / kDemoJournalName).string()
            << "\n"
            << "next: dualblock serve " << (out / kDemoModelName).string()
            << " (the interactive UI), or write your own journal (docs/journal.md)\n";
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"dualblock: user-guided block-structured hexahedral meshing from frame fields"};
  app.set_version_flag("--version", std::string("dualblock ") + DUALBLOCK_VERSION);
  app.require_subcommand(1);
  CommonOptions common;
  app.add_flag("--quiet,-q", common.quiet, "No progress on stderr");

  std::string model_path;
  std::optional<std::size_t> tets;
  std::optional<double> size;
  double feature_angle = 30.0;
  auto* info = app.add_subcommand("info", "Load a model, mesh it if it is CAD, and print its report");
  info->add_option("MODEL", model_path, "CAD (.step .stp .igs .iges .brep .geo) or mesh (.msh .vtk .mesh)")->required();
  const auto tets_range = CLI::Range(std::size_t(1), kMaxTets);
  auto* tets_opt = info->add_option("--tets", tets, "Target tet count when meshing CAD")->check(tets_range);
  info->add_option("--size", size, "Target element size when meshing CAD")->check(kFinite & CLI::PositiveNumber)->excludes(tets_opt);
  info->add_option("--feature-angle", feature_angle, "Dihedral angle (degrees) of a feature edge for meshes without geometry")
      ->check(kFinite & CLI::Range(0.0, 180.0));
  std::optional<double> smooth_angle;
  const char* smooth_help = "CAD curves whose surfaces meet at less than this (degrees, mean along the curve) are smooth "
                            "(default 30; `info --entities` gives each curve's angle)";
  info->add_option("--smooth-angle", smooth_angle, smooth_help)->check(kFinite & CLI::Range(0.0, 179.9));
  info->add_flag("--json", common.json, "Print the report as JSON");
  bool info_entities = false;
  info->add_flag("--entities", info_entities,
                 "List every geometric vertex (position), curve and surface (area, bounding box) by the ids the "
                 "validity messages use");

  std::string frame_source = "generate", frame_output, lines_output;
  auto* frame = app.add_subcommand("frame", "Compute (or read) the frame field of a model and its singularity graph");
  frame->add_option("MODEL", model_path, "CAD or mesh file")->required();
  auto* frame_tets = frame->add_option("--tets", tets, "Target tet count when meshing CAD")->check(tets_range);
  frame->add_option("--size", size, "Target element size when meshing CAD")->check(kFinite & CLI::PositiveNumber)->excludes(frame_tets);
  frame->add_option("--source", frame_source, "generate, or file (the frames stored in a GMDS .vtk)")
      ->check(CLI::IsMember({"generate", "file"}))
      ->capture_default_str();
  frame->add_option("--smooth-angle", smooth_angle, smooth_help)->check(kFinite & CLI::Range(0.0, 179.9));
  std::optional<double> frame_tau;
  frame->add_option("--tau", frame_tau, "MBO diffusion time, as a factor of the mean edge length squared (default 1)")
      ->check(kFinite & CLI::PositiveNumber);
  frame->add_option("-o,--output", frame_output, "Write the field as legacy VTK (axes per vertex, singular tets)");
  frame->add_option("--lines", lines_output, "Write the singular lines and points as VTK polylines");
  frame->add_flag("--json", common.json, "Print the report as JSON");

  std::string sheet_at, sheet_dir, sheet_output;
  bool sheet_boundary = false;
  auto* sheet = app.add_subcommand("sheet", "Trace one dual sheet from a point and a direction");
  sheet->add_option("MODEL", model_path, "CAD or mesh file")->required();
  sheet->add_option("--tets", tets, "Target tet count when meshing CAD")->check(tets_range);
  sheet->add_option("--at", sheet_at, "Start point X,Y,Z (world coordinates)")->required();
  auto* dir_opt = sheet->add_option("--dir", sheet_dir, "Requested sheet normal DX,DY,DZ (the closest frame axis is used)");
  sheet->add_flag("--boundary", sheet_boundary, "A boundary sheet on the surface nearest --at")->excludes(dir_opt);
  sheet->add_option("-o,--output", sheet_output, "Write the sheet's surface as legacy VTK");
  sheet->add_flag("--json", common.json, "Print the report as JSON");

  std::string scan_at, scan_dir;
  double scan_range = 0;
  std::optional<double> scan_step, scan_tau;
  auto* scan = app.add_subcommand("scan", "Trace one pick at a range of offsets along its axis: which offsets close");
  scan->add_option("MODEL", model_path, "CAD or mesh file")->required();
  scan->add_option("--tets", tets, "Target tet count when meshing CAD")->check(tets_range);
  scan->add_option("--tau", scan_tau, "MBO diffusion time of the field (see frame)")->check(kFinite & CLI::PositiveNumber);
  scan->add_option("--at", scan_at, "The pick X,Y,Z (world coordinates)")->required();
  scan->add_option("--dir", scan_dir, "Requested sheet normal DX,DY,DZ (the closest frame axis is the scan's line)")->required();
  scan->add_option("--range", scan_range, "Offsets from -RANGE to RANGE along the axis")->required()->check(kFinite & CLI::PositiveNumber);
  scan->add_option("--step", scan_step, "Between offsets (default: the picked tet's mean edge length)")->check(kFinite & CLI::PositiveNumber);
  scan->add_flag("--json", common.json, "Print the report as JSON");

  std::string journal, out_dir;
  auto* run = app.add_subcommand("run", "Run a journal (JSON lines of commands) and print the report");
  run->add_option("JOURNAL", journal, "Journal file (.jsonl)")->required();
  run->add_option("--out", out_dir, "Folder for report.json and exports");
  run->add_flag("--json", common.json, "Print the report as JSON");
  auto* run_tets = run->add_option("--tets", common.replay_tets,
                                   "Mesh every model the journal loads with this many tets (the journal's own count otherwise)")
                       ->check(tets_range);
  run->add_option("--tets-scale", common.replay_tets_scale,
                  "Mesh every model the journal loads with its count (or the count its size gives) times this")
      ->check(kFinite & CLI::Range(0.01, 100.0))
      ->excludes(run_tets);

  std::string suggest_journal;
  auto* suggest = app.add_subcommand("suggest", "Run a journal, then list the sheets to add or remove next, each tried");
  suggest->add_option("JOURNAL", suggest_journal, "Journal file (.jsonl)")->required();
  suggest->add_flag("--json", common.json, "Print the report as JSON (its 'suggestions' key)");

  std::string auto_part, auto_out;
  std::optional<std::size_t> auto_tets;
  std::optional<double> auto_tau;
  double auto_time = 120;
  std::string auto_source = "generate";
  auto* autob = app.add_subcommand("auto", "Block a part with no picks: suggested sheets, tried and kept when they help");
  autob->add_option("PART", auto_part, "CAD or mesh file")->required();
  autob->add_option("--tets", auto_tets, "Target tet count when meshing CAD")->check(tets_range);
  autob->add_option("--tau", auto_tau, "MBO diffusion time of the field (see frame)")->check(kFinite & CLI::PositiveNumber);
  autob->add_option("--source", auto_source, "generate the field, or file (the frames stored in a GMDS .vtk)")
      ->check(CLI::IsMember({"generate", "file"}))
      ->capture_default_str();
  autob->add_option("--time-limit", auto_time, "Seconds the search may take (default 120)")
      ->check(kFinite & CLI::Range(0.001, 3600.0));
  autob->add_option("--out", auto_out, "Folder for auto.jsonl (the journal of the sheets chosen) and the report");
  autob->add_flag("--json", common.json, "Print the report as JSON");

  std::string demo_out = "dualblock-demo";
  auto* demo = app.add_subcommand("demo", "Run the pipeline on the embedded default part");
  demo->add_option("--out", demo_out, "Output folder")->capture_default_str();
  demo->add_flag("--json", common.json, "Print the report as JSON");

  // serve: the browser UI over one session (apps/server).
  dualblock::server::ServerOptions serve_options;
  std::string serve_open;
  auto* serve = app.add_subcommand("serve", "Serve the interactive browser UI over one session");
  serve->add_option("MODEL_OR_JOURNAL", serve_open, "A model (loaded, then its frame field) or a journal (.jsonl) to run first");
  serve->add_option("--port", serve_options.port, "TCP port (0: any free port)")->capture_default_str()->check(CLI::Range(0, 65535));
  serve->add_option("--host", serve_options.host, "Address to bind (loopback by default)")->capture_default_str();
  serve->add_option("--dir", serve_options.work_dir, "Working folder: loads and exports stay inside it (default: the current folder)");
  serve->add_option("--web", serve_options.web_dir, "Folder of the built UI (default: found in the build tree)");
  std::string serve_journal;
  serve->add_option("--journal", serve_journal,
                    "Where the session writes its journal as it goes (default: dualblock-session-DATE-TIME.jsonl in "
                    "the working folder); resume with dualblock run");

  // Model scripts: every command that loads a model takes them.
  for (CLI::App* sub : {info, frame, sheet, scan, run, demo, serve, suggest, autob}) {
    sub->add_flag("--trust-geo", common.trust_geo,
                  "Let a .geo run shell commands and read files outside its folder (refused otherwise)");
    sub->add_option("--geo-time-limit", common.geo_time_limit_s,
                    "Seconds a .geo may take to be read before it is stopped (0: no limit; default 60)")
        ->check(kFinite & CLI::Range(0.0, 1e6));
    sub->add_option("--optimise", common.optimise,
                    "Tet optimisation of a CAD mesh: gmsh (gmsh's own; an extra pass when a flat tet survives it; "
                    "default), extra (the extra pass always), none")
        ->check(CLI::IsMember({"gmsh", "extra", "none"}));
    sub->add_flag("--no-heal", common.no_heal,
                  "Keep CAD defects as read (default: OCC's healing is tried on coincident vertices, tiny curves and faces)");
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitUsage;
  }

  try {
    if (*info) return run_info(model_path, tets, size, feature_angle, smooth_angle, info_entities, common);
    if (*frame)
      return run_frame(model_path, tets, size, smooth_angle, frame_source, frame_tau, frame_output, lines_output, common);
    if (*sheet) {
      if (!sheet_boundary && sheet_dir.empty()) return report_error({ErrorKind::usage, "give --dir DX,DY,DZ or --boundary"});
      return run_sheet(model_path, tets, sheet_at, sheet_dir, sheet_boundary, sheet_output, common);
    }
    if (*scan) return run_scan(model_path, tets, scan_tau, scan_at, scan_dir, scan_range, scan_step, common);
    if (*run) return run_journal_command(journal, out_dir, common);
    if (*suggest) return run_suggest_command(suggest_journal, common);
    if (*autob) return run_auto_command(auto_part, auto_tets, auto_tau, auto_source, auto_time, auto_out, common);
    if (*demo) return run_demo(demo_out, common);
    if (*serve) {
      if (!serve_open.empty()) serve_options.open = serve_open;
      serve_options.session = session_options(common);
      // Every accepted command is on disk before the UI hears back: an interrupted session resumes.
      fs::path journal_path = serve_journal;
      if (journal_path.empty()) {
        const std::time_t now = std::time(nullptr);
        char stamp[32];
        std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
        journal_path = fmt::format("dualblock-session-{}.jsonl", stamp);
      }
      const fs::path work = serve_options.work_dir.empty() ? fs::current_path() : serve_options.work_dir;
      if (journal_path.is_relative()) journal_path = work / journal_path;
      remove_stale_temporaries(work);  // what exports killed before their rename left (kill -9)
      // A journal is never appended to another session's, and an unwritable one is told now, not at
      // the first command.
      if (fs::exists(journal_path))
        return report_error({ErrorKind::usage, fmt::format("{}: the journal exists; give another --journal (serve {} "
                                                           "replays it first)",
                                                           journal_path.string(), journal_path.string())});
      if (auto ok = write_file_atomically(journal_path, ""); !ok) return report_error(ok.error());
      serve_options.session.journal_path = journal_path;
      if (!common.quiet)
        std::cerr << "journal: " << journal_path.string() << " (resume with dualblock run " << journal_path.string()
                  << ")\n";
      const int rc = dualblock::server::run_server(serve_options);
      // It returns only when the start failed: no journal of a session that never served is left.
      std::error_code ec;
      fs::remove(journal_path, ec);
      return rc;
    }
  } catch (const std::exception& e) {
    return report_error(internal_error(std::string("unexpected failure: ") + e.what()));
  } catch (...) {
    return report_error(internal_error("unexpected failure"));
  }
  return kExitUsage;
}
