#include "dualblock/assist/score_sheets.h"

namespace dualblock {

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
  out.violations = validity->violations.size();
  out.valid = validity->valid;
  out.score = out.violation_score + kSheetWeight * static_cast<double>(sheets.size());
  out.dual = std::move(dual);
  out.validity = std::move(validity);
  return out;
}

}  // namespace dualblock
