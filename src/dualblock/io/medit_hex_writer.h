#pragma once
// MEDIT .mesh (ASCII, MeshVersionFormatted 2) of a hex mesh.
#include <filesystem>

#include "dualblock/core/error.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// Vertices (ref: classification dim, 0 when mesh.point_on is empty), Quadrilaterals (the
// boundary quads, ref: surface index + 1, 0 without a surface) and Hexahedra (ref: block + 1).
// MEDIT numbers a hex like VTK (bottom face 0-3, then the top face above it, (01, 03, 04) a direct
// trihedron), so the nodes are written in HexMesh's order and MEDIT volumes stay positive.
// Written atomically. O(#points + #hexes + #quads).
Status write_hex_medit(const std::filesystem::path& path, const HexMesh& mesh);

}  // namespace dualblock
