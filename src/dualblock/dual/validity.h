#pragma once
// The validity rules of paper section 4.1, each checked and explained separately.
#include <string>
#include <vector>

#include "dualblock/dual/dual_structure.h"

namespace dualblock {

struct ValidityOptions {
  // Paper section 6.2: ignore 3-5 singularity lines (and points only reached by them) in rules 2-5.
  bool relax_3_5_lines = false;
};

struct EntityRef {
  std::string kind;  // "vertex", "curve", "surface", "singular_point", "singular_line", "sheet"
  std::uint32_t id = 0;
};

struct Violation {
  int rule = 0;  // 1..5; 6: a zone touching no sheet; 7: a sheet bounding no zone on one side, or two sheets
                 // with no mesh vertex between them; 8: a sheet that ends inside the part
  std::string message;
  std::vector<std::uint32_t> zones;
  std::vector<EntityRef> entities;
  Vec3 at{};  // a point inside the zone (or on the sheet) for the UI to show
};

struct ValidityReport {
  bool valid = false;
  std::size_t dual_nodes = 0;  // clusters of tets crossed by three sheet pieces
  std::vector<Violation> violations;  // by rule, then zone
  // Advice that does not make the structure invalid (rule 0): a sheet passing within a fifth of an
  // edge of a corner vertex (the corner may fall in either zone: its blocks then collapse or invert).
  std::vector<Violation> warnings;
};

ValidityReport check_validity(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                              const std::vector<SheetRef>& sheets, const DualStructure& dual,
                              const ValidityOptions& options = {});

}  // namespace dualblock
