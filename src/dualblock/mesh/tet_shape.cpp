#include "dualblock/mesh/tet_shape.h"

#include <cmath>

namespace dualblock {

double tet_shape(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const double l2 = dot(b - a, b - a) + dot(c - a, c - a) + dot(d - a, d - a) + dot(c - b, c - b) + dot(d - b, d - b) + dot(d - c, d - c);
  if (!(l2 > 0)) return 0;
  const double rms = std::sqrt(l2 / 6);
  return 6 * std::sqrt(2.0) * std::abs(signed_tet_volume(a, b, c, d)) / (rms * rms * rms);
}

TetShapeSummary summarise_tet_shapes(const std::vector<Vec3>& points, const std::vector<std::array<std::uint32_t, 4>>& tets,
                                     double flat_shape, std::size_t max_listed) {
  TetShapeSummary s;
  for (std::size_t t = 0; t < tets.size(); ++t) {
    const auto& v = tets[t];
    const double q = tet_shape(points[v[0]], points[v[1]], points[v[2]], points[v[3]]);
    if (q < s.min_shape) s.min_shape = q, s.min_shape_tet = t;
    if (q < kSliverTetShape) ++s.slivers;
    if (q <= flat_shape) {
      if (s.flat.size() < max_listed) s.flat.push_back(t);
      ++s.flat_count;
    }
  }
  return s;
}

}  // namespace dualblock
