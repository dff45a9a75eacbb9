#include "dualblock/dual/validity.h"

#include <algorithm>
#include <map>

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace dualblock {

namespace {

// "3 and 7", "3, 5 and 7".
template <class T>
std::string list_text(const std::vector<T>& ids) {
  std::string out;
  for (std::size_t i = 0; i < ids.size(); ++i) {
    if (i > 0) out += i + 1 == ids.size() ? " and " : ", ";
    out += fmt::format("{}", ids[i]);
  }
  return out;
}

// The singular lines of a zone that rules 4-5 count (3-5 lines left out when relaxed).
std::vector<std::uint32_t> counted_lines(const DualZone& zone, const SingularityGraph& singularities,
                                         const ValidityOptions& options) {
  std::vector<std::uint32_t> lines;
  for (std::uint32_t l : zone.lines)
    if (!(options.relax_3_5_lines && singularities.lines[l].mixed_3_5)) lines.push_back(l);
  return lines;
}

// The singular points of a zone on the boundary (or inside) that rules 2-5 count.
std::vector<std::uint32_t> counted_points(const DualZone& zone, bool boundary, const SingularityGraph& singularities,
                                          const ValidityOptions& options) {
  std::vector<std::uint32_t> points;
  for (std::uint32_t p : zone.points) {
    const SingularPoint& point = singularities.points[p];
    if (point.boundary != boundary) continue;
    if (options.relax_3_5_lines && !point.lines.empty() &&
        std::all_of(point.lines.begin(), point.lines.end(), [&](std::uint32_t l) { return singularities.lines[l].mixed_3_5; }))
      continue;
    points.push_back(p);
  }
  return points;
}

// Rule 7's first half: a sheet bounding no zone on one side (it runs against another sheet or the boundary).
void sheets_with_an_empty_side(const TetMesh& mesh, const std::vector<SheetRef>& sheets, const DualStructure& dual,
                               std::vector<Violation>& out) {
  for (const SheetRef& ref : sheets) {
    bool side[2] = {false, false};
    Vec3 at{0, 0, 0};
    bool have_at = false;
    // The two ends of every edge it cuts lie on its two sides; a side whose ends all lie in no zone
    // is boxed in.
    for (const EdgeCut& c : ref.sheet->cuts) {
      if (!have_at) at = c.point, have_at = true;
      for (VertexId v : mesh.edge_vertices(c.edge)) {
        if (!dual.vertex_zone[v.index()].valid()) continue;
        side[dot(mesh.point(v) - c.point, c.normal) > 0 ? 1 : 0] = true;
      }
      if (side[0] && side[1]) break;
    }
    if (side[0] && side[1]) continue;
    Violation v{7, "", {}, {{"sheet", ref.id}}, at};
    v.message = !side[0] && !side[1]
                    ? fmt::format("sheet {} bounds no zone on either side", ref.id)
                    : fmt::format("sheet {} bounds no zone on its {} side: it runs against another sheet or the boundary "
                                  "with no mesh vertex between them",
                                  ref.id, side[0] ? "positive" : "negative");
    out.push_back(std::move(v));
  }
}

// Rule 7's second half: two sheets within one edge of each other. They cut the same edges, so no
// vertex lies between them and the zone they should bound has no place in the mesh. Crossing sheets
// share only the few edges along their crossing line.
void sheets_side_by_side(const std::vector<SheetRef>& sheets, std::vector<Violation>& out) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> edge_sheet;  // (edge, sheet id), one per cut
  for (const SheetRef& ref : sheets)
    for (const EdgeCut& c : ref.sheet->cuts) edge_sheet.emplace_back(c.edge.value, ref.id);
  std::sort(edge_sheet.begin(), edge_sheet.end());
  edge_sheet.erase(std::unique(edge_sheet.begin(), edge_sheet.end()), edge_sheet.end());
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::size_t> shared;
  for (std::size_t b = 0; b < edge_sheet.size();) {
    std::size_t e = b + 1;
    while (e < edge_sheet.size() && edge_sheet[e].first == edge_sheet[b].first) ++e;
    for (std::size_t i = b; i < e; ++i)
      for (std::size_t j = i + 1; j < e; ++j) ++shared[{edge_sheet[i].second, edge_sheet[j].second}];
    b = e;
  }
  std::map<std::uint32_t, const SheetRef*> by_id;
  for (const SheetRef& ref : sheets) by_id[ref.id] = &ref;
  for (const auto& [pair, count] : shared) {
    const DualSheet& a = *by_id.at(pair.first)->sheet;
    const DualSheet& b = *by_id.at(pair.second)->sheet;
    const std::size_t smaller = std::min(a.cuts.size(), b.cuts.size());
    if (2 * count < smaller) continue;
    Violation v{7, "", {}, {{"sheet", pair.first}, {"sheet", pair.second}}, a.cuts.front().point};
    v.message = fmt::format("sheets {} and {} run within one mesh edge of each other ({} of the {} edges the smaller "
                            "cuts are cut by both): no mesh vertex lies between them; remove one or move it",
                            pair.first, pair.second, count, smaller);
    out.push_back(std::move(v));
  }
}

}  // namespace

std::vector<Violation> check_rule_1(const TetMesh& mesh, const std::vector<SheetRef>& sheets, const DualStructure& dual) {
  std::vector<Violation> out;
  if (!dual.nodes.empty()) return out;
  Violation v;
  v.rule = 1;
  const auto bb = mesh.bounding_box();
  v.at = {(bb[0] + bb[3]) / 2, (bb[1] + bb[4]) / 2, (bb[2] + bb[5]) / 2};
  v.message = sheets.size() < 3
                  ? fmt::format("no three sheets meet anywhere: there {} {} sheet{}, a block needs three crossing ones",
                                sheets.size() == 1 ? "is" : "are", sheets.size(), sheets.size() == 1 ? "" : "s")
                  : "no three sheets meet anywhere: add a sheet that crosses two existing crossing sheets";
  for (const SheetRef& s : sheets) v.entities.push_back({"sheet", s.id});
  out.push_back(std::move(v));
  return out;
}

std::vector<Violation> check_rule_2(const GeometryModel& geometry, const SingularityGraph& singularities,
                                    const DualStructure& dual, const ValidityOptions& options) {
  std::vector<Violation> out;
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z) {
    const DualZone& zone = dual.zones[z];
    if (!zone.boundary()) continue;
    const auto points = counted_points(zone, true, singularities, options);
    if (zone.corners.size() + points.size() <= 1) continue;
    Violation v{2, "", {z}, {}, zone.inside};
    std::vector<std::uint32_t> ids;
    for (GeomVertexId g : zone.corners) {
      ids.push_back(g.value);
      v.entities.push_back({"vertex", g.value});
    }
    for (std::uint32_t p : points) v.entities.push_back({"singular_point", p});
    std::string what;
    if (!ids.empty()) what = fmt::format("geometric vertices {}", list_text(ids));
    if (ids.size() == 1) {
      const Vec3& p = geometry.vertices[ids[0]].position;
      what = fmt::format("geometric vertex {} at ({:.4g}, {:.4g}, {:.4g})", ids[0], p[0], p[1], p[2]);
    }
    if (!points.empty())
      what += fmt::format("{}boundary singular point{} {}", what.empty() ? "" : " and ", points.size() > 1 ? "s" : "",
                          list_text(points));
    v.message = fmt::format("zone {} contains {}: add a sheet between them", z, what);
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<Violation> check_rule_3(const SingularityGraph& singularities, const DualStructure& dual,
                                    const ValidityOptions& options) {
  std::vector<Violation> out;
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z) {
    const DualZone& zone = dual.zones[z];
    if (!zone.boundary()) continue;
    const auto points = counted_points(zone, true, singularities, options);
    if (points.empty() || zone.sharp_curves.empty()) continue;
    Violation v{3, "", {z}, {}, zone.inside};
    std::vector<std::uint32_t> curves;
    for (CurveId c : zone.sharp_curves) {
      curves.push_back(c.value);
      v.entities.push_back({"curve", c.value});
    }
    for (std::uint32_t p : points) v.entities.push_back({"singular_point", p});
    v.message = fmt::format("zone {} holds boundary singular point {} and lies along curve{} {}: add a sheet "
                            "separating the point from the curve",
                            z, list_text(points), curves.size() > 1 ? "s" : "", list_text(curves));
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<Violation> check_rule_4(const SingularityGraph& singularities, const DualStructure& dual,
                                    const ValidityOptions& options) {
  std::vector<Violation> out;
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z) {
    const DualZone& zone = dual.zones[z];
    if (zone.boundary()) continue;
    const auto points = counted_points(zone, false, singularities, options);
    if (points.size() <= 1) continue;
    Violation v{4, "", {z}, {}, zone.inside};
    for (std::uint32_t p : points) v.entities.push_back({"singular_point", p});
    v.message = fmt::format("zone {} contains singular points {}: add a sheet between them", z, list_text(points));
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<Violation> check_rule_5(const SingularityGraph& singularities, const DualStructure& dual,
                                    const ValidityOptions& options) {
  std::vector<Violation> out;
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z) {
    const DualZone& zone = dual.zones[z];
    if (zone.boundary() || !counted_points(zone, false, singularities, options).empty()) continue;
    const auto lines = counted_lines(zone, singularities, options);
    if (lines.size() <= 1) continue;
    Violation v{5, "", {z}, {}, zone.inside};
    for (std::uint32_t l : lines) v.entities.push_back({"singular_line", l});
    v.message = fmt::format("zone {} is crossed by singular lines {}: add a sheet between them", z, list_text(lines));
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<Violation> check_rule_6(const std::vector<SheetRef>& sheets, const DualStructure& dual) {
  std::vector<Violation> out;
  if (sheets.empty()) return out;
  for (std::uint32_t z = 0; z < dual.zones.size(); ++z) {
    const DualZone& zone = dual.zones[z];
    if (!zone.bounding_sheets.empty()) continue;
    out.push_back({6, fmt::format("zone {} touches no sheet: it is cut off from the dual structure", z), {z}, {}, zone.inside});
  }
  return out;
}

std::vector<Violation> check_rule_7(const TetMesh& mesh, const std::vector<SheetRef>& sheets, const DualStructure& dual) {
  std::vector<Violation> out;
  sheets_with_an_empty_side(mesh, sheets, dual, out);
  sheets_side_by_side(sheets, out);
  return out;
}

std::vector<Violation> check_rule_8(const std::vector<SheetRef>& sheets) {
  std::vector<Violation> out;
  for (const SheetRef& ref : sheets) {
    std::vector<const SheetStop*> stops;
    for (const SheetStop& stop : ref.sheet->stops)
      if (stop.reason != SheetStop::Reason::boundary_layer_end) stops.push_back(&stop);
    if (stops.empty()) continue;
    Violation v{8, "", {}, {{"sheet", ref.id}}, stops.front()->at};
    v.message = fmt::format("sheet {} ends inside the part ({}{}): a sheet must close or end on the boundary; remove it "
                            "or pick it where it does not meet a singularity",
                            ref.id, stops.front()->message,
                            stops.size() > 1 ? fmt::format(", and {} more stop{}", stops.size() - 1, stops.size() > 2 ? "s" : "")
                                             : std::string());
    out.push_back(std::move(v));
  }
  return out;
}

std::vector<Violation> corner_warnings(const TetMesh& mesh, const GeometryModel& geometry,
                                       const std::vector<SheetRef>& sheets) {
  std::vector<Violation> out;
  for (const SheetRef& ref : sheets) {
    std::map<std::uint32_t, double> nearest;  // corner geometric vertex -> distance / edge length
    for (const EdgeCut& c : ref.sheet->cuts) {
      const auto ends = mesh.edge_vertices(c.edge);
      const double len = norm(mesh.point(ends[1]) - mesh.point(ends[0]));
      if (!(len > 0)) continue;
      for (VertexId v : ends) {
        const Classification& cls = geometry.vertex_classification[v.index()];
        if (cls.dim != 0 || cls.id >= geometry.vertices.size() || !geometry.vertices[cls.id].corner) continue;
        const double f = norm(c.point - mesh.point(v)) / len;
        auto [it, inserted] = nearest.try_emplace(cls.id, f);
        if (!inserted) it->second = std::min(it->second, f);
      }
    }
    for (const auto& [corner, f] : nearest) {
      if (f >= 0.2) continue;
      const Vec3& p = geometry.vertices[corner].position;
      Violation w{0, "", {}, {{"sheet", ref.id}, {"vertex", corner}}, p};
      w.message = fmt::format("sheet {} passes {:.0f}% of an edge from corner vertex {} at ({:.4g}, {:.4g}, {:.4g}): the "
                              "corner may land in either zone; move the sheet off it",
                              ref.id, 100 * f, corner, p[0], p[1], p[2]);
      out.push_back(std::move(w));
    }
  }
  return out;
}

ValidityReport check_validity(const TetMesh& mesh, const GeometryModel& geometry, const SingularityGraph& singularities,
                              const std::vector<SheetRef>& sheets, const DualStructure& dual,
                              const ValidityOptions& options) {
  ValidityReport report;
  report.dual_nodes = dual.nodes.size();
  auto& out = report.violations;
  const std::vector<Violation> by_rule[] = {check_rule_1(mesh, sheets, dual),
                                            check_rule_2(geometry, singularities, dual, options),
                                            check_rule_3(singularities, dual, options),
                                            check_rule_4(singularities, dual, options),
                                            check_rule_5(singularities, dual, options),
                                            check_rule_6(sheets, dual),
                                            check_rule_7(mesh, sheets, dual),
                                            check_rule_8(sheets)};
  for (const auto& rule : by_rule) out.insert(out.end(), rule.begin(), rule.end());
  // Rules 9-11: what `blocks` would meet (the octants at every dual node, faces, coverage).
  report.topology = assemble_block_topology(mesh, sheets, dual, options.topology);
  for (const Violation& v : report.topology.problems) out.push_back(v);
  report.valid = out.empty();
  report.warnings = corner_warnings(mesh, geometry, sheets);
  return report;
}

}  // namespace dualblock
