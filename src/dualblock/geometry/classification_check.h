#pragma once
// Consistency of a GeometryModel with the TetMesh it classifies.
#include "dualblock/core/error.h"
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

// Checks, in this order:
// - array sizes: vertex_classification #V, face_surface #BF;
// - ids in range: curve vertices/surfaces, vertex curves, surface curves/volumes/faces, volume surfaces;
// - every boundary vertex is classified on dim 0, 1 or 2 and every interior vertex on dim 3, with
//   an id in range of that dimension;
// - every boundary face is on a valid surface and is listed in that surface's faces, and in no
//   other surface's faces;
// - every curve segment is an edge of a boundary face whose two vertices are classified on that
//   curve or on one of its end vertices.
// The error names the first offending entity and says how many problems there are in all.
// Cost: O(#V + #BF log #BF + #curve segments).
Status check_classification(const TetMesh& mesh, const GeometryModel& geometry);

}  // namespace dualblock
