#pragma once
// HexMesh: the block-structured hexahedral mesh of a BlockStructure. Every node exists once
// (blocks share the nodes of their common faces), so the mesh is conforming by construction.
// The writers of io/ read only this type.
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/geometry/geometry_model.h"

namespace dualblock {

// The structured grid of one block. Block-local axes follow the block's VTK corner order:
// i from corner 0 to 1, j from corner 0 to 3, k from corner 0 to 4 (right-handed).
struct HexBlockGrid {
  std::array<std::uint32_t, 3> cells{};  // cells along i, j, k (each >= 1)
  // Global node index of grid point (i, j, k) at nodes[i + (cells[0]+1) * (j + (cells[1]+1) * k)].
  std::vector<std::uint32_t> nodes;
  std::uint32_t first_hex = 0;  // hexes of this block are [first_hex, first_hex + cells product),
                                // cell (i, j, k) at first_hex + i + cells[0] * (j + cells[1] * k)
};

// A quad on the boundary of the part, outward-oriented (right-hand rule gives the outer normal).
struct BoundaryQuad {
  std::array<std::uint32_t, 4> nodes{};
  std::uint32_t hex = 0;     // the hex it bounds
  SurfaceId surface;         // the geometric surface it lies on
};

struct HexMesh {
  std::vector<Vec3> points;
  std::vector<Classification> point_on;  // per point: vertex (0), curve (1), surface (2) or volume (3)
  std::vector<std::array<std::uint32_t, 8>> hexes;  // VTK hexahedron order, positive orientation
  std::vector<std::uint32_t> hex_block;              // per hex: its block (index into BlockStructure::blocks)
  std::vector<HexBlockGrid> blocks;                  // per block
  std::vector<BoundaryQuad> boundary;                // sorted by (surface, hex)
};

}  // namespace dualblock
