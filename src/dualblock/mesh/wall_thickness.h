#pragma once
// How thick the part is, and how many tets lie across it: a ray from each boundary face's centre
// along its inward normal, walked through the tets until it leaves the part. A wall about one edge
// thick leaves no room for a sheet between its two surfaces. The ray crosses 2-3 tets even where the
// wall is one tet thick, so "across" is measured in edge lengths: the thickness over the mean edge
// length of the tets the ray crossed.
#include <cstdint>
#include <optional>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct WallThicknessOptions {
  // A ray counts only when it leaves through a face looking back at it (normals at more than
  // acos(opposite_cos) = 166 degrees): the two sides of a wall, not a corner's neighbouring face nor
  // the sides of a wedge sharper than 166 degrees (thin at its tip at any mesh size: refining there
  // would not end).
  double opposite_cos = -0.97;
  // Walls with fewer edge lengths across than this are thin (`faces_thin`).
  double thin_edges_across = 2;
};

struct WallSample {
  BoundaryFaceId face;           // the face the ray starts from
  BoundaryFaceId exit;           // where it leaves the part
  double thickness = 0;          // distance between them along the ray
  std::uint32_t tets_crossed = 0; // tets it crossed
  double edges_across = 0;        // thickness / mean edge length of those tets
  Vec3 at{};                     // the ray's midpoint
};

struct WallThickness {
  // Per boundary face (#F): the wall's thickness, tets crossed and edge lengths across it; infinity,
  // 0 and infinity where the ray leaves through a face that is not opposite (a corner, a concave edge).
  std::vector<double> face_thickness;
  std::vector<std::uint32_t> face_tets_crossed;
  std::vector<double> face_edges_across;
  std::optional<WallSample> thinnest;   // the smallest thickness over the counted faces
  std::optional<WallSample> fewest;     // the fewest edge lengths across
  double thin_area_fraction = 0;        // of the boundary area: faces under thin_edges_across
  std::size_t faces_thin = 0;
};

// Cost: O(#F * tets crossed per ray), parallel over faces, deterministic.
WallThickness measure_wall_thickness(const TetMesh& mesh, const WallThicknessOptions& options = {});

}  // namespace dualblock
