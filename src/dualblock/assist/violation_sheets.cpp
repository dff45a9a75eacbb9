#include "dualblock/assist/violation_sheets.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

namespace dualblock {

namespace {

struct Emitter {
  const SheetTracer& in;
  double scale, h;
  std::vector<SheetSuggestion>& out;

  void sheet(const Vec3& at, const Vec3& dir, const Violation& v, std::string reason, double priority) {
    if (!(norm(dir) > 0)) return;
    SheetSuggestion s;
    s.command = {{"cmd", "sheet"}, {"at", point_json(at, scale)}, {"dir", direction_json(dir)}};
    s.source = fmt::format("rule {}", v.rule);
    s.rule = v.rule;
    s.reason = fmt::format("rule {}: {}", v.rule, std::move(reason));
    s.priority = priority;
    out.push_back(std::move(s));
  }
  void remove(std::uint32_t id, const Violation& v, std::string reason) {
    SheetSuggestion s;
    s.command = {{"cmd", "remove_sheet"}, {"id", id}};
    s.source = fmt::format("rule {}", v.rule);
    s.rule = v.rule;
    s.reason = fmt::format("rule {}: {}", v.rule, std::move(reason));
    s.priority = 1;
    out.push_back(std::move(s));
  }
  // Three sheets through p along the frame there.
  void axes(const Vec3& p, const Violation& v, const std::string& what) {
    const auto a = frame_axes_at(in, p);
    for (int k = 0; k < 3; ++k)
      sheet(p, a[k], v, fmt::format("{}: a sheet through it along frame axis {}", what, direction_words(a[k])), 5);
  }
  // The sheet halfway between p and q (normal along q - p without its `along` part), pulled into the
  // part towards `inside` when the midpoint lies on or outside the boundary.
  void between(const Vec3& p, const Vec3& q, const Vec3& inside, const Vec3& along, const Violation& v, std::string what) {
    Vec3 d = q - p;
    if (norm(along) > 0) d = d - dot(d, normalized(along)) * normalized(along);
    // Off the boundary by half an edge when the way to `inside` allows (a midpoint of two corners lies on an edge).
    const Vec3 mid = 0.5 * (p + q);
    std::optional<Vec3> at;
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) {
      const Vec3 c = mid + t * (inside - mid);
      if (!in.locator.inside(c)) continue;
      if (!at) at = c;
      if (in.projector.project_on_boundary_facets(c).distance > 0.5 * h) {
        at = c;
        break;
      }
    }
    if (at) sheet(*at, d, v, std::move(what), 6);
  }
};

// Where line l crosses zone z: the mean centroid of its tets with a vertex in the zone.
std::optional<Vec3> line_in_zone(const SheetTracer& in, const DualStructure& dual, std::uint32_t l, std::uint32_t z) {
  Vec3 sum{0, 0, 0};
  std::size_t n = 0;
  for (TetId t : in.singularities.lines[l].tets) {
    bool inside = false;
    for (int k = 0; k < 4 && !inside; ++k) inside = dual.vertex_zone[in.mesh.tet_vertex(t, k).index()] == ZoneId(z);
    if (inside) sum = sum + in.mesh.tet_centroid(t), ++n;
  }
  if (n == 0) return std::nullopt;
  return (1.0 / static_cast<double>(n)) * sum;
}

struct Located {
  Vec3 at;
  Vec3 along{0, 0, 0};
  std::string name;
};

// The pairs of a zone's corners, points or lines, the closest 3 first.
void pairs_between(Emitter& e, const std::vector<Located>& items, const Vec3& inside, const Violation& v) {
  struct Pair { double d; std::size_t i, j; };
  std::vector<Pair> pairs;
  for (std::size_t i = 0; i < items.size(); ++i)
    for (std::size_t j = i + 1; j < items.size(); ++j) pairs.push_back({norm(items[j].at - items[i].at), i, j});
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  for (std::size_t k = 0; k < pairs.size() && k < 3; ++k) {
    const Located &a = items[pairs[k].i], &b = items[pairs[k].j];
    const Vec3 along = norm(a.along) > 0 && norm(b.along) > 0 ? normalized(a.along + (dot(a.along, b.along) < 0 ? -1.0 : 1.0) * b.along)
                                                              : Vec3{0, 0, 0};
    e.between(a.at, b.at, inside, along, v,
              fmt::format("zone {} holds {} and {}: the sheet between them", v.zones.empty() ? 0u : v.zones[0], a.name, b.name));
  }
}

void zone_pairs(Emitter& e, const DualStructure& dual, const Violation& v) {
  if (v.zones.empty()) return;
  const std::uint32_t z = v.zones[0];
  const DualZone& zone = dual.zones[z];
  std::vector<Located> items;
  for (const EntityRef& ent : v.entities) {
    if (ent.kind == "vertex") items.push_back({e.in.geometry.vertices[ent.id].position, {}, fmt::format("vertex {}", ent.id)});
    if (ent.kind == "singular_point")
      items.push_back({e.in.singularities.points[ent.id].position, {}, fmt::format("singular point {}", ent.id)});
    if (ent.kind == "singular_line")
      if (auto at = line_in_zone(e.in, dual, ent.id, z))
        items.push_back({*at, e.in.singularities.lines[ent.id].direction, fmt::format("singular line {}", ent.id)});
    if (ent.kind == "curve" && v.rule == 3 && !items.empty()) {
      const Vec3 p = items.front().at;
      Vec3 best = p;
      double best_d = INFINITY;
      for (const auto& seg : e.in.geometry.curves[ent.id].segments) {
        const Vec3 q = closest_point_on_segment(p, e.in.mesh.point(seg[0]), e.in.mesh.point(seg[1]));
        if (norm(q - p) < best_d) best_d = norm(q - p), best = q;
      }
      items.push_back({best, {}, fmt::format("curve {}", ent.id)});
    }
  }
  pairs_between(e, items, zone.inside, v);
}

std::uint32_t latest_sheet(const Violation& v) {
  std::uint32_t id = 0;
  for (const EntityRef& ent : v.entities)
    if (ent.kind == "sheet") id = std::max(id, ent.id);
  return id;
}

}  // namespace

std::vector<SheetSuggestion> violation_sheets(const SheetTracer& in, double h, const std::vector<AssistSheet>& sheets,
                                              const DualStructure& dual, const ValidityReport& validity) {
  std::vector<SheetSuggestion> out;
  const auto bb = in.mesh.bounding_box();
  Emitter e{in, std::hypot(bb[3] - bb[0], bb[4] - bb[1], bb[5] - bb[2]), h, out};
  for (const Violation& v : validity.violations) {
    switch (v.rule) {
      case 1: {
        // Through the largest zones (or the part's middle when there is none).
        std::vector<std::uint32_t> zones(dual.zones.size());
        for (std::uint32_t z = 0; z < zones.size(); ++z) zones[z] = z;
        std::stable_sort(zones.begin(), zones.end(),
                         [&](auto a, auto b) { return dual.zones[a].vertices.size() > dual.zones[b].vertices.size(); });
        if (zones.empty())
          if (auto at = inside_point(in.locator, v.at, v.at)) e.axes(*at, v, "no three sheets meet; the part's middle");
        for (std::size_t k = 0; k < zones.size() && k < 3; ++k)
          e.axes(dual.zones[zones[k]].inside, v, fmt::format("no three sheets meet; zone {}", zones[k]));
        break;
      }
      case 2: case 3: case 4: case 5: zone_pairs(e, dual, v); break;
      case 6: case 11:
        if (!v.zones.empty()) e.axes(dual.zones[v.zones[0]].inside, v, fmt::format("zone {} is in no block", v.zones[0]));
        break;
      case 7: case 9:
        if (auto id = latest_sheet(v)) e.remove(id, v, fmt::format("sheet {} is one of the sheets named: {}", id, v.message));
        break;
      case 8: {
        const std::uint32_t id = latest_sheet(v);
        e.remove(id, v, fmt::format("sheet {} stops inside the part", id));
        for (const AssistSheet& s : sheets)
          if (s.id == id && s.command.value("cmd", "") == "sheet" && !s.command.contains("snap")) {
            SheetSuggestion snap = out.back();
            snap.command = s.command;
            snap.command["snap"] = std::round(8 * h * 1e4) / 1e4;
            snap.reason = fmt::format("rule 8: sheet {} stops inside the part: its pick with snap (run remove_sheet {} first)", id, id);
            snap.priority = 2;
            snap.replaces = id;
            out.push_back(std::move(snap));
          }
        break;
      }
      case 10: {
        std::vector<Vec3> nodes;
        for (const EntityRef& ent : v.entities)
          if (ent.kind == "dual_node" && ent.id < dual.nodes.size()) nodes.push_back(dual.nodes[ent.id].centre);
        if (nodes.size() >= 2) e.between(nodes[0], nodes[1], v.at, {0, 0, 0}, v, "two crossings that no sheet separates: the sheet between them");
        break;
      }
      default: break;
    }
  }
  return out;
}

}  // namespace dualblock
