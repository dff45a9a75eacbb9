#pragma once
// Blocks that admit no valid hex mesh: where two of a block's faces on the boundary meet along a
// block edge that lies inside a surface (not on a curve), or three meet at a corner that is not a
// geometric vertex, the block's angle there is 180 degrees or more (the faces follow one smooth
// surface, or one crosses a sharp curve), and the hexes along it are flat or inverted at any
// resolution: no optimisation can fix them, the sheets must change.
#include <cstdint>
#include <string>
#include <vector>

#include "dualblock/blocks/block_structure.h"

namespace dualblock {

struct BlockAngleProblem {
  std::uint32_t block = 0;
  // Local VTK corners of the block: two (an edge) or one (a corner).
  std::vector<int> corners;
  std::string message;  // names the block, its corners, primal nodes, position and entity
};

// O(#blocks). Problems in block order, edges (VTK edge order) before corners.
std::vector<BlockAngleProblem> find_flat_block_angles(const BlockStructure& blocks);

}  // namespace dualblock
