#include "dualblock/io/cad_defects.h"

#include <gmsh.h>

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace dualblock {

namespace {

std::vector<int> sorted_tags(int dim) {
  gmsh::vectorpair dim_tags;
  gmsh::model::getEntities(dim_tags, dim);
  std::vector<int> tags;
  for (const auto& [d, t] : dim_tags) tags.push_back(t);
  std::sort(tags.begin(), tags.end());
  return tags;
}

Vec3 point_of(int dim, int tag, const std::vector<double>& param) {
  std::vector<double> value;
  gmsh::model::getValue(dim, tag, param, value);
  if (value.size() < 3) return {NAN, NAN, NAN};
  return {value[0], value[1], value[2]};
}

// OCC's exact length or area; else (built-in kernel) -1.
double occ_mass(int dim, int tag) {
  try {
    double mass = 0;
    gmsh::model::occ::getMass(dim, tag, mass);
    return std::abs(mass);
  } catch (...) {
    return -1;
  }
}

// Chord length through 33 points: exact enough to tell a tiny curve from a real one.
double sampled_length(int tag, Vec3& middle) {
  std::vector<double> lo, hi;
  gmsh::model::getParametrizationBounds(1, tag, lo, hi);
  if (lo.empty() || hi.empty()) return -1;
  std::vector<double> param(33);
  for (int i = 0; i <= 32; ++i) param[i] = lo[0] + (hi[0] - lo[0]) * i / 32.0;
  std::vector<double> xyz;
  gmsh::model::getValue(1, tag, param, xyz);
  if (xyz.size() != 3 * param.size()) return -1;
  double length = 0;
  for (int i = 0; i < 32; ++i)
    length += std::hypot(xyz[3 * i + 3] - xyz[3 * i], xyz[3 * i + 4] - xyz[3 * i + 1], xyz[3 * i + 5] - xyz[3 * i + 2]);
  middle = {xyz[48], xyz[49], xyz[50]};
  return length;
}

}  // namespace

CadDefectScan find_cad_defects(const CadDefectOptions& options) {
  CadDefectScan scan;
  double x0, y0, z0, x1, y1, z1;
  gmsh::model::getBoundingBox(-1, -1, x0, y0, z0, x1, y1, z1);
  scan.part_size = std::hypot(x1 - x0, y1 - y0, z1 - z0);
  if (!(scan.part_size > 0) || !std::isfinite(scan.part_size)) return scan;
  const double tol = scan.threshold = options.relative * scan.part_size;

  // Vertices closer than tol: sweep along x.
  const std::vector<int> vtags = sorted_tags(0);
  std::vector<Vec3> at(vtags.size());
  for (std::size_t i = 0; i < vtags.size(); ++i) at[i] = point_of(0, vtags[i], {});
  std::vector<std::size_t> order(vtags.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return at[a][0] < at[b][0] || (at[a][0] == at[b][0] && a < b); });
  std::vector<CadDefect> pairs;
  for (std::size_t i = 0; i < order.size(); ++i)
    for (std::size_t j = i + 1; j < order.size() && at[order[j]][0] - at[order[i]][0] <= tol; ++j) {
      const std::size_t a = std::min(order[i], order[j]), b = std::max(order[i], order[j]);
      const double d = norm(at[a] - at[b]);
      if (!(d <= tol)) continue;
      ++scan.coincident_vertices;
      pairs.push_back({"coincident_vertices", 0, {std::uint32_t(a), std::uint32_t(b)}, {vtags[a], vtags[b]}, 0.5 * (at[a] + at[b]), d});
    }
  std::sort(pairs.begin(), pairs.end(), [](const CadDefect& p, const CadDefect& q) { return p.ids < q.ids; });
  if (pairs.size() > options.max_reported) pairs.resize(options.max_reported);
  scan.defects = std::move(pairs);

  const std::vector<int> ctags = sorted_tags(1);
  std::size_t listed = 0;
  for (std::size_t i = 0; i < ctags.size(); ++i) {
    Vec3 middle{};
    const double sampled = sampled_length(ctags[i], middle);
    double length = occ_mass(1, ctags[i]);
    if (length < 0) length = sampled;
    if (!(length >= 0) || length > tol) continue;
    // A degenerated edge (a sphere's or a cone's pole: one vertex, no length) is how OCC closes
    // such faces, not a defect.
    std::vector<int> up, down;
    gmsh::model::getAdjacencies(1, ctags[i], up, down);
    for (int& t : down) t = std::abs(t);
    std::sort(down.begin(), down.end());
    down.erase(std::unique(down.begin(), down.end()), down.end());
    if (down.size() < 2 && length <= 1e-9 * scan.part_size) continue;
    ++scan.tiny_curves;
    if (listed++ < options.max_reported) scan.defects.push_back({"tiny_curve", 1, {std::uint32_t(i)}, {ctags[i]}, middle, length});
  }

  const std::vector<int> stags = sorted_tags(2);
  listed = 0;
  for (std::size_t i = 0; i < stags.size(); ++i) {
    gmsh::model::getBoundingBox(2, stags[i], x0, y0, z0, x1, y1, z1);
    const double extent = std::hypot(x1 - x0, y1 - y0, z1 - z0);
    double area = occ_mass(2, stags[i]);
    // Built-in kernel: no area; a surface whose box is tiny is tiny.
    const bool tiny = area >= 0 ? area <= tol * tol : extent <= tol;
    if (!tiny) continue;
    ++scan.tiny_surfaces;
    if (listed++ < options.max_reported)
      scan.defects.push_back({"tiny_surface", 2, {std::uint32_t(i)}, {stags[i]}, {0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)},
                              area >= 0 ? area : extent * extent});
  }
  return scan;
}

std::string describe_cad_defect(const CadDefect& d) {
  const std::string where = fmt::format("({:.6g}, {:.6g}, {:.6g})", d.at[0], d.at[1], d.at[2]);
  if (d.kind == "coincident_vertices")
    return fmt::format("vertices {} and {} (CAD tags {}, {}) {:.3g} apart at {}", d.ids[0], d.ids[1], d.tags[0], d.tags[1], d.size, where);
  if (d.kind == "tiny_curve") return fmt::format("curve {} (CAD tag {}) {:.3g} long at {}", d.ids[0], d.tags[0], d.size, where);
  return fmt::format("surface {} (CAD tag {}) of area {:.3g} at {}", d.ids[0], d.tags[0], d.size, where);
}

}  // namespace dualblock
