#pragma once
// How thick the part is, and how many tets lie across it: a ray from each boundary face's centre
// along its inward normal, walked through the tets until it leaves the part. A wall meshed with one
// tet across it leaves no room for a sheet between its two surfaces.
#include <cstdint>
#include <optional>
#include <vector>

#include "dualblock/core/vec3.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock {

struct WallThicknessOptions {
  // A ray counts only when it leaves through a face looking back at it (normals at more than
  // acos(-opposite_cos) = 120 degrees): opposite walls, not the neighbouring face of a concave edge.
  double opposite_cos = -0.5;
  // Walls with fewer tets across than this are thin (the report's `faces_thin`).
  std::uint32_t thin_tets_across = 2;
};

struct WallSample {
  BoundaryFaceId face;           // the face the ray starts from
  BoundaryFaceId exit;           // where it leaves the part
  double thickness = 0;          // distance between them along the ray
  std::uint32_t tets_across = 0; // tets it crossed
  Vec3 at{};                     // the ray's midpoint
};

struct WallThickness {
  // Per boundary face (#F): the wall's thickness and tets across it; infinity and 0 where the ray
  // leaves through a face that is not opposite (a corner, a concave edge).
  std::vector<double> face_thickness;
  std::vector<std::uint32_t> face_tets_across;
  std::optional<WallSample> thinnest;   // the smallest thickness over the counted faces
  std::optional<WallSample> fewest;     // the fewest tets across (the thinnest of those on a tie)
  double thin_area_fraction = 0;        // boundary area of faces with fewer than thin_tets_across tets
  std::size_t faces_thin = 0;
};

// Cost: O(#F * tets crossed per ray), parallel over faces, deterministic.
WallThickness measure_wall_thickness(const TetMesh& mesh, const WallThicknessOptions& options = {});

}  // namespace dualblock
