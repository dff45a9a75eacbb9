#pragma once
// The section of a tet mesh by a plane: each tet the plane crosses gives a triangle or a quad
// (split in two triangles), its corners where the plane cuts the tet's edges.
#include <array>
#include <cstdint>
#include <vector>

#include "dualblock/core/ids.h"
#include "dualblock/core/vec3.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct PlaneSection {
  Vec3 normal;                                       // the plane's unit normal
  std::vector<Vec3> points;                          // #P, each polygon's corners in turn (none shared)
  std::vector<std::array<std::uint32_t, 3>> triangles;  // #S by 3 into points, a polygon fanned from its first corner
  std::vector<TetId> triangle_tet;                   // #S: the tet each triangle lies in
};

// The tets with vertices strictly on both sides of the plane (distance > 0 on the normal's side),
// in tet order; a polygon's corners are ordered by angle around their centroid in the plane.
// `normal` need not be unit. Cost: O(#T).
PlaneSection section_tets_by_plane(const TetMesh& mesh, const Vec3& origin, const Vec3& normal);

}  // namespace dualblock
