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

ValidityReport check_validity(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                              const std::vector<SheetRef>& sheets, const DualStructure& dual,
                              const ValidityOptions& options = {});

}  // namespace dualblock
