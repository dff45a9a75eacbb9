#pragma once
// Volumes of hexahedra and hex meshes: what the coverage verdict compares with the part's tet volume.
#include <array>

#include "dualblock/core/vec3.h"
#include "dualblock/geometry/projection.h"
#include "dualblock/hex/hex_mesh.h"

namespace dualblock {

// Volume of a hex with corners in VTK order, each face split into 4 triangles about its centroid and
// joined to the cell centroid (24 tets; exact for planar faces). Negative for an inverted hex.
double hex_volume(const std::array<Vec3, 8>& corners);

// Sum of hex_volume over the mesh. Cost: O(#hexes).
double hex_mesh_volume(const HexMesh& mesh);

// The volume the hex mesh covers of the part as its tets see it: hex_mesh_volume plus, for each
// boundary quad, the sliver between the quad and the tet mesh's boundary triangles (the biquadratic
// rule on the deviations of its edge midpoints and centre). A curved surface meshed with few hexes
// loses the chord's sliver; this puts it back, so that the ratio to the tet volume measures coverage,
// not faceting. A deviation over a quarter of the quad's size is not a sliver (a gap, or a face across
// a feature) and counts nothing. Cost: O(#hexes + 5 #boundary quads log #boundary faces).
double hex_mesh_volume_to_facets(const HexMesh& mesh, const BoundaryProjector& projector);

}  // namespace dualblock
