#include "dualblock/mesh/plane_section.h"

#include <algorithm>
#include <cmath>

namespace dualblock {

PlaneSection section_tets_by_plane(const TetMesh& mesh, const Vec3& origin, const Vec3& normal) {
  PlaneSection out;
  const Vec3 n = normalized(normal);
  out.normal = n;
  // An in-plane basis to order the 4 points of a quad section by angle.
  const Vec3 a = normalized(std::abs(n[0]) < 0.9 ? cross(n, Vec3{1, 0, 0}) : cross(n, Vec3{0, 1, 0}));
  const Vec3 b = cross(n, a);
  for (std::size_t ti = 0; ti < mesh.num_tets(); ++ti) {
    const TetId t(static_cast<std::uint32_t>(ti));
    const auto v = mesh.tet_vertices(t);
    std::array<double, 4> d;
    int pos = 0;
    for (int i = 0; i < 4; ++i) {
      d[i] = dot(mesh.point(v[i]) - origin, n);
      pos += d[i] > 0;
    }
    if (pos == 0 || pos == 4) continue;
    std::array<Vec3, 4> pts;
    int k = 0;
    for (const auto& e : kLocalEdgeVertices) {
      const double d0 = d[e[0]], d1 = d[e[1]];
      if ((d0 > 0) == (d1 > 0)) continue;
      const double s = d0 / (d0 - d1);
      const Vec3& p0 = mesh.point(v[e[0]]);
      pts[k++] = p0 + s * (mesh.point(v[e[1]]) - p0);
    }
    if (k < 3) continue;
    Vec3 c{0, 0, 0};
    for (int i = 0; i < k; ++i) c = c + (1.0 / k) * pts[i];
    std::array<double, 4> angle;
    for (int i = 0; i < k; ++i) angle[i] = std::atan2(dot(pts[i] - c, b), dot(pts[i] - c, a));
    std::array<int, 4> order{0, 1, 2, 3};
    std::sort(order.begin(), order.begin() + k, [&](int x, int y) { return angle[x] < angle[y]; });
    const auto base = static_cast<std::uint32_t>(out.points.size());
    for (int i = 0; i < k; ++i) out.points.push_back(pts[order[i]]);
    for (int i = 1; i + 1 < k; ++i) {
      out.triangles.push_back({base, base + i, base + i + 1});
      out.triangle_tet.push_back(t);
    }
  }
  return out;
}

}  // namespace dualblock
