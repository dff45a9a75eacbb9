#pragma once
// How far a set of sheets is from a valid dual structure: its zones and validity, as `check` builds
// them, summed into one number the suggestions and the search compare.
#include <memory>
#include <vector>

#include "dualblock/dual/dual_structure.h"
#include "dualblock/dual/validity.h"

namespace dualblock {

struct SheetSetScore {
  // kNoNodeWeight when no three sheets meet (rule 1), less kCrossingWeight for each pair of sheets that
  // cross (3 at most), plus violation_weight per violation, plus
  // kSheetWeight per sheet (of two sets equally valid, the smaller is better).
  double score = 0;
  double violation_score = 0;  // the same without the sheets' share
  std::size_t violations = 0;
  bool valid = false;
  std::shared_ptr<const DualStructure> dual;
  std::shared_ptr<const ValidityReport> validity;
};

inline constexpr double kNoNodeWeight = 1000;
inline constexpr double kSheetWeight = 0.01;
inline constexpr double kCrossingWeight = 100;

// Pairs of distinct sheets crossing one tet. Cost: O(memberships).
std::size_t crossing_pairs(const DualStructure& dual);

// Rule 1 weighs kNoNodeWeight; a stopped sheet (8) and sheets side by side (7) weigh more than a zone
// holding too much (2-6) or left out (9-11): they never become valid by adding sheets.
double violation_weight(int rule);

// Cost: build_dual_structure + check_validity (a few ms at 30k tets).
SheetSetScore score_sheet_set(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                              const std::vector<SheetRef>& sheets, const ValidityOptions& options = {});

}  // namespace dualblock
