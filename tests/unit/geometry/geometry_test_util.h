#pragma once
// Helpers shared by the geometry tests.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include "dualblock/geometry/geometry_model.h"
#include "dualblock/mesh/tet_mesh.h"

namespace dualblock::testing_geometry {

// Number of mesh vertices classified on each dimension 0..3.
inline std::array<std::size_t, 4> classification_counts(const GeometryModel& g) {
  std::array<std::size_t, 4> counts{0, 0, 0, 0};
  for (const Classification& c : g.vertex_classification) ++counts[c.dim];
  return counts;
}

inline Vec3 face_centroid(const TetMesh& mesh, BoundaryFaceId f) {
  const auto v = mesh.boundary_face_vertices(f);
  return (1.0 / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
}

// The surface whose faces all have this outward normal (within tol); invalid if none.
inline SurfaceId surface_with_normal(const TetMesh& mesh, const GeometryModel& g, const Vec3& n, double tol = 1e-9) {
  for (std::size_t s = 0; s < g.surfaces.size(); ++s) {
    const auto& faces = g.surfaces[s].faces;
    const bool all = !faces.empty() && std::all_of(faces.begin(), faces.end(), [&](BoundaryFaceId f) {
      return norm(mesh.boundary_face_normal(f) - n) < tol;
    });
    if (all) return SurfaceId(static_cast<std::uint32_t>(s));
  }
  return SurfaceId();
}

// Small deterministic generator for test points in [lo, hi).
class Lcg {
 public:
  explicit Lcg(std::uint64_t seed) : state_(seed) {}
  double uniform(double lo, double hi) {
    state_ = state_ * 6364136223846793005ull + 1442695040888963407ull;
    return lo + (hi - lo) * static_cast<double>(state_ >> 11) / 9007199254740992.0;
  }

 private:
  std::uint64_t state_;
};

}  // namespace dualblock::testing_geometry
