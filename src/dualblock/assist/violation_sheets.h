#pragma once
// Sheets (and removals) that address each violation of a check, from what the violation carries
// (its zones, entities and point):
//   1 no dual node, 6 a zone touching no sheet, 11 a zone in no block: sheets through the zone along
//     the frame's three axes there;
//   2 two corners (or boundary points) in one zone, 4 two singular points, 5 two singular lines: the
//     sheet halfway between each two, normal to the segment joining them (across the lines' axis);
//   3 a boundary point on a zone along a curve: the sheet between the point and the curve;
//   7 sheets side by side or boxed in, 9 a dual node whose octants do not fill: remove the later sheet;
//   8 a stopped sheet: remove it, or the same pick with `snap` (a few edge lengths either side);
//   10 two crossings no sheet separates: the sheet between the two dual nodes.
#include <vector>

#include "dualblock/assist/suggestion.h"
#include "dualblock/dual/validity.h"

namespace dualblock {

// Untried suggestions with source "rule N", in the order of the violations. Pairs within a zone are
// limited to the 3 closest. Cost: O(#violations x (zone tets + #line tets)).
std::vector<SheetSuggestion> violation_sheets(const SheetTracer& in, double edge_length, const std::vector<AssistSheet>& sheets,
                                              const DualStructure& dual, const ValidityReport& validity);

}  // namespace dualblock
