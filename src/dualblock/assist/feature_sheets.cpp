#include "dualblock/assist/feature_sheets.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace dualblock {

namespace {

constexpr double kPi = 3.14159265358979323846;

struct SurfaceShape {
  bool planar = false;
  Vec3 normal{};    // area-weighted mean, unit (outward)
  Vec3 centroid{};  // area-weighted centroid of its faces
  double area = 0;
};

std::vector<SurfaceShape> surface_shapes(const TetMesh& mesh, const GeometryModel& geometry, double planar_deg) {
  std::vector<SurfaceShape> out(geometry.surfaces.size());
  const double cos_planar = std::cos(planar_deg * kPi / 180);
  for (std::size_t s = 0; s < geometry.surfaces.size(); ++s) {
    SurfaceShape& shape = out[s];
    Vec3 n{0, 0, 0}, c{0, 0, 0};
    for (BoundaryFaceId f : geometry.surfaces[s].faces) {
      const double a = mesh.boundary_face_area(f);
      const auto v = mesh.boundary_face_vertices(f);
      n = n + a * mesh.boundary_face_normal(f);
      c = c + (a / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
      shape.area += a;
    }
    if (!(shape.area > 0)) continue;
    shape.normal = normalized(n);
    shape.centroid = (1.0 / shape.area) * c;
    shape.planar = true;
    for (BoundaryFaceId f : geometry.surfaces[s].faces)
      if (dot(mesh.boundary_face_normal(f), shape.normal) < cos_planar) {
        shape.planar = false;
        break;
      }
  }
  return out;
}

// A direction up to sign: its largest component positive.
Vec3 canonical(const Vec3& d) {
  int k = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(d[i]) > std::abs(d[k])) k = i;
  return d[k] < 0 ? -1.0 * d : d;
}

struct Level {
  double at = 0;
  std::vector<std::uint32_t> surfaces;  // planar surfaces there (none: the part's extent)
};

// The tet nearest the middle of the part's section at level m along d: the most interior one of a
// sample of the tets whose centroid lies within an edge of the level, moved onto the level.
std::optional<Vec3> level_pick(const SheetTracer& in, const Vec3& d, double m, double edge_length) {
  std::vector<TetId> near;
  for (std::size_t t = 0; t < in.mesh.num_tets(); ++t)
    if (std::abs(dot(d, in.mesh.tet_centroid(TetId(t))) - m) < 0.6 * edge_length) near.push_back(TetId(t));
  if (near.empty()) return std::nullopt;
  const std::size_t samples = 64, stride = std::max<std::size_t>(1, near.size() / samples);
  double best = -1;
  Vec3 pick{};
  for (std::size_t i = 0; i < near.size(); i += stride) {
    const Vec3 c = in.mesh.tet_centroid(near[i]);
    const double depth = in.projector.project_on_boundary_facets(c).distance;
    if (depth > best) best = depth, pick = c;
  }
  const Vec3 on = pick - (dot(d, pick) - m) * d;
  return in.locator.inside(on) ? on : pick;
}

std::string surfaces_words(const Level& l) {
  if (l.surfaces.empty()) return "the part's extent";
  return fmt::format("surface{} {}", l.surfaces.size() > 1 ? "s" : "", fmt::join(l.surfaces, ", "));
}

void mid_sheets(const SheetTracer& in, double h, const std::vector<SurfaceShape>& shapes,
                const std::vector<std::vector<std::uint32_t>>& concave_of, const FeatureSheetOptions& o,
                std::vector<SheetSuggestion>& out) {
  const double cos_parallel = std::cos(o.parallel_deg * kPi / 180);
  const auto b = in.mesh.bounding_box();
  const double scale = std::hypot(b[3] - b[0], b[4] - b[1], b[5] - b[2]);
  std::vector<std::uint32_t> order(shapes.size());
  std::iota(order.begin(), order.end(), 0u);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto c) { return shapes[a].area > shapes[c].area; });
  std::vector<char> used(shapes.size(), 0);
  for (std::uint32_t s : order) {
    if (!shapes[s].planar || used[s]) continue;
    const Vec3 d = canonical(shapes[s].normal);
    std::vector<Level> levels;
    for (std::uint32_t t : order)
      if (shapes[t].planar && !used[t] && std::abs(dot(shapes[t].normal, d)) > cos_parallel) {
        used[t] = 1;
        levels.push_back({dot(d, shapes[t].centroid), {t}});
      }
    double lo = INFINITY, hi = -INFINITY;
    for (const Vec3& p : in.mesh.points()) lo = std::min(lo, dot(d, p)), hi = std::max(hi, dot(d, p));
    levels.push_back({lo, {}});
    levels.push_back({hi, {}});
    std::sort(levels.begin(), levels.end(), [](const Level& a, const Level& c) { return a.at < c.at; });
    std::vector<Level> merged;
    for (Level& l : levels) {
      if (!merged.empty() && l.at - merged.back().at < o.min_gap_edges * h) {
        for (auto t : l.surfaces) merged.back().surfaces.push_back(t);
        if (!l.surfaces.empty() && merged.back().surfaces.size() == l.surfaces.size()) merged.back().at = l.at;
        continue;
      }
      merged.push_back(std::move(l));
    }
    for (std::size_t i = 0; i + 1 < merged.size(); ++i) {
      const Level &a = merged[i], &c = merged[i + 1];
      // Between a face and a ridge or apex (a prism's side and the edge across), the sheet of the blocks
      // that meet inside lies nearer the face: both are suggested.
      std::vector<double> fractions = {0.5};
      if (a.surfaces.empty() != c.surfaces.empty()) fractions.push_back(a.surfaces.empty() ? 0.7 : 0.3);
      for (double f : fractions) {
      const double m = a.at + f * (c.at - a.at);
      const auto at = level_pick(in, d, m, h);
      if (!at) continue;
      SheetSuggestion sug;
      sug.command = {{"cmd", "sheet"}, {"at", point_json(*at, scale)}, {"dir", direction_json(d)}};
      sug.source = "feature";
      sug.reason = fmt::format("{} between {} and {} along {}", f == 0.5 ? "mid-sheet" : "sheet", surfaces_words(a), surfaces_words(c),
                               direction_words(d));
      for (const Level* l : {&a, &c})
        for (auto t : l->surfaces)
          for (auto curve : concave_of[t]) {
            if (std::find(sug.curves.begin(), sug.curves.end(), curve) != sug.curves.end()) continue;
            sug.curves.push_back(curve);
            sug.reason += fmt::format("; beside the mirror plane of concave curve {} (surface {})", curve, t);
          }
      sug.priority = 3 + (a.surfaces.empty() ? 0 : 0.5) + (c.surfaces.empty() ? 0 : 0.5) - (f != 0.5 ? 0.25 : 0);
      sug.starting = f == 0.5;
      if (f != 0.5) sug.reason += fmt::format(" ({:.0f}% of the way from the face)", 100 * std::min(f, 1 - f));
      out.push_back(std::move(sug));
      }
    }
  }
}

}  // namespace

bool curve_is_concave(const TetMesh& mesh, const GeometryModel& geometry, CurveId curve) {
  const GeomCurve& c = geometry.curves[curve.index()];
  if (c.kind != CurveKind::sharp || c.surfaces.size() != 2) return false;
  // Boundary faces of the curve's two surfaces, by their vertices: an edge's face on each side.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::array<BoundaryFaceId, 2>> sides;
  for (int k = 0; k < 2; ++k)
    for (BoundaryFaceId f : geometry.surfaces[c.surfaces[k].index()].faces) {
      const auto v = mesh.boundary_face_vertices(f);
      for (int e = 0; e < 3; ++e) {
        auto key = std::minmax(v[e].value, v[(e + 1) % 3].value);
        sides[{key.first, key.second}][k] = f;
      }
    }
  int votes = 0;
  for (const auto& seg : c.segments) {
    auto key = std::minmax(seg[0].value, seg[1].value);
    auto it = sides.find({key.first, key.second});
    if (it == sides.end() || !it->second[0].valid() || !it->second[1].valid()) continue;
    const Vec3 m = 0.5 * (mesh.point(seg[0]) + mesh.point(seg[1]));
    const auto v = mesh.boundary_face_vertices(it->second[1]);
    const Vec3 c1 = (1.0 / 3.0) * (mesh.point(v[0]) + mesh.point(v[1]) + mesh.point(v[2]));
    votes += dot(c1 - m, mesh.boundary_face_normal(it->second[0])) > 0 ? 1 : -1;
  }
  return votes > 0;
}

std::vector<SheetSuggestion> feature_sheets(const SheetTracer& in, double h, const FeatureSheetOptions& o) {
  std::vector<SheetSuggestion> out;
  const auto shapes = surface_shapes(in.mesh, in.geometry, o.planar_deg);
  std::vector<std::vector<std::uint32_t>> concave_of(in.geometry.surfaces.size());
  for (std::uint32_t c = 0; c < in.geometry.curves.size(); ++c)
    if (curve_is_concave(in.mesh, in.geometry, CurveId(c)))
      for (SurfaceId s : in.geometry.curves[c].surfaces) concave_of[s.index()].push_back(c);
  mid_sheets(in, h, shapes, concave_of, o, out);

  // Curved groups: surfaces joined by smooth curves, holding a surface that is not planar.
  std::vector<std::uint32_t> root(in.geometry.surfaces.size());
  std::iota(root.begin(), root.end(), 0u);
  auto find = [&](std::uint32_t s) {
    while (root[s] != s) s = root[s] = root[root[s]];
    return s;
  };
  for (const GeomCurve& c : in.geometry.curves)
    if (c.kind == CurveKind::smooth && c.surfaces.size() == 2) {
      const auto a = find(c.surfaces[0].value), b = find(c.surfaces[1].value);
      if (a != b) root[std::max(a, b)] = std::min(a, b);
    }
  const auto bb = in.mesh.bounding_box();
  const double scale = std::hypot(bb[3] - bb[0], bb[4] - bb[1], bb[5] - bb[2]);
  std::map<std::uint32_t, std::vector<std::uint32_t>> groups;
  for (std::uint32_t s = 0; s < shapes.size(); ++s)
    if (shapes[s].area > 0) groups[find(s)].push_back(s);
  for (const auto& [r, members] : groups) {
    std::uint32_t curved = kInvalidIndex;
    for (auto s : members)
      if (!shapes[s].planar && (curved == kInvalidIndex || shapes[s].area > shapes[curved].area)) curved = s;
    if (curved == kInvalidIndex) continue;
    // The face nearest the surface's area centroid; outward normals pointing at it mean a hole.
    BoundaryFaceId pick;
    double best = INFINITY, facing = 0;
    for (BoundaryFaceId f : in.geometry.surfaces[curved].faces) {
      const auto v = in.mesh.boundary_face_vertices(f);
      const Vec3 c = (1.0 / 3.0) * (in.mesh.point(v[0]) + in.mesh.point(v[1]) + in.mesh.point(v[2]));
      facing += in.mesh.boundary_face_area(f) * dot(shapes[curved].centroid - c, in.mesh.boundary_face_normal(f));
      if (norm(c - shapes[curved].centroid) < best) best = norm(c - shapes[curved].centroid), pick = f;
    }
    const auto v = in.mesh.boundary_face_vertices(pick);
    const Vec3 at = (1.0 / 3.0) * (in.mesh.point(v[0]) + in.mesh.point(v[1]) + in.mesh.point(v[2]));
    SheetSuggestion sug;
    sug.command = {{"cmd", "boundary_sheet"}, {"at", point_json(at, scale)}};
    sug.source = "feature";
    sug.reason = fmt::format("O-grid of the {} on surface{} {}", facing > 0 ? "hole" : "boss or round",
                             members.size() > 1 ? "s" : "", fmt::join(members, ", "));
    sug.priority = 4;
    out.push_back(std::move(sug));
  }
  return out;
}

}  // namespace dualblock
