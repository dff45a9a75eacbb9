#include "dualblock/hex/hex_volume.h"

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

}  // namespace dualblock
