// The session's `suggest` and `auto` commands (assist stage) and their report keys.
#include <algorithm>
#include <chrono>

#include <fmt/format.h>

#include "dualblock/session/report.h"
#include "dualblock/session/session.h"

namespace dualblock {

namespace {
constexpr double kMaxAutoSeconds = 3600;  // `time_limit` bound: no command runs for hours
}

std::vector<AssistSheet> Session::assist_sheets() const {
  std::vector<AssistSheet> out;
  for (const SessionSheet& s : state_.sheets) out.push_back({s.id, s.command, s.sheet});
  return out;
}

Status Session::run_suggest(const nlohmann::json& command) {
  if (!state_.model) return input_error("'suggest': no model is loaded (run 'load' first)");
  if (!state_.frames) return input_error("'suggest': no frame field (run 'frame' first)");
  options_.callbacks.report_progress("suggest", -1);
  SuggestOptions options;
  options.try_them = command.value("try", true);
  auto stage = std::make_shared<SuggestStage>();
  stage->command = command;
  stage->result = suggest_sheets(tracer(), assist_sheets(), state_.blocks ? &state_.blocks->blocks : nullptr, options);
  for (const SessionSheet& s : state_.sheets) stage->sheet_ids.push_back(s.id);
  stage->frames = state_.frames.get();
  state_.suggest = std::move(stage);
  options_.callbacks.report_progress("suggest", 1);
  return Ok{};
}

// The verdict keys of blocks and a 3-cell hex mesh of these sheets; the state is put back after.
AutoVerdict Session::verify_sheets(const std::vector<AssistSheet>& sheets) {
  SessionState saved = state_;
  struct Restore {
    Session& s;
    SessionState& saved;
    ~Restore() { s.state_ = std::move(saved); }
  } restore{*this, saved};
  state_.sheets.clear();
  for (const AssistSheet& a : sheets) state_.sheets.push_back({a.id, a.command, a.sheet});
  state_.check.reset(), state_.blocks.reset(), state_.hex.reset();
  AutoVerdict v;
  v.checked = true;
  if (auto ok = run_check(nlohmann::json::object()); !ok || !state_.check->validity.valid) return v;
  v.valid = true;
  if (auto ok = run_blocks(); !ok) {
    v.failure = ok.error().message;
    return v;
  }
  v.structure = std::shared_ptr<const BlockStructure>(state_.blocks, &state_.blocks->blocks);
  const nlohmann::json blocks = blocks_report(state_.blocks->blocks);
  v.conforming = blocks.at("conforming").get<bool>();
  v.blocks = blocks.at("count").get<std::size_t>();
  v.problems = blocks.at("problems").size();
  v.flat_angles = state_.blocks->angle_problems.size();
  if (!v.conforming) return v;
  if (auto ok = run_hex({{"cells", 3}}); !ok) {
    v.failure = ok.error().message;
    return v;
  }
  const nlohmann::json hex = hex_report(*state_.hex);
  v.inverted = hex.at("inverted").get<std::size_t>();
  v.covering = hex.at("covering").get<bool>();
  v.min_scaled_jacobian = hex.value("min_scaled_jacobian", 0.0);
  return v;
}

Status Session::run_auto(const nlohmann::json& command) {
  if (!state_.model) return input_error("'auto': no model is loaded (run 'load' first)");
  if (!state_.frames) return input_error("'auto': no frame field (run 'frame' first)");
  const auto start = std::chrono::steady_clock::now();
  AutoOptions options;
  options.time_limit_s = command.value("time_limit", 120.0);
  if (!(options.time_limit_s <= kMaxAutoSeconds))
    return input_error(fmt::format("'auto': 'time_limit' {:g} is over the limit of {:g} seconds", options.time_limit_s, kMaxAutoSeconds));
  // The stages the search runs report as "auto" (a cancel still stops them), their warnings unsaid.
  const Callbacks outer = options_.callbacks;
  auto fraction = std::make_shared<double>(0.0);
  struct Put {
    Session& s;
    Callbacks outer;
    ~Put() { s.options_.callbacks = outer; }
  } put{*this, outer};
  options_.callbacks.progress = [outer, fraction](const std::string&, double) { outer.report_progress("auto", *fraction); };
  options_.callbacks.log = nullptr;
  AutoCallbacks callbacks;
  callbacks.verify = [this](const std::vector<AssistSheet>& sheets) { return verify_sheets(sheets); };
  callbacks.progress = [outer, fraction](double f, const std::string&) {
    *fraction = f;
    outer.report_progress("auto", f);
  };
  auto stage = std::make_shared<AutoStage>();
  stage->command = command;
  stage->time_limit_s = options.time_limit_s;
  outer.report_progress("auto", 0);
  stage->search = auto_search(tracer(), assist_sheets(), options, callbacks);
  if (auto ok = finish_auto(*stage); !ok) return ok;
  stage->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  state_.auto_run = std::move(stage);
  outer.report_progress("auto", 1);
  return Ok{};
}

// The chosen sheets become the session's (the ones it had keep their ids), then check, blocks and the
// final hex mesh (the default size; 3 cells a block edge when that one is not clean). `blocked` only
// from the verdict keys of that state.
Status Session::finish_auto(AutoStage& stage) {
  std::vector<SessionSheet> sheets;
  for (const AssistSheet& a : stage.search.sheets) {
    auto it = std::find_if(state_.sheets.begin(), state_.sheets.end(), [&](const SessionSheet& s) { return s.id == a.id; });
    if (it != state_.sheets.end() && it->command == a.command) sheets.push_back(*it);
    else sheets.push_back({state_.next_sheet_id++, a.command, a.sheet});
    stage.commands.push_back(a.command);
  }
  state_.sheets = std::move(sheets);
  state_.check.reset(), state_.blocks.reset(), state_.hex.reset();
  stage.status = "partial";
  if (auto ok = run_check(nlohmann::json::object()); !ok) return ok;
  stage.commands.push_back({{"cmd", "check"}});
  if (!state_.check->validity.valid || !run_blocks()) return Ok{};
  stage.commands.push_back({{"cmd", "blocks"}});
  const nlohmann::json blocks = blocks_report(state_.blocks->blocks);
  if (!blocks.at("conforming").get<bool>()) return Ok{};
  // A block corner at 180 degrees or more: its hexes degrade without bound as they are refined.
  const bool flat = !state_.blocks->angle_problems.empty();
  auto clean = [&] {
    const nlohmann::json hex = hex_report(*state_.hex);
    return hex.at("inverted").get<std::size_t>() == 0 && hex.at("covering").get<bool>();
  };
  for (const nlohmann::json& hex : {nlohmann::json{{"cmd", "hex"}}, nlohmann::json{{"cmd", "hex"}, {"cells", 3}}}) {
    const auto kept_blocks = state_.blocks;
    if (!run_hex(hex)) {
      state_.blocks = kept_blocks;
      continue;
    }
    if (clean()) {
      stage.commands.push_back(hex);
      if (!flat) stage.status = "blocked";
      return Ok{};
    }
  }
  state_.hex.reset();
  return Ok{};
}

nlohmann::json suggestions_report(const SuggestStage& stage) {
  const SuggestResult& r = stage.result;
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t i = 0; i < r.suggestions.size(); ++i) {
    const SheetSuggestion& s = r.suggestions[i];
    nlohmann::json e = {{"rank", i + 1}, {"command", s.command}, {"source", s.source}, {"rule", s.rule},
                        {"reason", s.reason}, {"priority", s.priority}};
    if (s.replaces) e["replaces"] = s.replaces;
    if (s.trial.tried)
      e["trial"] = {{"status", s.trial.status}, {"message", s.trial.message}, {"tets", s.trial.tets},
                    {"violations", s.trial.violations}, {"valid", s.trial.valid}, {"score", s.trial.score}};
    list.push_back(std::move(e));
  }
  return {{"sheets", stage.sheet_ids}, {"violations", r.violations}, {"valid", r.valid}, {"score", r.score},
          {"tried", r.tried}, {"seconds", r.seconds}, {"list", std::move(list)}};
}

nlohmann::json auto_report(const AutoStage& stage) {
  const AutoResult& r = stage.search;
  nlohmann::json moves = nlohmann::json::array();
  for (const AutoMove& m : r.moves)
    moves.push_back({{"kind", m.kind}, {"command", m.command}, {"reason", m.reason}, {"score", m.score}});
  return {{"status", stage.status}, {"tried", r.tried}, {"accepted", r.accepted}, {"backtracks", r.backtracks},
          {"rounds", r.rounds}, {"seconds", stage.seconds}, {"search_seconds", r.seconds},
          {"time_limit", stage.time_limit_s}, {"timed_out", r.timed_out}, {"sheets", r.sheets.size()},
          {"commands", stage.commands}, {"moves", std::move(moves)}};
}

}  // namespace dualblock
