#pragma once
// `suggest`: a ranked list of commands ready to run, each with its reason and what trying it gave.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "dualblock/assist/feature_sheets.h"
#include "dualblock/assist/score_sheets.h"
#include "dualblock/assist/suggestion.h"
#include "dualblock/blocks/block_structure.h"

namespace dualblock {

struct SuggestOptions {
  bool try_them = true;              // trace each and check the sheets with it
  std::size_t max_tries = 200;       // bound on the suggestions tried (by priority)
  std::size_t max_suggestions = 40;  // bound on the list returned
  double plane_beyond_deg = 15;      // a feature sheet whose field axis is farther is suggested as a plane_sheet too
  double snap_edges = 6;             // a field sheet that stops is tried again with snap this many edges
  ValidityOptions validity;
  FeatureSheetOptions features;
};

// Traced sheets by command (its JSON text): a search meets the same suggestions round after round.
struct TraceCache {
  std::map<std::string, std::shared_ptr<const DualSheet>> sheets;
  std::map<std::string, std::string> errors;
  std::vector<SheetSuggestion> features;  // feature_sheets of the model, once
  bool have_features = false;
};

struct SuggestResult {
  std::vector<SheetSuggestion> suggestions;  // ranked: closed and lower score after first, then priority
  std::size_t violations = 0;  // of the sheets as they are
  bool valid = false;
  double score = 0;
  std::size_t tried = 0;       // suggestions traced and checked
  double seconds = 0;
};

// Sources: the feature sheets (feature_sheets) not already in `sheets` (an existing sheet passes within
// an edge of the pick with its normal within 25 degrees, or a boundary sheet on the same surface), the
// violations of `sheets` (violation_sheets), and, with `blocks`, the blocks whose corner is flat or
// inverted next to a concave curve (its mirror sheets first) and sheets through the middle of the 4
// worst such blocks along the frame's axes (source "blocks"). Duplicates (same command) are merged.
// Tried: a closed sheet scores the sheets with it; a stopped one scores too (rule 8 weighs on it), and a
// stopped field sheet is suggested again with `snap` (SuggestOptions::snap_edges), and a feature sheet
// whose frame axis is more than plane_beyond_deg from its direction as a `plane_sheet`; tried in turn.
// Cost: O(#T) per feature level once (cached), then one trace and one check per suggestion tried.
SuggestResult suggest_sheets(const SheetTracer& in, const std::vector<AssistSheet>& sheets, const BlockStructure* blocks,
                             const SuggestOptions& options = {}, TraceCache* cache = nullptr);

// The sheet of a command through the cache (traced on a miss); null with `error` set when it fails.
std::shared_ptr<const DualSheet> cached_trace(const SheetTracer& in, const nlohmann::json& command, TraceCache& cache,
                                              std::string* error = nullptr);

// The sheets after a suggestion: the command's sheet added (as id `next_id`), or the named one removed.
std::vector<SheetRef> sheets_after(const std::vector<AssistSheet>& sheets, const SheetSuggestion& s,
                                   const DualSheet* traced, std::uint32_t next_id);

}  // namespace dualblock
