#pragma once
// Tagging of curves (sharp / smooth / seam) and of corner vertices from the mesh's boundary.
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct FeatureTaggingOptions {
  // A curve joining two surfaces is smooth when the mean angle between the normals of the two
  // boundary faces across its segments is below this; otherwise sharp.
  double smooth_angle_deg = 30.0;
  // Two sharp curves continuing through a vertex with a turn below this make it a non-corner.
  double corner_angle_deg = 30.0;
};

// Sets kind and max_dihedral_deg of every curve (a curve with one adjacent surface is a seam),
// then the corner flag of every vertex. Needs: curves[].segments and surfaces, face_surface.
// Cost: O(#curve segments + #boundary faces).
void tag_features(const TetMesh& mesh, GeometryModel& geometry, const FeatureTaggingOptions& options = {});

}  // namespace dualblock
