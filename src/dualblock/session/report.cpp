#include "dualblock/session/report.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "dualblock/hex/block_angles.h"
#include "dualblock/session/session.h"

namespace dualblock {

ClassificationCounts count_classification(const GeometryModel& geometry) {
  ClassificationCounts c;
  for (const auto& cl : geometry.vertex_classification) {
    switch (cl.dim) {
      case 0: ++c.on_vertex; break;
      case 1: ++c.on_curve; break;
      case 2: ++c.on_surface; break;
      default: ++c.interior; break;
    }
  }
  return c;
}

nlohmann::json geometry_entities_report(const Model& model) {
  using nlohmann::json;
  const TetMesh& mesh = model.mesh;
  const GeometryModel& geo = model.geometry;
  json vertices = json::array(), curves = json::array(), surfaces = json::array();
  for (std::size_t v = 0; v < geo.vertices.size(); ++v) {
    const GeomVertex& g = geo.vertices[v];
    vertices.push_back({{"id", v}, {"at", {g.position[0], g.position[1], g.position[2]}}, {"corner", g.corner}, {"tag", g.source_tag}});
  }
  for (std::size_t c = 0; c < geo.curves.size(); ++c) {
    const GeomCurve& g = geo.curves[c];
    double length = 0;
    for (const auto& seg : g.segments) length += norm(mesh.point(seg[1]) - mesh.point(seg[0]));
    json ends = json::array(), faces = json::array();
    for (GeomVertexId v : g.vertices) ends.push_back(v.value);
    for (SurfaceId s : g.surfaces) faces.push_back(s.value);
    curves.push_back({{"id", c}, {"kind", to_string(g.kind)}, {"vertices", ends}, {"surfaces", faces}, {"length", length},
                      {"dihedral_deg", g.mean_dihedral_deg}, {"max_dihedral_deg", g.max_dihedral_deg},
                      {"dihedral_source", g.dihedral_from_cad ? "cad" : "mesh"}, {"tag", g.source_tag}});
  }
  for (std::size_t s = 0; s < geo.surfaces.size(); ++s) {
    const GeomSurface& g = geo.surfaces[s];
    double area = 0;
    Vec3 lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
    Vec3 hi = -1.0 * lo;
    for (BoundaryFaceId f : g.faces) {
      const auto fv = mesh.boundary_face_vertices(f);
      area += 0.5 * norm(cross(mesh.point(fv[1]) - mesh.point(fv[0]), mesh.point(fv[2]) - mesh.point(fv[0])));
      for (VertexId v : fv)
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], mesh.point(v)[k]), hi[k] = std::max(hi[k], mesh.point(v)[k]);
    }
    json bounding = g.faces.empty() ? json(nullptr) : json{lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
    json bounding_curves = json::array();
    for (CurveId c : g.curves) bounding_curves.push_back(c.value);
    surfaces.push_back({{"id", s}, {"faces", g.faces.size()}, {"area", area}, {"bbox", bounding}, {"curves", bounding_curves},
                        {"tag", g.source_tag}});
  }
  return {{"vertices", vertices}, {"curves", curves}, {"surfaces", surfaces}};
}

std::string format_geometry_entities(const nlohmann::json& e) {
  std::string out;
  for (const auto& v : e.at("vertices")) {
    const auto& at = v.at("at");
    out += fmt::format("vertex {:<4} ({:.6g}, {:.6g}, {:.6g}){}\n", v.at("id").get<int>(), at[0].get<double>(),
                       at[1].get<double>(), at[2].get<double>(), v.at("corner").get<bool>() ? " corner" : "");
  }
  for (const auto& c : e.at("curves"))
    out += fmt::format("curve {:<5} {}, dihedral {:.1f} deg (max {:.1f}), length {:.4g}, vertices {}, surfaces {}\n",
                       c.at("id").get<int>(), c.at("kind").get<std::string>(), c.at("dihedral_deg").get<double>(),
                       c.at("max_dihedral_deg").get<double>(), c.at("length").get<double>(), c.at("vertices").dump(),
                       c.at("surfaces").dump());
  for (const auto& s : e.at("surfaces")) {
    std::string box = "no faces";
    if (!s.at("bbox").is_null()) {
      const auto& b = s.at("bbox");
      box = fmt::format("[{:.4g}, {:.4g}] x [{:.4g}, {:.4g}] x [{:.4g}, {:.4g}]", b[0].get<double>(), b[3].get<double>(),
                        b[1].get<double>(), b[4].get<double>(), b[2].get<double>(), b[5].get<double>());
    }
    out += fmt::format("surface {:<3} area {:.4g}, {} faces, {}, curves {}\n", s.at("id").get<int>(), s.at("area").get<double>(),
                       s.at("faces").get<std::size_t>(), box, s.at("curves").dump());
  }
  return out;
}

// mesh.walls: the thinnest wall and the one with the fewest tets across (mesh/wall_thickness.h).
static nlohmann::json walls_json(const WallInfo& walls) {
  const auto sample = [](const std::optional<WallSample>& w) {
    if (!w) return nlohmann::json();
    return nlohmann::json{{"thickness", w->thickness}, {"tets_crossed", w->tets_crossed}, {"edges_across", w->edges_across},
                          {"at", {w->at[0], w->at[1], w->at[2]}},
                {"face", w->face.value}};
  };
  return {{"thinnest", sample(walls.thinnest)},
          {"fewest_edges", sample(walls.fewest_edges)},
          {"thin_area_fraction", walls.thin_area_fraction}};
}

nlohmann::json model_report(const Model& model) {
  using nlohmann::json;
  const TetMesh& mesh = model.mesh;
  const GeometryModel& geo = model.geometry;
  const ClassificationCounts cls = count_classification(geo);
  std::size_t corners = 0;
  for (const auto& v : geo.vertices) corners += v.corner ? 1 : 0;

  json r;
  r["model"] = {{"path", model.info.path}, {"format", model.info.format}};
  r["mesh"] = {{"vertices", mesh.num_vertices()},
               {"tets", mesh.num_tets()},
               {"edges", mesh.num_edges()},
               {"boundary_faces", mesh.num_boundary_faces()},
               {"flipped_tets", model.info.flipped_tets},
               {"unreferenced_vertices", model.info.unreferenced_vertices},
               {"ignored_cells", model.info.ignored_cells},
               {"min_shape", model.info.min_tet_shape},
               {"slivers", model.info.sliver_tets},
               {"walls", walls_json(model.info.walls)}};
  r["geometry"] = {{"source", geo.source},
                   {"vertices", geo.vertices.size()},
                   {"corners", corners},
                   {"curves", geo.curves.size()},
                   {"sharp_curves", geo.count_curves(CurveKind::sharp)},
                   {"smooth_curves", geo.count_curves(CurveKind::smooth)},
                   {"seam_curves", geo.count_curves(CurveKind::seam)},
                   {"surfaces", geo.surfaces.size()},
                   {"volumes", geo.volumes.size()},
                   {"cad_projection", geo.cad != nullptr}};
  r["classification"] = {{"on_vertex", cls.on_vertex},
                         {"on_curve", cls.on_curve},
                         {"on_surface", cls.on_surface},
                         {"interior", cls.interior}};
  const auto bb = mesh.bounding_box();
  r["bbox"] = json::array({bb[0], bb[1], bb[2], bb[3], bb[4], bb[5]});
  r["volume"] = mesh.total_volume();
  r["frames_present"] = model.frame_axes.has_value();
  r["timings_s"] = {{"load", model.info.load_seconds}, {"read", model.info.read_seconds}, {"mesh", model.info.mesh_seconds}};
  if (model.info.gmsh) {
    r["gmsh"] = {{"version", model.info.gmsh->version},
                 {"algorithm3d", model.info.gmsh->algorithm3d},
                 {"threads", model.info.gmsh->threads},
                 {"size", model.info.gmsh->size},
                 {"optimise", model.info.gmsh->optimise},
                 {"extra_optimisation", model.info.gmsh->extra},
                 {"optimise_s", model.info.gmsh->optimise_seconds},
                 {"thin_wall_size", model.info.gmsh->thin_wall_size > 0 ? json(model.info.gmsh->thin_wall_size) : json()}};
  } else {
    r["gmsh"] = nullptr;
  }
  json defects = json::array();
  for (const CadDefect& d : model.info.cad_defects)
    defects.push_back({{"kind", d.kind}, {"ids", d.ids}, {"tags", d.tags}, {"at", {d.at[0], d.at[1], d.at[2]}}, {"size", d.size}});
  const CadHealInfo& heal = model.info.cad_heal;
  r["cad"] = {{"defects", defects},
              {"threshold", model.info.cad_defect_threshold},
              {"healing", {{"tried", heal.tried}, {"applied", heal.applied}, {"defects_after", heal.defects_after}, {"message", heal.message}}}};
  r["warnings"] = model.info.warnings;
  return r;
}

namespace {
const char* end_kind_name(LineEnd::Kind kind) {
  switch (kind) {
    case LineEnd::Kind::boundary: return "boundary";
    case LineEnd::Kind::point: return "point";
    case LineEnd::Kind::open: return "open";
    case LineEnd::Kind::loop: return "loop";
  }
  return "?";
}
}  // namespace

nlohmann::json frame_report(const FrameStage& stage) {
  using nlohmann::json;
  json r;
  r["frame"] = {{"source", stage.field.source},
                {"energy", stage.metrics.energy},
                {"energy_per_edge", stage.metrics.energy_per_edge},
                {"alignment_deg_max", stage.metrics.alignment_deg_max},
                {"alignment_deg_mean", stage.metrics.alignment_deg_mean},
                {"iterations", stage.metrics.iterations},
                {"tau", stage.tau ? nlohmann::json(*stage.tau) : nlohmann::json()},
                {"max_file_deviation_deg", stage.max_file_deviation_deg}};
  // The sheets a second `frame` traced again from their picks: which now stop.
  json retraced = json::array();
  const auto status = [](SheetStatus s) { return s == SheetStatus::closed ? "closed" : "stopped"; };
  for (const RetracedSheet& s : stage.retraced)
    retraced.push_back({{"id", s.id}, {"status", status(s.status)}, {"was", status(s.was)}, {"tets", s.tets},
                        {"tets_before", s.tets_before}});
  r["frame"]["retraced"] = retraced;
  const SingularityGraph& g = stage.singularities;
  json lines = json::array();
  for (const SingularLine& line : g.lines) {
    json ends = json::array();
    for (const LineEnd& end : line.ends) {
      json e = {{"kind", end_kind_name(end.kind)}, {"at", {end.position[0], end.position[1], end.position[2]}}};
      if (end.kind == LineEnd::Kind::point) e["point"] = end.point;
      ends.push_back(e);
    }
    lines.push_back({{"valence", line.valence},
                     {"mixed_3_5", line.mixed_3_5},
                     {"tets", line.tets.size()},
                     {"length", line.length},
                     {"direction", {line.direction[0], line.direction[1], line.direction[2]}},
                     {"ends", ends},
                     {"edge_length", line.edge_length},
                     {"spurious", line.spurious}});
  }
  json points = json::array();
  for (const SingularPoint& p : g.points)
    points.push_back({{"boundary", p.boundary}, {"tets", p.tets.size()}, {"at", {p.position[0], p.position[1], p.position[2]}},
                      {"lines", p.lines}, {"spurious", p.spurious}});
  r["singularity"] = {{"singular_tets", g.singular_tets()},
                      {"lines_spurious", g.spurious_lines()},
                      {"points_spurious", g.spurious_points()},
                      {"lines", g.lines.size()},
                      {"points_interior", g.interior_points()},
                      {"points_boundary", g.boundary_points()},
                      {"lines_3_5", g.mixed_lines()},
                      {"line_list", lines},
                      {"point_list", points}};
  return r;
}

nlohmann::json sheets_report(const std::vector<SessionSheet>& sheets) {
  using nlohmann::json;
  json list = json::array();
  for (const SessionSheet& s : sheets) {
    json stops = json::array();
    for (const SheetStop& stop : s.sheet->stops)
      stops.push_back({{"reason", to_string(stop.reason)}, {"at", {stop.at[0], stop.at[1], stop.at[2]}}, {"message", stop.message}});
    list.push_back({{"id", s.id},
                    {"kind", to_string(s.sheet->kind)},
                    {"tets", s.sheet->tets().size()},
                    {"status", s.sheet->status == SheetStatus::closed ? "closed" : "stopped"},
                    {"stops", stops},
                    {"self_intersections", s.sheet->self_intersections},
                    {"time_ms", 1000 * s.sheet->seconds}});
    if (s.sheet->kind == SheetKind::boundary) {
      list.back()["offset"] = s.sheet->boundary_offset;
      list.back()["offset_rule"] = s.sheet->boundary_offset_rule;
    }
    // Where the sheet went: a sheet picked in one region may follow the field far from it.
    const Vec3& a = s.sheet->start_point;
    const Vec3& n = s.sheet->start_normal;
    const Vec3& d = s.sheet->start_direction;
    // axis: the frame axis taken (the plane's normal for a plane sheet); angle_deg: its angle to the
    // requested direction, next_angle_deg: that of the next closest axis (close to angle_deg: ambiguous).
    list.back()["start"] = {{"at", {a[0], a[1], a[2]}},
                            {"normal", {n[0], n[1], n[2]}},
                            {"axis", {n[0], n[1], n[2]}},
                            {"dir", {d[0], d[1], d[2]}},
                            {"angle_deg", s.sheet->start_angle_deg},
                            {"next_angle_deg", s.sheet->start_next_angle_deg}};
    list.back()["warnings"] = s.sheet->warnings;
    // The frame at the pick: each axis with its angles to x, y and z and the world axis it is nearest.
    if (norm(s.sheet->start_axes[0]) > 0) {
      json axes = json::array();
      for (const Vec3& a : s.sheet->start_axes) {
        int nearest = 0;
        for (int k = 1; k < 3; ++k)
          if (std::abs(a[k]) > std::abs(a[nearest])) nearest = k;
        json angles = json::array();
        for (int k = 0; k < 3; ++k) angles.push_back(std::acos(std::clamp(std::abs(a[k]), 0.0, 1.0)) * 180.0 / 3.14159265358979323846);
        axes.push_back({{"axis", {a[0], a[1], a[2]}},
                        {"angles_deg", angles},
                        {"nearest", std::string(a[nearest] < 0 ? "-" : "+") + "xyz"[nearest]}});
      }
      list.back()["start"]["axes"] = axes;
    }
    if (const auto& snap = s.sheet->snap) {
      const Vec3& p = snap->picked;
      list.back()["snap"] = {{"radius", snap->radius},
                             {"step", snap->step},
                             {"offset", snap->offset ? nlohmann::json(*snap->offset) : nlohmann::json()},
                             {"picked", {p[0], p[1], p[2]}},
                             {"tried", snap->tried}};
    }
    if (!s.sheet->cuts.empty()) {
      Vec3 lo = s.sheet->cuts.front().point, hi = lo;
      for (const EdgeCut& c : s.sheet->cuts)
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], c.point[k]), hi[k] = std::max(hi[k], c.point[k]);
      list.back()["bbox"] = {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
    }
  }
  return list;
}

nlohmann::json scans_report(const std::vector<std::shared_ptr<const ScanStage>>& scans) {
  using nlohmann::json;
  const auto vec = [](const Vec3& v) { return json::array({v[0], v[1], v[2]}); };
  json list = json::array();
  for (const auto& stage : scans) {
    const SheetScan& scan = stage->scan;
    json offsets = json::array();
    std::size_t closed = 0;
    for (const ScanEntry& e : scan.entries) {
      json entry = {{"offset", e.offset}, {"at", vec(e.at)}};
      if (!e.traced) {
        entry["status"] = "none";
        entry["error"] = e.error;
      } else {
        closed += e.status == SheetStatus::closed;
        json stops = json::array();
        for (const SheetStop& stop : e.stops) {
          json j = {{"reason", to_string(stop.reason)}, {"at", vec(stop.at)}, {"tets", stop.tets}};
          if (stop.singular_entity != kInvalidIndex)
            j[stop.reason == SheetStop::Reason::singular_point ? "point" : "line"] = stop.singular_entity;
          stops.push_back(std::move(j));
        }
        entry["status"] = e.status == SheetStatus::closed ? "closed" : "stopped";
        entry["tets"] = e.tets;
        entry["stops"] = std::move(stops);
        entry["bbox"] = e.bbox;
        entry["axis"] = vec(e.axis);
      }
      offsets.push_back(std::move(entry));
    }
    const auto nearest = scan.nearest_closed();
    list.push_back({{"at", vec(scan.point)},
                    {"dir", vec(scan.direction)},
                    {"axis", vec(scan.axis)},
                    {"range", stage->range},
                    {"step", scan.step},
                    {"closed", closed},
                    {"nearest_closed", nearest ? json(*nearest) : json()},
                    {"offsets", std::move(offsets)},
                    {"time_ms", 1000 * stage->seconds}});
  }
  return list;
}

nlohmann::json validity_report(const CheckStage& check) {
  using nlohmann::json;
  json violations = json::array();
  for (const Violation& v : check.validity.violations) {
    json entities = json::array();
    for (const EntityRef& e : v.entities) entities.push_back({{"kind", e.kind}, {"id", e.id}});
    violations.push_back({{"rule", v.rule}, {"message", v.message}, {"zones", v.zones}, {"entities", entities},
                          {"at", {v.at[0], v.at[1], v.at[2]}}});
  }
  const char* dims[4] = {"vertex", "curve", "surface", "volume"};
  json zones = json::array();
  for (const DualZone& z : check.dual.zones)
    zones.push_back({{"id", zones.size()},
                     {"on", dims[std::min<int>(z.dim, 3)]},
                     {"entities", z.entities},
                     {"tets", z.tets.size()},
                     {"vertices", z.vertices.size()},
                     {"sheets", z.bounding_sheets},
                     {"lines", z.lines},
                     {"points", z.points},
                     {"centre", {z.centre[0], z.centre[1], z.centre[2]}}});
  json nodes = json::array();
  for (const DualNode& n : check.dual.nodes)
    nodes.push_back({{"sheets", {n.label[0].sheet, n.label[1].sheet, n.label[2].sheet}},
                     {"tets", n.tets.size()},
                     {"at", {n.centre[0], n.centre[1], n.centre[2]}}});
  json warnings = json::array();
  for (const Violation& w : check.validity.warnings) {
    json entities = json::array();
    for (const EntityRef& e : w.entities) entities.push_back({{"kind", e.kind}, {"id", e.id}});
    warnings.push_back({{"message", w.message}, {"entities", entities}, {"at", {w.at[0], w.at[1], w.at[2]}}});
  }
  // Zones that are a corner of no block: regions the blocks would leave out of the mesh.
  json uncovered = json::array();
  for (std::uint32_t z : check.validity.topology.uncovered_zones) {
    const DualZone& zone = check.dual.zones[z];
    uncovered.push_back({{"zone", z}, {"tets", zone.tets.size()}, {"at", {zone.inside[0], zone.inside[1], zone.inside[2]}}});
  }
  return {{"valid", check.validity.valid},
          {"uncovered", uncovered},
          {"dual_zones", check.dual.zones.size()},
          {"dual_nodes", check.validity.dual_nodes},
          {"violations", violations},
          {"warnings", warnings},
          {"zone_list", zones},
          {"node_list", nodes}};
}

nlohmann::json blocks_report(const BlockStructure& b) {
  // Where each zone's node went and which nodes make each block: a collapsed or gapped block is read
  // from these (the problems name node ids, which are zone ids).
  const char* dims[4] = {"vertex", "curve", "surface", "volume"};
  nlohmann::json nodes = nlohmann::json::array();
  for (const PrimalNode& n : b.nodes)
    nodes.push_back(nlohmann::json{{"zone", n.zone},
                                   {"at", {n.position[0], n.position[1], n.position[2]}},
                                   {"on", dims[std::min<int>(n.on.dim, 3)]},
                                   {"id", n.on.id}});
  nlohmann::json blocks = nlohmann::json::array();
  for (const Block& block : b.blocks)
    blocks.push_back({{"dual_node", block.dual_node}, {"nodes", block.nodes}, {"min_corner_jacobian", block.min_corner_jacobian}});
  return {{"count", b.blocks.size()},         {"nodes", b.used_nodes()},
          {"faces", b.faces.size()},          {"boundary_faces", b.boundary_faces()},
          {"edges", b.edges.size()},          {"min_corner_jacobian", b.min_corner_jacobian},
          {"conforming", b.conforming},       {"problems", b.conformity_problems},
          {"node_list", nodes},               {"block_list", blocks}};
}

std::string format_model_report(const nlohmann::json& r) {
  std::string out;
  const auto& m = r.at("mesh");
  const auto& g = r.at("geometry");
  const auto& c = r.at("classification");
  const auto& bb = r.at("bbox");
  out += fmt::format("model           {} ({})\n", r.at("model").at("path").get<std::string>(),
                     r.at("model").at("format").get<std::string>());
  out += fmt::format("mesh            {} vertices, {} tets, {} boundary faces, {} flipped tets\n",
                     m.at("vertices").get<std::size_t>(), m.at("tets").get<std::size_t>(),
                     m.at("boundary_faces").get<std::size_t>(), m.at("flipped_tets").get<std::size_t>());
  out += fmt::format("geometry        {} vertices ({} corners), {} curves ({} sharp, {} smooth, {} seam), {} surfaces, {} volumes [{}]\n",
                     g.at("vertices").get<std::size_t>(), g.at("corners").get<std::size_t>(),
                     g.at("curves").get<std::size_t>(), g.at("sharp_curves").get<std::size_t>(),
                     g.at("smooth_curves").get<std::size_t>(), g.at("seam_curves").get<std::size_t>(),
                     g.at("surfaces").get<std::size_t>(), g.at("volumes").get<std::size_t>(),
                     g.at("source").get<std::string>());
  out += fmt::format("classification  {} on vertices, {} on curves, {} on surfaces, {} interior\n",
                     c.at("on_vertex").get<std::size_t>(), c.at("on_curve").get<std::size_t>(),
                     c.at("on_surface").get<std::size_t>(), c.at("interior").get<std::size_t>());
  out += fmt::format("bounding box    [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}] x [{:.6g}, {:.6g}]\n", bb[0].get<double>(),
                     bb[3].get<double>(), bb[1].get<double>(), bb[4].get<double>(), bb[2].get<double>(), bb[5].get<double>());
  out += fmt::format("volume          {:.6g}\n", r.at("volume").get<double>());
  out += fmt::format("frames          {}\n", r.at("frames_present").get<bool>() ? "present" : "absent");
  out += fmt::format("time            {:.3f} s load, {:.3f} s of it gmsh meshing\n",
                     r.at("timings_s").at("load").get<double>(), r.at("timings_s").at("mesh").get<double>());
  if (!r.at("gmsh").is_null())
    out += fmt::format("gmsh            {} (Algorithm3D {}, {} threads, size {:.6g})\n",
                       r.at("gmsh").at("version").get<std::string>(), r.at("gmsh").at("algorithm3d").get<int>(),
                       r.at("gmsh").at("threads").get<int>(), r.at("gmsh").at("size").get<double>());
  if (m.contains("min_shape"))
    out += fmt::format("tet shape       smallest {:.3g} (1 regular), {} slivers below 0.001\n", m.at("min_shape").get<double>(),
                       m.at("slivers").get<std::size_t>());
  if (r.contains("cad") && !r.at("cad").at("defects").empty()) {
    const auto& cad = r.at("cad");
    out += fmt::format("CAD defects     {} below {:.3g} (1e-3 of the part's diagonal){}\n", cad.at("defects").size(),
                       cad.at("threshold").get<double>(),
                       cad.at("healing").at("message").get<std::string>().empty() ? ""
                                                                                   : "; " + cad.at("healing").at("message").get<std::string>());
    for (const auto& d : cad.at("defects")) {
      const auto& at = d.at("at");
      const auto ids = d.at("ids").get<std::vector<std::uint32_t>>();
      const auto tags = d.at("tags").get<std::vector<int>>();
      const std::string kind = d.at("kind").get<std::string>();
      const std::string what = kind == "coincident_vertices"
                                   ? fmt::format("vertices {} and {} (tags {}, {}) {:.3g} apart", ids[0], ids[1], tags[0], tags[1], d.at("size").get<double>())
                               : kind == "tiny_curve" ? fmt::format("curve {} (tag {}) {:.3g} long", ids[0], tags[0], d.at("size").get<double>())
                                                      : fmt::format("surface {} (tag {}) area {:.3g}", ids[0], tags[0], d.at("size").get<double>());
      out += fmt::format("  {} at ({:.6g}, {:.6g}, {:.6g})\n", what, at[0].get<double>(), at[1].get<double>(), at[2].get<double>());
    }
  }
  if (r.contains("frame")) {
    const auto& f = r.at("frame");
    const auto& s = r.at("singularity");
    out += fmt::format("frame field     {}{}: {} iterations, energy per edge {:.3e}, boundary alignment max {:.3g} deg, mean {:.3g} deg, {:.2f} s\n",
                       f.at("source").get<std::string>(),
                       f.value("tau", nlohmann::json()).is_number() ? fmt::format(" (tau {:g})", f.at("tau").get<double>()) : "",
                       f.at("iterations").get<int>(), f.at("energy_per_edge").get<double>(),
                       f.at("alignment_deg_max").get<double>(), f.at("alignment_deg_mean").get<double>(),
                       r.at("timings_s").at("frame").get<double>());
    out += fmt::format("singularities   {} singular tets, {} lines ({} of them 3-5, {} spurious), {} interior points, {} "
                       "boundary points ({} spurious)\n",
                       s.at("singular_tets").get<std::size_t>(), s.at("lines").get<std::size_t>(),
                       s.at("lines_3_5").get<std::size_t>(), s.value("lines_spurious", std::size_t(0)),
                       s.at("points_interior").get<std::size_t>(), s.at("points_boundary").get<std::size_t>(),
                       s.value("points_spurious", std::size_t(0)));
    for (const auto& line : s.at("line_list"))
      out += fmt::format("  line          valence {}{}{}, {} tets, length {:.4g}, ends {} / {}\n", line.at("valence").get<int>(),
                         line.at("mixed_3_5").get<bool>() ? " (3-5)" : "", line.value("spurious", false) ? " (spurious)" : "",
                         line.at("tets").get<std::size_t>(),
                         line.at("length").get<double>(), line.at("ends")[0].at("kind").get<std::string>(),
                         line.at("ends")[1].at("kind").get<std::string>());
  }
  if (r.contains("sheets"))
    for (const auto& sheet : r.at("sheets"))
      out += fmt::format("sheet {:<9} {}, {} tets, {}{}, {:.1f} ms\n", sheet.at("id").get<int>(), sheet.at("kind").get<std::string>(),
                         sheet.at("tets").get<std::size_t>(), sheet.at("status").get<std::string>(),
                         sheet.at("stops").empty() ? "" : ": " + sheet.at("stops")[0].at("message").get<std::string>(),
                         sheet.at("time_ms").get<double>());
  if (r.contains("validity")) {
    const auto& v = r.at("validity");
    out += fmt::format("dual structure  {} zones, {} dual nodes: {}\n", v.at("dual_zones").get<std::size_t>(),
                       v.at("dual_nodes").get<std::size_t>(), v.at("valid").get<bool>() ? "valid" : "INVALID");
    for (const auto& violation : v.at("violations"))
      out += fmt::format("  rule {}        {}\n", violation.at("rule").get<int>(), violation.at("message").get<std::string>());
    if (v.contains("warnings"))
      for (const auto& w : v.at("warnings")) out += fmt::format("  warning       {}\n", w.at("message").get<std::string>());
  }
  if (r.contains("blocks")) {
    const auto& b = r.at("blocks");
    out += fmt::format("blocks          {} blocks, {} nodes, {} faces ({} on the boundary), min corner Jacobian {:.3f}, {}\n",
                       b.at("count").get<std::size_t>(), b.at("nodes").get<std::size_t>(), b.at("faces").get<std::size_t>(),
                       b.at("boundary_faces").get<std::size_t>(), b.at("min_corner_jacobian").get<double>(),
                       b.at("conforming").get<bool>() ? "conforming" : "NOT conforming");
    for (const auto& problem : b.at("problems")) out += "  problem       " + problem.get<std::string>() + "\n";
    if (b.contains("angle_problems"))
      for (const auto& problem : b.at("angle_problems")) out += "  flat angle    " + problem.get<std::string>() + "\n";
  }
  if (r.contains("hex")) {
    const auto& h = r.at("hex");
    out += fmt::format("hex mesh        {} hexes, scaled Jacobian min {:.3f} mean {:.3f}, {} inverted, covers {:.2f}% of the "
                       "part: {}\n",
                       h.at("cells").get<std::size_t>(), h.at("min_scaled_jacobian").get<double>(),
                       h.at("mean_scaled_jacobian").get<double>(), h.at("inverted").get<std::size_t>(),
                       100 * h.at("volume_ratio").get<double>(), h.at("covering").get<bool>() ? "covering" : "NOT covering");
    for (const auto& problem : h.at("problems")) out += "  problem       " + problem.get<std::string>() + "\n";
  }
  for (const auto& w : r.at("warnings")) out += "warning         " + w.get<std::string>() + "\n";
  return out;
}

namespace {

// Which passes ran after the interpolation and the figures before and after the optimisation.
nlohmann::json optimisation_json(const HexMeshPasses& passes) {
  const HexOptimiseReport& o = passes.optimisation;
  nlohmann::json ran = nlohmann::json::array();
  if (passes.optimised)
    for (const auto& p : o.passes) ran.push_back(p);
  if (passes.smoothed) ran.push_back("smooth");
  nlohmann::json out = {{"passes", ran}, {"optimised", passes.optimised}, {"block_angle_problems", passes.block_angle_problems}};
  if (passes.optimised)
    out.update({{"region_nodes", o.region_nodes},
                {"untangle_restarts", o.restarts},
                {"untangle_iterations", o.untangle_iterations},
                {"quality_sweeps", o.quality_sweeps},
                {"moves", o.moves},
                {"inverted_before", o.inverted_before},
                {"inverted_after", o.inverted_after},
                {"min_scaled_jacobian_before", o.min_scaled_jacobian_before},
                {"min_scaled_jacobian_after", o.min_scaled_jacobian_after},
                {"mean_scaled_jacobian_before", o.mean_scaled_jacobian_before},
                {"mean_scaled_jacobian_after", o.mean_scaled_jacobian_after}});
  return out;
}

}  // namespace

// The hex volume may differ from the tet volume by this fraction (both facet the same CAD surfaces).
constexpr double kCoverTolerance = 0.01;

nlohmann::json hex_report(const HexStage& hex) {
  const HexQuality& q = hex.quality;
  // The ten worst hexes, where they are: what to look at first (inverted ones included).
  std::vector<std::uint32_t> order(q.scaled_jacobian.size());
  for (std::uint32_t h = 0; h < order.size(); ++h) order[h] = h;
  const std::size_t shown = std::min<std::size_t>(10, order.size());
  std::partial_sort(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(shown), order.end(),
                    [&](std::uint32_t a, std::uint32_t b) {
                      return std::make_pair(q.scaled_jacobian[a], a) < std::make_pair(q.scaled_jacobian[b], b);
                    });
  nlohmann::json worst = nlohmann::json::array();
  for (std::size_t k = 0; k < shown; ++k) {
    const std::uint32_t h = order[k];
    Vec3 c{0, 0, 0};
    for (std::uint32_t v : hex.mesh.hexes[h]) c = c + 0.125 * hex.mesh.points[v];
    worst.push_back({{"hex", h}, {"block", hex.mesh.hex_block[h]}, {"scaled_jacobian", q.scaled_jacobian[h]}, {"at", {c[0], c[1], c[2]}}});
  }
  nlohmann::json counts = nlohmann::json::array();
  for (std::uint32_t c : q.histogram) counts.push_back(c);
  // Per block: which blocks hold the bad hexes.
  struct PerBlock {
    std::uint32_t cells = 0, inverted = 0, counted = 0;
    double min_sj = std::numeric_limits<double>::infinity(), sum_sj = 0;
  };
  std::vector<PerBlock> per_block(hex.mesh.blocks.size());
  for (std::size_t h = 0; h < hex.mesh.hexes.size(); ++h) {
    const std::uint32_t b = hex.mesh.hex_block[h];
    if (b >= per_block.size()) continue;
    ++per_block[b].cells;
    per_block[b].inverted += q.scaled_jacobian[h] <= 0;
    per_block[b].min_sj = std::min(per_block[b].min_sj, q.scaled_jacobian[h]);
    if (q.scaled_jacobian[h] < kDegenerateScaledJacobian) ++per_block[b].counted, per_block[b].sum_sj += q.scaled_jacobian[h];
  }
  const std::vector<double> corner_angle = block_corner_angles(hex.mesh);
  nlohmann::json block_quality = nlohmann::json::array();
  for (std::size_t b = 0; b < per_block.size(); ++b)
    block_quality.push_back({{"block", b}, {"cells", per_block[b].cells}, {"inverted", per_block[b].inverted},
                             {"min_scaled_jacobian", per_block[b].cells ? per_block[b].min_sj : 0.0},
                             {"mean_scaled_jacobian", per_block[b].counted ? per_block[b].sum_sj / per_block[b].counted : 0.0},
                             {"worst_corner_angle", corner_angle[b]}});
  // Covering: the hexes fill the part (the volume they cover, chord slivers of curved surfaces put
  // back, within kCoverTolerance of the tets').
  const double ratio = hex.part_volume > 0 ? hex.covered_volume / hex.part_volume : 0.0;
  // Folded hexes overlap and their signed volumes cancel: coverage is not known then.
  const bool covering = std::abs(ratio - 1.0) <= kCoverTolerance && q.inverted == 0;
  nlohmann::json problems = nlohmann::json::array();
  if (q.inverted > 0) {
    std::vector<std::uint32_t> folded;
    for (std::size_t b = 0; b < per_block.size(); ++b)
      if (per_block[b].inverted > 0) folded.push_back(static_cast<std::uint32_t>(b));
    problems.push_back(fmt::format("{} of {} hexes are inverted (min scaled Jacobian {:.3g}), in block{} {}: the mesh "
                                   "folds there, so it is no mesh for a solver and its coverage is unknown; see hex.worst "
                                   "for where",
                                   q.inverted, hex.mesh.hexes.size(), q.min_scaled_jacobian, folded.size() > 1 ? "s" : "",
                                   fmt::join(folded, ", ")));
  }
  if (std::abs(ratio - 1.0) > kCoverTolerance)
    problems.push_back(fmt::format("the hex mesh covers {:.6g}, {:.2f}% {} the part's tet volume {:.6g} (tolerance {:.0f}%): "
                                   "{}",
                                   hex.covered_volume, 100 * std::abs(ratio - 1.0), ratio < 1 ? "below" : "above",
                                   hex.part_volume, 100 * kCoverTolerance,
                                   ratio < 1 ? "part of the part is not meshed, or block faces cut across its features"
                                             : "hexes overlap or bulge out of the part"));
  return {{"cells", hex.mesh.hexes.size()},
          {"nodes", hex.mesh.points.size()},
          {"volume", hex.volume},
          {"covered_volume", hex.covered_volume},
          {"part_volume", hex.part_volume},
          {"volume_ratio", ratio},
          {"covering", covering},
          {"problems", problems},
          {"blocks", hex.mesh.blocks.size()},
          {"boundary_quads", hex.mesh.boundary.size()},
          {"min_scaled_jacobian", q.min_scaled_jacobian},
          {"mean_scaled_jacobian", q.mean_scaled_jacobian},
          {"inverted", q.inverted},
          {"degenerate", q.degenerate},
          {"histogram", {{"bins", kQualityHistogramBins}, {"lo", -1.0}, {"hi", 1.0}, {"counts", counts}}},
          {"max_boundary_distance", q.max_boundary_distance},
          {"smoothed", hex.options.smooth},
          {"optimisation", optimisation_json(hex.passes)},
          {"worst", worst},
          {"block_quality", block_quality}};
}

}  // namespace dualblock
