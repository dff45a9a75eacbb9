#include "dualblock/hex/hex_quality.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

namespace dualblock {

namespace {

// Verdict's thresholds (VERDICT_DBL_MIN / VERDICT_DBL_MAX).
constexpr double kVerdictMin = 1e-30;
constexpr double kVerdictMax = 1e30;

// The three edges leaving each corner, right-handed (Verdict's order at J(i, j, k)).
constexpr std::array<std::array<int, 3>, 8> kCornerEdges = {
    {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}}};

double dot3(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

}  // namespace

double verdict_hex_scaled_jacobian(const std::array<Vec3, 8>& p) {
  // Principal axes at the centre, then the 8 corners; the first degenerate frame ends it.
  auto axis = [&](int a0, int a1, int a2, int a3, int b0, int b1, int b2, int b3) {
    return ((((((p[a0] + p[a1]) + p[a2]) + p[a3]) - p[b0]) - p[b1]) - p[b2]) - p[b3];
  };
  double result = kVerdictMax;
  auto frame = [&](const Vec3& a, const Vec3& b, const Vec3& c) {
    const double la = dot3(a, a), lb = dot3(b, b), lc = dot3(c, c);
    if (la <= kVerdictMin || lb <= kVerdictMin || lc <= kVerdictMin) return false;
    const double j = dot3(a, cross(b, c));
    result = std::min(result, j / std::sqrt(la * lb * lc));
    return true;
  };
  if (!frame(axis(1, 2, 5, 6, 0, 3, 4, 7), axis(2, 3, 6, 7, 0, 1, 4, 5), axis(4, 5, 6, 7, 0, 1, 2, 3)))
    return kDegenerateScaledJacobian;
  for (int i = 0; i < 8; ++i) {
    const auto& e = kCornerEdges[i];
    if (!frame(p[e[0]] - p[i], p[e[1]] - p[i], p[e[2]] - p[i])) return kDegenerateScaledJacobian;
  }
  return result > 0 ? std::min(result, kVerdictMax) : std::max(result, -kVerdictMax);
}

HexQuality measure_hex_quality(const HexMesh& mesh, const BoundaryProjector* projector) {
  HexQuality q;
  const std::size_t n = mesh.hexes.size();
  q.scaled_jacobian.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t h = r.begin(); h < r.end(); ++h) {
      std::array<Vec3, 8> c;
      for (int k = 0; k < 8; ++k) c[k] = mesh.points[mesh.hexes[h][k]];
      q.scaled_jacobian[h] = verdict_hex_scaled_jacobian(c);
    }
  });
  // Serial reductions: the sum's order is fixed, so the mean does not depend on the thread count.
  double sum = 0, lowest = std::numeric_limits<double>::infinity();
  std::size_t counted = 0;
  for (double s : q.scaled_jacobian) {
    if (s <= 0 || s >= kDegenerateScaledJacobian) ++q.inverted;
    if (s >= kDegenerateScaledJacobian) {
      ++q.degenerate;
      continue;
    }
    ++counted;
    sum += s;
    lowest = std::min(lowest, s);
    const int bin = static_cast<int>(std::floor((s + 1.0) / 2.0 * kQualityHistogramBins));
    ++q.histogram[std::clamp(bin, 0, kQualityHistogramBins - 1)];
  }
  if (counted > 0) {
    q.min_scaled_jacobian = lowest;
    q.mean_scaled_jacobian = sum / static_cast<double>(counted);
  }

  if (projector != nullptr && mesh.point_on.size() == mesh.points.size()) {
    const GeometryModel& geometry = projector->geometry();
    std::vector<double> distance(mesh.points.size(), 0.0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.points.size(), 1024),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                        for (std::size_t i = r.begin(); i < r.end(); ++i) {
                          const Classification& c = mesh.point_on[i];
                          const Vec3& p = mesh.points[i];
                          if (c.dim == 0 && c.id < geometry.vertices.size())
                            distance[i] = norm(p - geometry.vertices[c.id].position);
                          else if (c.dim == 1 && c.id < geometry.curves.size())
                            distance[i] = projector->project_on_curve(CurveId(c.id), p).distance;
                          else if (c.dim == 2 && c.id < geometry.surfaces.size())
                            distance[i] = projector->project_on_surface(SurfaceId(c.id), p).distance;
                        }
                      });
    for (double d : distance) q.max_boundary_distance = std::max(q.max_boundary_distance, d);
  }
  return q;
}

}  // namespace dualblock
