#pragma once
// The vocabulary of the assist stage: a sheet of the current state, a suggested command, what trying
// it gave, and the helpers the sources share.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dualblock/assist/trace_command.h"
#include "dualblock/dual/dual_structure.h"

namespace dualblock {

// A sheet of the state suggestions are made for: its session id, its command and the traced sheet.
struct AssistSheet {
  std::uint32_t id = 0;
  nlohmann::json command;
  std::shared_ptr<const DualSheet> sheet;
};

// What trying a suggestion gave: the sheet traced (closed or stopped), and the validity of the
// sheets with it added (or, for remove_sheet, without that sheet).
struct SuggestionTrial {
  bool tried = false;
  std::string status;       // "closed", "stopped", "error" (the command cannot run: `message` says why)
  std::string message;      // the first stop or the error
  std::size_t tets = 0;     // tets the sheet crosses
  std::size_t violations = 0;  // violations of rules 1-11 after
  bool valid = false;          // no violation after
  double score = 0;            // score_sheet_set after: lower is better
};

struct SheetSuggestion {
  nlohmann::json command;  // ready to run: sheet, boundary_sheet, plane_sheet or remove_sheet
  std::string source;      // "rule N" (a violation), "feature" (the part's faces and curves), "blocks"
  int rule = 0;            // the rule of the violation it addresses (0: none)
  std::string reason;      // plain words: which violation or which feature
  double priority = 0;     // before trying (higher first): the order suggestions are tried in
  std::vector<std::uint32_t> curves;  // concave curves it mirrors (feature suggestions)
  bool starting = true;        // one of the sheets an expert starts from (feature sheets; `auto` seeds with them)
  std::uint32_t replaces = 0;  // a sheet to remove first (a stopped sheet picked again with snap); 0: none
  SuggestionTrial trial;
};

// Mean edge length over the mesh. Cost: O(#E).
double mean_edge_length(const TetMesh& mesh);

// The frame's three axes (unit) at the mesh vertex nearest p in the tet containing it.
std::array<Vec3, 3> frame_axes_at(const SheetTracer& in, const Vec3& p);

// p when it lies in the part, else the first of p + t (toward - p), t = 1/4, 1/2, 3/4, 1, that does.
std::optional<Vec3> inside_point(const TetLocator& locator, const Vec3& p, const Vec3& toward);

// [x, y, z] rounded to 6 significant digits of `scale` (the part's size): short journal lines.
nlohmann::json point_json(const Vec3& p, double scale);
// A unit direction rounded to 4 decimals.
nlohmann::json direction_json(const Vec3& d);

// "(x, y, z)" for messages; a direction with 3 decimals.
std::string point_words(const Vec3& p);
std::string direction_words(const Vec3& d);

}  // namespace dualblock
