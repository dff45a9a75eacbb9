#include "dualblock/io/vtk_writer.h"

#include <fmt/format.h>

#include "dualblock/io/atomic_write.h"

namespace dualblock {

namespace {

void append_header(std::string& out, const char* title) {
  out += "# vtk DataFile Version 3.0\n";
  out += title;
  out += "\nASCII\nDATASET UNSTRUCTURED_GRID\n";
}

void append_points(std::string& out, const std::vector<Vec3>& points) {
  out += fmt::format("POINTS {} double\n", points.size());
  for (const Vec3& p : points) out += fmt::format("{} {} {}\n", p[0], p[1], p[2]);
}

void append_tets(std::string& out, const TetMesh& mesh) {
  const std::size_t nt = mesh.num_tets();
  out += fmt::format("CELLS {} {}\n", nt, 5 * nt);
  for (std::uint32_t t = 0; t < nt; ++t) {
    const auto v = mesh.tet_vertices(TetId(t));
    out += fmt::format("4 {} {} {} {}\n", v[0].value, v[1].value, v[2].value, v[3].value);
  }
  out += fmt::format("CELL_TYPES {}\n", nt);
  for (std::size_t t = 0; t < nt; ++t) out += "10\n";
}

}  // namespace

Status write_frame_field_vtk(const std::filesystem::path& path, const TetMesh& mesh, const GeometryModel& geometry,
                             const FrameField& field, const SingularityGraph* graph) {
  if (field.size() != mesh.num_vertices())
    return internal_error(fmt::format("{}: the frame field has {} frames for {} vertices", path.string(), field.size(),
                                      mesh.num_vertices()));
  std::string out;
  out.reserve(mesh.num_vertices() * 200 + mesh.num_tets() * 40);
  append_header(out, "dualblock frame field");
  append_points(out, mesh.points());
  const std::size_t nt = mesh.num_tets();
  append_tets(out, mesh);

  const std::size_t nv = mesh.num_vertices();
  out += fmt::format("POINT_DATA {}\n", nv);
  const bool classified = geometry.vertex_classification.size() == nv;
  const char* color_names[3] = {"BND_VERTEX_COLOR", "BND_CURVE_COLOR", "BND_SURFACE_COLOR"};
  for (int dim = 0; dim < 3; ++dim) {
    out += fmt::format("SCALARS {} int 1\nLOOKUP_TABLE default\n", color_names[dim]);
    for (std::size_t v = 0; v < nv; ++v) {
      const bool on = classified && geometry.vertex_classification[v].dim == dim;
      out += fmt::format("{}\n", on ? geometry.vertex_classification[v].id + 1 : 0);
    }
  }
  const char* axis_names[3] = {"FF_X_POS", "FF_Y_POS", "FF_Z_POS"};
  for (int k = 0; k < 3; ++k) {
    out += fmt::format("VECTORS {} double\n", axis_names[k]);
    for (std::size_t v = 0; v < nv; ++v) {
      const Eigen::Vector3d a = field.axis(v, k);
      out += fmt::format("{} {} {}\n", a.x(), a.y(), a.z());
    }
  }
  if (graph && graph->tet_class.size() == nt) {
    out += fmt::format("CELL_DATA {}\n", nt);
    out += "SCALARS sing_tet int 1\nLOOKUP_TABLE default\n";
    for (std::size_t t = 0; t < nt; ++t) out += graph->tet_class[t] == TetSingularity::regular ? "0\n" : "1\n";
    out += "SCALARS singularity_class int 1\nLOOKUP_TABLE default\n";
    for (std::size_t t = 0; t < nt; ++t) out += fmt::format("{}\n", static_cast<int>(graph->tet_class[t]));
    out += "SCALARS singular_line int 1\nLOOKUP_TABLE default\n";
    for (std::size_t t = 0; t < nt; ++t)
      out += fmt::format("{}\n", graph->tet_line[t] == kInvalidIndex ? -1 : static_cast<long>(graph->tet_line[t]));
  }
  return write_file_atomically(path, out);
}

Status write_singularity_graph_vtk(const std::filesystem::path& path, const TetMesh& mesh, const SingularityGraph& graph) {
  std::vector<Vec3> points;
  std::vector<std::vector<std::uint32_t>> cells;
  for (const SingularLine& line : graph.lines) {
    std::vector<std::uint32_t> cell;
    if (line.ends[0].kind != LineEnd::Kind::loop) {
      cell.push_back(static_cast<std::uint32_t>(points.size()));
      points.push_back(line.ends[0].position);
    }
    for (TetId t : line.tets) {
      cell.push_back(static_cast<std::uint32_t>(points.size()));
      points.push_back(mesh.tet_centroid(t));
    }
    if (line.ends[1].kind != LineEnd::Kind::loop) {
      cell.push_back(static_cast<std::uint32_t>(points.size()));
      points.push_back(line.ends[1].position);
    } else if (!cell.empty()) {
      cell.push_back(cell.front());
    }
    cells.push_back(std::move(cell));
  }
  for (const SingularPoint& point : graph.points) {
    cells.push_back({static_cast<std::uint32_t>(points.size())});
    points.push_back(point.position);
  }
  std::string out;
  append_header(out, "dualblock singularity graph");
  append_points(out, points);
  std::size_t size = 0;
  for (const auto& c : cells) size += c.size() + 1;
  out += fmt::format("CELLS {} {}\n", cells.size(), size);
  for (const auto& c : cells) {
    out += fmt::format("{}", c.size());
    for (std::uint32_t i : c) out += fmt::format(" {}", i);
    out += "\n";
  }
  out += fmt::format("CELL_TYPES {}\n", cells.size());
  for (std::size_t i = 0; i < graph.lines.size(); ++i) out += "4\n";  // VTK_POLY_LINE
  for (std::size_t i = 0; i < graph.points.size(); ++i) out += "1\n";  // VTK_VERTEX
  out += fmt::format("CELL_DATA {}\n", cells.size());
  out += "SCALARS index int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < graph.lines.size(); ++i) out += fmt::format("{}\n", i);
  for (std::size_t i = 0; i < graph.points.size(); ++i) out += fmt::format("{}\n", i);
  out += "SCALARS valence int 1\nLOOKUP_TABLE default\n";
  for (const auto& l : graph.lines) out += fmt::format("{}\n", l.valence);
  for (std::size_t i = 0; i < graph.points.size(); ++i) out += "0\n";
  out += "SCALARS mixed_3_5 int 1\nLOOKUP_TABLE default\n";
  for (const auto& l : graph.lines) out += l.mixed_3_5 ? "1\n" : "0\n";
  for (std::size_t i = 0; i < graph.points.size(); ++i) out += "0\n";
  out += "SCALARS boundary_point int 1\nLOOKUP_TABLE default\n";
  for (std::size_t i = 0; i < graph.lines.size(); ++i) out += "0\n";
  for (const auto& p : graph.points) out += p.boundary ? "1\n" : "0\n";
  return write_file_atomically(path, out);
}

Status write_sheets_vtk(const std::filesystem::path& path, const std::vector<SheetSurfaceRef>& sheets) {
  std::vector<Vec3> points;
  std::size_t triangles = 0;
  for (const auto& ref : sheets) {
    points.insert(points.end(), ref.sheet->surface_points.begin(), ref.sheet->surface_points.end());
    triangles += ref.sheet->surface_triangles.size();
  }
  std::string out;
  append_header(out, "dualblock sheets");
  append_points(out, points);
  out += fmt::format("CELLS {} {}\n", triangles, 4 * triangles);
  std::size_t offset = 0;
  for (const auto& ref : sheets) {
    for (const auto& t : ref.sheet->surface_triangles)
      out += fmt::format("3 {} {} {}\n", t[0] + offset, t[1] + offset, t[2] + offset);
    offset += ref.sheet->surface_points.size();
  }
  out += fmt::format("CELL_TYPES {}\n", triangles);
  for (std::size_t i = 0; i < triangles; ++i) out += "5\n";  // VTK_TRIANGLE
  out += fmt::format("CELL_DATA {}\nSCALARS sheet int 1\nLOOKUP_TABLE default\n", triangles);
  for (const auto& ref : sheets)
    for (std::size_t i = 0; i < ref.sheet->surface_triangles.size(); ++i) out += fmt::format("{}\n", ref.id);
  return write_file_atomically(path, out);
}

Status write_zones_vtk(const std::filesystem::path& path, const TetMesh& mesh, const DualStructure& dual) {
  const std::size_t nt = mesh.num_tets();
  if (dual.tet_zone.size() != nt)
    return internal_error(fmt::format("{}: the dual structure has {} tets, the mesh {}", path.string(),
                                      dual.tet_zone.size(), nt));
  std::string out;
  out.reserve(mesh.num_vertices() * 60 + nt * 60);
  append_header(out, "dualblock dual zones");
  append_points(out, mesh.points());
  append_tets(out, mesh);
  out += fmt::format("CELL_DATA {}\nSCALARS zone int 1\nLOOKUP_TABLE default\n", nt);
  for (std::size_t t = 0; t < nt; ++t)
    out += fmt::format("{}\n", !dual.tet_zone[t].valid() ? -1 : static_cast<long>(dual.tet_zone[t].value));
  out += "SCALARS sheet_pieces int 1\nLOOKUP_TABLE default\n";
  for (std::uint32_t t = 0; t < nt; ++t) out += fmt::format("{}\n", dual.pieces_in(TetId(t)));
  return write_file_atomically(path, out);
}

Status write_blocks_vtk(const std::filesystem::path& path, const BlockStructure& blocks) {
  std::vector<Vec3> points;
  points.reserve(blocks.nodes.size());
  for (const PrimalNode& n : blocks.nodes) points.push_back(n.position);
  std::string out;
  append_header(out, "dualblock blocks");
  append_points(out, points);
  const std::size_t nb = blocks.blocks.size();
  out += fmt::format("CELLS {} {}\n", nb, 9 * nb);
  for (const Block& b : blocks.blocks)
    out += fmt::format("8 {} {} {} {} {} {} {} {}\n", b.nodes[0], b.nodes[1], b.nodes[2], b.nodes[3], b.nodes[4],
                       b.nodes[5], b.nodes[6], b.nodes[7]);
  out += fmt::format("CELL_TYPES {}\n", nb);
  for (std::size_t b = 0; b < nb; ++b) out += "12\n";
  out += fmt::format("CELL_DATA {}\nSCALARS block int 1\nLOOKUP_TABLE default\n", nb);
  for (std::size_t b = 0; b < nb; ++b) out += fmt::format("{}\n", b);
  out += "SCALARS dual_node int 1\nLOOKUP_TABLE default\n";
  for (const Block& b : blocks.blocks) out += fmt::format("{}\n", b.dual_node);
  out += "SCALARS min_corner_jacobian double 1\nLOOKUP_TABLE default\n";
  for (const Block& b : blocks.blocks) out += fmt::format("{}\n", b.min_corner_jacobian);
  return write_file_atomically(path, out);
}

}  // namespace dualblock
