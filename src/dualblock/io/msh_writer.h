#pragma once
// gmsh .msh 4.1 ASCII of a hex mesh.
#include <filesystem>

#include "dualblock/core/error.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// Entities: one volume per block (tag b+1, physical group b+1 "block_<b>") holding its hexes
// (type 5) and the nodes whose lowest block is b; one surface per geometric surface met by the
// boundary quads (tag s+1, physical group s+1 named by hex_surface_name(s, geometry)) holding
// its quads (type 3); quads without a surface go to one more surface "surface_unassigned".
// Node tags are point index + 1; element tags are hex index + 1, then #hexes + quad index + 1.
// `geometry` may be null. Written atomically. O(#hexes + #points + #quads).
Status write_hex_msh(const std::filesystem::path& path, const HexMesh& mesh, const GeometryModel* geometry);

}  // namespace dualblock
