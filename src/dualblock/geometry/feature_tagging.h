#pragma once
// Tagging of curves (sharp / smooth / seam) and of corner vertices from the mesh's boundary.
#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct FeatureTaggingOptions {
  // A curve joining two surfaces is smooth when the mean angle between the surfaces' normals along
  // it is below this; otherwise sharp. With a CAD projector the normals are the CAD surfaces' at
  // 16 points of the curve (exact: the same at any mesh size); else the boundary faces' across its
  // segments.
  double smooth_angle_deg = 30.0;
  // Use the CAD when there is one (`load`'s `angles: mesh` turns it off). On the journals' models
  // the CAD's tags equal the mesh's at the journals' sizes; at other sizes the mesh's drift (MAMBO/HexMe
  // i18o_s22 at 30k tets: four tangent joins of a narrow fillet measure 18.7-22.7 degrees on the
  // facets, sharp at smooth_angle 17; 0 on the CAD, and on the mesh at 150k).
  bool exact_angles = true;
  // Two sharp curves continuing through a vertex with a turn below this make it a non-corner.
  double corner_angle_deg = 30.0;
};

// Sets kind, mean/max_dihedral_deg and dihedral_from_cad of every curve (a curve with one adjacent surface is a seam),
// then the corner flag of every vertex. Needs: curves[].segments and surfaces, face_surface.
// Cost: O(#curve segments + #boundary faces), plus 16 CAD normals per curve and 16 per surface.
void tag_features(const TetMesh& mesh, GeometryModel& geometry, const FeatureTaggingOptions& options = {});

}  // namespace dualblock
