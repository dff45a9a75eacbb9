#include "dualblock/session/report.h"

#include <fmt/format.h>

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
               {"ignored_cells", model.info.ignored_cells}};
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
                 {"size", model.info.gmsh->size}};
  } else {
    r["gmsh"] = nullptr;
  }
  r["warnings"] = model.info.warnings;
  return r;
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
  for (const auto& w : r.at("warnings")) out += "warning         " + w.get<std::string>() + "\n";
  return out;
}

}  // namespace dualblock
