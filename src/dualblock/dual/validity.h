#pragma once
// The validity rules of paper section 4.1, each checked and explained separately.
#include <string>
#include <vector>

#include "dualblock/dual/block_topology.h"
#include "dualblock/dual/dual_structure.h"
#include "dualblock/dual/violation.h"

namespace dualblock {

struct ValidityOptions {
  // Paper section 6.2: ignore 3-5 singularity lines (and points only reached by them) in rules 2-5.
  bool relax_3_5_lines = false;
  BlockTopologyOptions topology;
};

struct ValidityReport {
  bool valid = false;
  std::size_t dual_nodes = 0;  // clusters of tets crossed by three sheet pieces
  std::vector<Violation> violations;  // by rule, then zone
  // Advice that does not make the structure invalid (rule 0): a sheet passing within a fifth of an
  // edge of a corner vertex (the corner may fall in either zone: its blocks then collapse or invert).
  std::vector<Violation> warnings;
  // The blocks the structure gives (rules 9-11 come from it); `blocks` builds on it.
  BlockTopology topology;
};

// Every rule, each rule's violations in zone (or sheet) order; `valid` when there is none. Rules 1-8
// are the check_rule_N below; 9-11 come from assemble_block_topology.
// Cost: O(#zones + total cuts log) for rules 1-8 and the warnings, plus assemble_block_topology's
// (O(#nodes x (#zone vertices of the candidate zones + #cuts of its sheets))).
ValidityReport check_validity(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                              const std::vector<SheetRef>& sheets, const DualStructure& dual,
                              const ValidityOptions& options = {});

// One rule each (Violation::rule says what it asks), returning its violations: check_validity
// runs them in this order; a test may call one on a hand-built structure.
// Rule 1: no dual node at all (one violation at the mesh's centre). O(#sheets).
std::vector<Violation> check_rule_1(const TetMesh& mesh, const std::vector<SheetRef>& sheets, const DualStructure& dual);
// Rule 2: a boundary zone with more than one corner vertex or boundary singular point. O(#zones).
std::vector<Violation> check_rule_2(const GeometryModel& geometry, const SingularityGraph& singularities,
                                    const DualStructure& dual, const ValidityOptions& options = {});
// Rule 3: a boundary zone holding a boundary singular point and lying along a sharp curve. O(#zones).
std::vector<Violation> check_rule_3(const SingularityGraph& singularities, const DualStructure& dual,
                                    const ValidityOptions& options = {});
// Rule 4: an interior zone with more than one singular point. O(#zones).
std::vector<Violation> check_rule_4(const SingularityGraph& singularities, const DualStructure& dual,
                                    const ValidityOptions& options = {});
// Rule 5: an interior zone with no singular point crossed by more than one singular line. O(#zones).
std::vector<Violation> check_rule_5(const SingularityGraph& singularities, const DualStructure& dual,
                                    const ValidityOptions& options = {});
// Rule 6: a zone bounded by no sheet (none when there are no sheets). O(#zones).
std::vector<Violation> check_rule_6(const std::vector<SheetRef>& sheets, const DualStructure& dual);
// Rule 7: a sheet with no zone vertex on one side, then pairs of sheets sharing at least half the
// edges the smaller cuts. O(total cuts log).
std::vector<Violation> check_rule_7(const TetMesh& mesh, const std::vector<SheetRef>& sheets, const DualStructure& dual);
// Rule 8: a sheet that stops inside the part (a boundary layer's end is not a stop). O(total stops).
std::vector<Violation> check_rule_8(const std::vector<SheetRef>& sheets);
// Rule 0 (ValidityReport::warnings): a sheet cutting an edge within a fifth of its length of a
// corner vertex. O(total cuts log).
std::vector<Violation> corner_warnings(const TetMesh& mesh, const GeometryModel& geometry,
                                       const std::vector<SheetRef>& sheets);

}  // namespace dualblock
