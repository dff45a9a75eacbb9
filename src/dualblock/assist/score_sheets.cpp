#include "dualblock/assist/score_sheets.h"

#include <algorithm>
#include <set>

namespace dualblock {

std::size_t crossing_pairs(const DualStructure& dual) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::size_t t = 0; t + 1 < dual.membership_offsets.size(); ++t)
    for (std::uint32_t i = dual.membership_offsets[t]; i < dual.membership_offsets[t + 1]; ++i)
      for (std::uint32_t j = i + 1; j < dual.membership_offsets[t + 1]; ++j) {
        const auto a = dual.memberships[i].sheet, b = dual.memberships[j].sheet;
        if (a != b) pairs.insert(std::minmax(a, b));
      }
  return pairs.size();
}

double violation_weight(int rule) {
  switch (rule) {
    case 1: return kNoNodeWeight;
    case 7: return 6;
    case 8: return 8;
    case 9: case 10: return 2;
    default: return 1;
  }
}

SheetSetScore score_sheet_set(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                              const std::vector<SheetRef>& sheets, const ValidityOptions& options) {
  SheetSetScore out;
  auto dual = std::make_shared<DualStructure>(build_dual_structure(mesh, geometry, singularities, sheets));
  auto validity = std::make_shared<ValidityReport>(check_validity(mesh, geometry, singularities, sheets, *dual, options));
  for (const Violation& v : validity->violations) out.violation_score += violation_weight(v.rule);
  // No three sheets meet yet: sheets that cross (two of them in one tet) are the way there.
  if (dual->nodes.empty() && !validity->violations.empty())
    out.violation_score -= kCrossingWeight * static_cast<double>(std::min<std::size_t>(crossing_pairs(*dual), 3));
  out.violations = validity->violations.size();
  out.valid = validity->valid;
  out.score = out.violation_score + kSheetWeight * static_cast<double>(sheets.size());
  out.dual = std::move(dual);
  out.validity = std::move(validity);
  return out;
}

}  // namespace dualblock
