#pragma once
// `auto`: blocking with no picks. A greedy search over the suggestions (suggest_sheets) with
// backtracking: each round tries every suggestion on the current sheets, takes the one that lowers the
// check's score most (once the structure is valid: the one whose blocks and hex mesh are best), and
// when none helps takes back the last move and bans it. Bounded in time; the best state is kept.
#include <functional>
#include <string>
#include <vector>

#include "dualblock/assist/suggest_sheets.h"

namespace dualblock {

// What blocks and a coarse hex mesh of a valid set of sheets gave, read from the session's verdicts.
struct AutoVerdict {
  bool checked = false;  // blocks (and hex) ran
  bool valid = false, conforming = false, covering = false;
  std::size_t inverted = 0, blocks = 0, problems = 0;  // problems: blocks' conformity problems
  // Block corners at 180 degrees or more (blocks.angle_problems): no hex mesh of such a block stays
  // valid as it is refined, so a structure with one is not blocked whatever its hexes at 3 cells.
  std::size_t flat_angles = 0;
  double min_scaled_jacobian = 0;
  std::string failure;  // why blocks or hex failed, when they did
  std::shared_ptr<const BlockStructure> structure;  // when blocks ran: their problems give suggestions
  bool blocked() const { return checked && valid && conforming && covering && inverted == 0 && flat_angles == 0; }
  // 0 when blocked; otherwise larger the further from it (problems, inverted hexes, coverage, failure).
  double badness() const;
};

struct AutoOptions {
  double time_limit_s = 120;
  std::size_t max_sheets = 64;
  std::size_t verify_per_round = 8;  // valid candidates meshed per round, best check scores first
  SuggestOptions suggest;
};

struct AutoCallbacks {
  // Blocks and hex of the sheets (ids as given): the caller's pipeline, so the verdict is its own.
  std::function<AutoVerdict(const std::vector<AssistSheet>&)> verify;
  std::function<void(double fraction, const std::string& what)> progress;  // may be empty
};

struct AutoMove {
  std::string kind;  // "add", "remove", "replace", "escape" (from a valid state the blocks fault), "undo" (a backtrack)
  nlohmann::json command;
  std::string reason;
  double score = 0;  // the check's score after it
};

struct AutoResult {
  std::vector<AssistSheet> sheets;  // the best state's: the initial sheets kept, then the added ones in order
  AutoVerdict verdict;              // of the best state (checked only when it was valid)
  bool valid = false;
  std::size_t violations = 0;
  std::size_t tried = 0, accepted = 0, backtracks = 0, rounds = 0;
  bool timed_out = false;
  double seconds = 0;
  std::vector<AutoMove> moves;
};

// Deterministic up to the time limit (a search cut short by it depends on the machine's speed).
// Cost per round: one trace (cached) and one check per suggestion, and verify_per_round verifies.
AutoResult auto_search(const SheetTracer& in, std::vector<AssistSheet> initial, const AutoOptions& options,
                       const AutoCallbacks& callbacks);

}  // namespace dualblock
