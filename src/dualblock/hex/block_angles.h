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
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

struct BlockAngleProblem {
  std::uint32_t block = 0;
  // Local VTK corners of the block: two (an edge) or one (a corner).
  std::vector<int> corners;
  std::string message;  // names the block, its corners, primal nodes, position and entity
};

// O(#blocks). Problems in block order, edges (VTK edge order) before corners.
std::vector<BlockAngleProblem> find_flat_block_angles(const BlockStructure& blocks);

// Per block of the mesh (indexed as mesh.blocks), its worst corner angle in degrees: the largest
// of the angles at its eight corners, measured on the hex at each corner: the three angles between
// the hex edges leaving the corner and the three dihedral angles along them, signed about the
// edge so that a folded corner reads over 180. 90 for a box; near 180 or above at a flat block
// angle (find_flat_block_angles); the block's own corner quality, which no node placement inside
// it can beat. A block without hexes gets 0. O(#blocks).
std::vector<double> block_corner_angles(const HexMesh& mesh);

}  // namespace dualblock
