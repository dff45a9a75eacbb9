#include "dualblock/assist/auto_search.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include <fmt/format.h>

namespace dualblock {

double AutoVerdict::badness() const {
  if (blocked()) return 0;
  if (!checked || !failure.empty()) return 1000;
  return 1 + static_cast<double>(problems) + (inverted ? 10 + 0.01 * static_cast<double>(inverted) : 0) + (covering ? 0 : 5) +
         (conforming ? 0 : 5) + 0.5 * static_cast<double>(flat_angles);
}

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kMaxSideways = 3;
constexpr int kMaxEscapes = 16;

struct Move {
  SheetSuggestion suggestion;
  std::vector<AssistSheet> before;  // the state it was applied to
  std::uint32_t next_id_before = 1;
};

struct Search {
  const SheetTracer& in;
  const AutoOptions& options;
  const AutoCallbacks& callbacks;
  Clock::time_point start = Clock::now();
  TraceCache cache;
  std::vector<AssistSheet> sheets;
  std::uint32_t next_id = 1;
  std::vector<Move> history;
  std::set<std::string> tabu;  // moves taken back: never again
  std::map<std::string, AutoVerdict> verdicts;  // by the sheets' commands
  AutoResult result;
  double best_rank[3] = {INFINITY, INFINITY, INFINITY};
  int sideways_run = 0;  // sideways moves in a row (kMaxSideways at most)
  int escapes = 0;       // moves out of a dead end (kMaxEscapes at most)

  double elapsed() const { return std::chrono::duration<double>(Clock::now() - start).count(); }
  bool out_of_time() const { return elapsed() > options.time_limit_s; }

  SheetSetScore score(const std::vector<AssistSheet>& s) const {
    std::vector<SheetRef> refs;
    for (const AssistSheet& a : s) refs.push_back({a.id, a.sheet.get()});
    return score_sheet_set(in.mesh, in.geometry, in.singularities, refs, options.suggest.validity);
  }
  static std::string key_of(const std::vector<AssistSheet>& s) {
    std::string k;
    for (const AssistSheet& a : s) k += a.command.dump() + "\n";
    return k;
  }
  static std::string move_key(const SheetSuggestion& s, const std::vector<AssistSheet>& state) {
    if (s.command["cmd"] != "remove_sheet") return "add " + s.command.dump();
    for (const AssistSheet& a : state)
      if (a.id == s.command["id"].get<std::uint32_t>()) return "remove " + a.command.dump();
    return "remove ?";
  }
  const AutoVerdict& verify(const std::vector<AssistSheet>& s) {
    const std::string key = key_of(s);
    auto it = verdicts.find(key);
    if (it == verdicts.end()) it = verdicts.emplace(key, callbacks.verify(s)).first;
    return it->second;
  }
  void progress(const std::string& what) {
    if (callbacks.progress) callbacks.progress(std::min(1.0, elapsed() / options.time_limit_s), what);
  }

  // Keeps the state when it is the best so far: blocked first, then the verdict, then the check.
  void consider(const SheetSetScore& now, const AutoVerdict* verdict) {
    const double rank[3] = {verdict && verdict->blocked() ? 0.0 : 1.0, verdict ? verdict->badness() : INFINITY, now.score};
    if (!std::lexicographical_compare(rank, rank + 3, best_rank, best_rank + 3)) return;
    std::copy(rank, rank + 3, best_rank);
    result.sheets = sheets;
    result.valid = now.valid;
    result.violations = now.violations;
    result.verdict = verdict ? *verdict : AutoVerdict{};
  }

  void apply(const SheetSuggestion& s, const std::shared_ptr<const DualSheet>& traced, double score_after, const char* kind) {
    history.push_back({s, sheets, next_id});
    const bool removal = s.command["cmd"] == "remove_sheet";
    const std::uint32_t gone = removal ? s.command["id"].get<std::uint32_t>() : s.replaces;
    std::vector<AssistSheet> kept;
    for (AssistSheet& a : sheets)
      if (a.id != gone) kept.push_back(std::move(a));
    sheets = std::move(kept);
    if (!removal) sheets.push_back({next_id++, s.command, traced});
    result.moves.push_back({kind, s.command, s.reason, score_after});
    ++result.accepted;
  }

  void seed();
  bool round();
};

// From no sheet: every closed starting feature sheet that adds no side-by-side or stopped sheet, then each
// dropped again whose removal lowers the violations.
void Search::seed() {
  SuggestOptions o = options.suggest;
  o.try_them = false;
  const SuggestResult s = suggest_sheets(in, sheets, nullptr, o, &cache);
  SheetSetScore now = score(sheets);
  for (const SheetSuggestion& sug : s.suggestions) {
    if (sug.source != "feature" || !sug.starting || out_of_time()) continue;
    SheetSuggestion pick = sug;
    auto traced = cached_trace(in, pick.command, cache);
    ++result.tried;
    if (traced && traced->status == SheetStatus::stopped && pick.command["cmd"] == "sheet") {
      pick.command["snap"] = std::round(options.suggest.snap_edges * mean_edge_length(in.mesh) * 1e4) / 1e4;
      pick.reason += " (snapped)";
      traced = cached_trace(in, pick.command, cache);
      ++result.tried;
    }
    // The field runs elsewhere (a prism's sides): the plane itself, when it closes.
    if (traced && pick.command["cmd"] == "sheet" && traced->start_angle_deg > options.suggest.plane_beyond_deg) {
      SheetSuggestion plane = sug;
      plane.command = {{"cmd", "plane_sheet"}, {"at", sug.command["at"]}, {"normal", sug.command["dir"]}};
      plane.reason += " (as a plane)";
      auto flat = cached_trace(in, plane.command, cache);
      ++result.tried;
      if (flat && flat->status == SheetStatus::closed) pick = plane, traced = flat;
    }
    if (!traced || traced->status != SheetStatus::closed) continue;
    std::vector<AssistSheet> with = sheets;
    with.push_back({next_id, pick.command, traced});
    const SheetSetScore after = score(with);
    auto heavy = [](const SheetSetScore& x) {
      std::size_t n = 0;
      for (const Violation& v : x.validity->violations) n += v.rule == 7 || v.rule == 8;
      return n;
    };
    if (heavy(after) > heavy(now)) continue;
    apply(pick, traced, after.score, "add");
    now = after;
  }
  for (std::size_t i = sheets.size(); i-- > 0 && !out_of_time();) {
    std::vector<AssistSheet> without = sheets;
    without.erase(without.begin() + static_cast<std::ptrdiff_t>(i));
    const SheetSetScore after = score(without);
    ++result.tried;
    if (after.violation_score < now.violation_score) {
      SheetSuggestion drop;
      drop.command = {{"cmd", "remove_sheet"}, {"id", sheets[i].id}};
      drop.reason = "the starting set is better without it";
      apply(drop, nullptr, after.score, "remove");
      now = after;
    }
  }
}

// One move: the best suggestion that improves the state, else a step back. False when nothing is left.
bool Search::round() {
  ++result.rounds;
  const SheetSetScore now = score(sheets);
  const AutoVerdict* verdict = now.valid ? &verify(sheets) : nullptr;
  consider(now, verdict);
  if (verdict && verdict->blocked()) return false;
  progress(fmt::format("round {}: {} sheets, {} violations", result.rounds, sheets.size(), now.violations));
  SuggestOptions o = options.suggest;
  o.max_suggestions = std::numeric_limits<std::size_t>::max();
  SuggestResult s = suggest_sheets(in, sheets, verdict ? verdict->structure.get() : nullptr, o, &cache);
  result.tried += s.tried;
  // Valid but not blocked: taking a sheet away is a move too (each tried as the suggestions are).
  if (verdict)
    for (const AssistSheet& a : sheets) {
      SheetSuggestion drop;
      drop.command = {{"cmd", "remove_sheet"}, {"id", a.id}};
      drop.reason = fmt::format("valid, not blocked: without sheet {}", a.id);
      std::vector<AssistSheet> without = sheets;
      std::erase_if(without, [&](const AssistSheet& x) { return x.id == a.id; });
      const SheetSetScore after = score(without);
      ++result.tried;
      drop.trial = {true, "removed", "", 0, after.violations, after.valid, after.score};
      s.suggestions.push_back(std::move(drop));
    }
  auto usable = [](const SheetSuggestion& x) { return x.trial.status == "closed" || x.trial.status == "removed"; };
  std::stable_sort(s.suggestions.begin(), s.suggestions.end(), [&](const SheetSuggestion& a, const SheetSuggestion& b) {
    if (usable(a) != usable(b)) return usable(a);
    return usable(a) && a.trial.score < b.trial.score;
  });
  const SheetSuggestion* chosen = nullptr;
  const SheetSuggestion* sideways = nullptr;
  double chosen_score = now.score;
  std::size_t verified = 0;
  double best_badness = verdict ? verdict->badness() : INFINITY;
  for (const SheetSuggestion& sug : s.suggestions) {
    if (out_of_time()) break;
    const SuggestionTrial& t = sug.trial;
    if (!t.tried || (t.status != "closed" && t.status != "removed") || tabu.count(move_key(sug, sheets))) continue;
    if (t.status == "closed" && sheets.size() >= options.max_sheets) continue;
    if (!verdict) {
      if (t.score < chosen_score - 1e-9) chosen = &sug, chosen_score = t.score;
      // While no three sheets meet, one sheet rarely changes the score: the best added sheet is taken
      // anyway, a few times in a row (a sideways move).
      if (!sideways && now.dual->nodes.empty() && t.status == "closed" && sideways_run < kMaxSideways &&
          t.score <= now.score + kSheetWeight + 1e-9)
        sideways = &sug;
      continue;
    }
    // Valid now: candidates that stay valid, meshed in the order of their check scores (the list's).
    if (!t.valid || verified >= options.verify_per_round) continue;
    ++verified;
    std::vector<AssistSheet> next = sheets;
    const auto traced = t.status == "closed" ? cached_trace(in, sug.command, cache) : nullptr;
    const std::uint32_t gone = sug.command["cmd"] == "remove_sheet" ? sug.command["id"].get<std::uint32_t>() : sug.replaces;
    std::erase_if(next, [&](const AssistSheet& a) { return a.id == gone; });
    if (traced) next.push_back({next_id, sug.command, traced});
    const double b = verify(next).badness();
    if (b < best_badness) chosen = &sug, best_badness = b, chosen_score = t.score;
  }
  // Valid, not blocked, and no valid neighbour is better: leave through the best sheet the blocks ask for
  // (the check's score decides the next moves; the valid state stays the best one seen). Each such move
  // is made once.
  // Stuck with nothing to take back either: the best sheet not yet tried this way, once.
  const char* kind = nullptr;
  for (int pass = 0; pass < 2 && !chosen && escapes < kMaxEscapes; ++pass) {
    if (pass == 0 && !verdict) continue;
    if (pass == 1 && (!history.empty() || sideways)) break;
    for (const SheetSuggestion& sug : s.suggestions)
      if ((pass == 1 || sug.source == "blocks") && sug.trial.status == "closed" && !tabu.count(move_key(sug, sheets)) &&
          sheets.size() < options.max_sheets) {
        chosen = &sug, chosen_score = sug.trial.score, kind = "escape";
        tabu.insert(move_key(sug, sheets));
        ++escapes;
        break;
      }
  }
  if (!chosen && sideways) {
    chosen = sideways, chosen_score = sideways->trial.score;
    ++sideways_run;
  } else if (chosen) {
    sideways_run = 0;
  }
  if (chosen) {
    if (!kind) kind = chosen->command["cmd"] == "remove_sheet" ? "remove" : chosen->replaces ? "replace" : "add";
    apply(*chosen, chosen->trial.status == "closed" ? cached_trace(in, chosen->command, cache) : nullptr, chosen_score, kind);
    return true;
  }
  if (history.empty()) return false;
  // Nothing helps: take the last move back and never make it again from here on.
  Move last = std::move(history.back());
  history.pop_back();
  tabu.insert(move_key(last.suggestion, last.before));
  sheets = std::move(last.before);
  next_id = last.next_id_before;
  ++result.backtracks;
  result.moves.push_back({"undo", last.suggestion.command, "nothing improved after it", score(sheets).score});
  return true;
}

}  // namespace

AutoResult auto_search(const SheetTracer& in, std::vector<AssistSheet> initial, const AutoOptions& options,
                       const AutoCallbacks& callbacks) {
  Search search{in, options, callbacks};
  search.sheets = std::move(initial);
  for (const AssistSheet& a : search.sheets) search.next_id = std::max(search.next_id, a.id + 1);
  if (search.sheets.empty()) search.seed();
  while (!search.out_of_time() && search.round()) {
  }
  search.result.timed_out = search.out_of_time();
  // The state reached last may be the best one: it was not looked at when time ran out.
  if (search.result.timed_out) {
    const SheetSetScore now = search.score(search.sheets);
    search.consider(now, nullptr);
  }
  search.result.seconds = search.elapsed();
  return search.result;
}

}  // namespace dualblock
