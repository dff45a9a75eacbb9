#pragma once
// CGNS (HDF5) of a hex mesh as a multi-block structured grid.
#include <filesystem>

#include "dualblock/core/error.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// One base "Base" (cell and physical dimension 3) with, per block b, a structured zone "block_<b>"
// of mesh.blocks[b] (its i, j, k axes, CoordinateX/Y/Z as RealDouble), and in it:
//  - a GridConnectivity1to1 to every block sharing a whole face with it (both sides are written),
//    found by the face's corner nodes and checked node by node (a mismatch is an error);
//  - on each face that no block shares, one BC per surface of its boundary quads, BC type
//    FamilySpecified, family hex_surface_name(surface, geometry) (a Family_t of the base):
//    a PointRange when the surface covers the whole face, else a vertex PointList.
// Each block's grid must come from its hexes (blocks must not be empty when there are hexes).
// `geometry` may be null. Written to a temporary file renamed over `path`. libcgns keeps global
// state, so calls are serialised. O(#points + #quads).
Status write_hex_cgns(const std::filesystem::path& path, const HexMesh& mesh, const GeometryModel* geometry);

}  // namespace dualblock
