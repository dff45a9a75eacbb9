#include "dualblock/hex/hex_volume.h"

#include <algorithm>
#include <cmath>

namespace dualblock {

namespace {
// Faces with outward orientation for a positively oriented VTK hex.
constexpr std::array<std::array<int, 4>, 6> kOutwardFaces = {
    {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}};
}  // namespace

double hex_volume(const std::array<Vec3, 8>& p) {
  Vec3 centre{0, 0, 0};
  for (const Vec3& q : p) centre = centre + 0.125 * q;
  double volume = 0;
  for (const auto& f : kOutwardFaces) {
    const Vec3 fc = 0.25 * (p[f[0]] + p[f[1]] + p[f[2]] + p[f[3]]);
    for (int k = 0; k < 4; ++k) {
      const Vec3 a = p[f[k]] - centre, b = p[f[(k + 1) % 4]] - centre, c = fc - centre;
      volume += dot(cross(a, b), c) / 6.0;
    }
  }
  return volume;
}

double hex_mesh_volume(const HexMesh& mesh) {
  double volume = 0;
  for (const auto& h : mesh.hexes) {
    std::array<Vec3, 8> corners;
    for (int k = 0; k < 8; ++k) corners[k] = mesh.points[h[k]];
    volume += hex_volume(corners);
  }
  return volume;
}

double hex_mesh_volume_to_facets(const HexMesh& mesh, const BoundaryProjector& projector) {
  double volume = hex_mesh_volume(mesh);
  // Weights of the biquadratic element's edge-midpoint and centre shape functions on [-1, 1]^2.
  constexpr double kEdgeWeight = 4.0 / 9.0, kCentreWeight = 16.0 / 9.0;
  for (const BoundaryQuad& quad : mesh.boundary) {
    std::array<Vec3, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = mesh.points[quad.nodes[k]];
    const Vec3 area_normal = 0.5 * cross(p[2] - p[0], p[3] - p[1]);
    const double area = norm(area_normal);
    if (!(area > 0)) continue;
    const Vec3 n = (1.0 / area) * area_normal;
    const double size = std::max(norm(p[2] - p[0]), norm(p[3] - p[1]));
    auto deviation = [&](const Vec3& x) {
      const double d = dot(projector.project_on_boundary_facets(x).point - x, n);
      return std::abs(d) <= 0.25 * size ? d : 0.0;
    };
    double sum = kCentreWeight * deviation(0.25 * (p[0] + p[1] + p[2] + p[3]));
    for (int k = 0; k < 4; ++k) sum += kEdgeWeight * deviation(0.5 * (p[k] + p[(k + 1) % 4]));
    volume += 0.25 * area * sum;
  }
  return volume;
}

}  // namespace dualblock
