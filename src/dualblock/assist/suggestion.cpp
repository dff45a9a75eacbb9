#include "dualblock/assist/suggestion.h"

#include <cmath>
#include <limits>

#include <fmt/format.h>

namespace dualblock {

double mean_edge_length(const TetMesh& mesh) {
  double sum = 0;
  for (std::size_t e = 0; e < mesh.num_edges(); ++e) {
    const auto v = mesh.edge_vertices(EdgeId(e));
    sum += norm(mesh.point(v[1]) - mesh.point(v[0]));
  }
  return mesh.num_edges() ? sum / static_cast<double>(mesh.num_edges()) : 0.0;
}

std::array<Vec3, 3> frame_axes_at(const SheetTracer& in, const Vec3& p) {
  const TetId t = in.locator.locate(p);
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const VertexId v = in.mesh.tet_vertex(t, k);
    const double d = norm(in.mesh.point(v) - p);
    if (d < best_d) best_d = d, best = v.index();
  }
  std::array<Vec3, 3> axes;
  for (int k = 0; k < 3; ++k) {
    const auto a = in.field.axis(best, k);
    axes[k] = normalized(Vec3{a[0], a[1], a[2]});
  }
  return axes;
}

std::optional<Vec3> inside_point(const TetLocator& locator, const Vec3& p, const Vec3& toward) {
  if (locator.inside(p)) return p;
  for (double t : {0.25, 0.5, 0.75, 1.0}) {
    const Vec3 q = p + t * (toward - p);
    if (locator.inside(q)) return q;
  }
  return std::nullopt;
}

nlohmann::json point_json(const Vec3& p, double scale) {
  const double q = scale > 0 ? std::pow(10.0, std::floor(std::log10(scale)) - 5) : 1e-6;
  nlohmann::json out = nlohmann::json::array();
  for (double x : p) {
    double r = std::round(x / q) * q;
    r = std::stod(fmt::format("{:.10g}", r));  // drop the binary noise of the product
    out.push_back(r == 0 ? 0.0 : r);
  }
  return out;
}

nlohmann::json direction_json(const Vec3& d) {
  const Vec3 u = normalized(d);
  nlohmann::json out = nlohmann::json::array();
  for (double x : u) {
    const double r = std::round(x * 1e4) / 1e4;
    out.push_back(r == 0 ? 0.0 : r);
  }
  return out;
}

std::string point_words(const Vec3& p) { return fmt::format("({:.4g}, {:.4g}, {:.4g})", p[0], p[1], p[2]); }

}  // namespace dualblock

namespace dualblock {
std::string direction_words(const Vec3& d) {
  auto c = [](double x) { return std::abs(x) < 5e-4 ? 0.0 : x; };
  return fmt::format("({:.3f}, {:.3f}, {:.3f})", c(d[0]), c(d[1]), c(d[2]));
}
}  // namespace dualblock
