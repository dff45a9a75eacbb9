#pragma once
// Volumes of hexahedra and hex meshes: what the coverage verdict compares with the part's tet volume.
#include <array>

#include "dualblock/core/vec3.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// Volume of a hex with corners in VTK order, each face split into 4 triangles about its centroid and
// joined to the cell centroid (24 tets; exact for planar faces). Negative for an inverted hex.
double hex_volume(const std::array<Vec3, 8>& corners);

// Sum of hex_volume over the mesh. Cost: O(#hexes).
double hex_mesh_volume(const HexMesh& mesh);

}  // namespace dualblock
