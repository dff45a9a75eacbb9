#pragma once
// A located reason why a dual structure cannot give blocks (or advice that does not invalidate it).
#include <cstdint>
#include <string>
#include <vector>

#include "dualblock/core/vec3.h"

namespace dualblock {

struct EntityRef {
  std::string kind;  // "vertex", "curve", "surface", "singular_point", "singular_line", "sheet", "dual_node"
  std::uint32_t id = 0;
};

struct Violation {
  // 1..5: the paper's rules (section 4.1); 6: a zone touching no sheet; 7: a sheet bounding no zone on
  // one side, or two sheets with no mesh vertex between them; 8: a sheet that ends inside the part;
  // 9: a dual node whose zones do not fill its 8 octants; 10: a block face of more than two blocks, or
  // two blocks on the same 8 zones; 11: a zone that is a corner of no block (a region left unmeshed).
  int rule = 0;
  std::string message;
  std::vector<std::uint32_t> zones;
  std::vector<EntityRef> entities;
  Vec3 at{};  // a point inside the zone (or on the sheet) for the UI to show
};

}  // namespace dualblock
