#include "dualblock/io/export_hex_mesh.h"

#include <algorithm>
#include <cctype>

#include <fmt/format.h>

#include "dualblock/io/cgns_writer.h"
#include "dualblock/io/exodus_writer.h"
#include "dualblock/io/medit_hex_writer.h"
#include "dualblock/io/msh_writer.h"
#include "dualblock/io/vtu_writer.h"

namespace dualblock {

const std::vector<std::string>& hex_export_extensions() {
  static const std::vector<std::string> extensions = {".vtu", ".msh", ".mesh", ".cgns", ".exo"};
  return extensions;
}

Status export_hex_mesh(const std::filesystem::path& path, const HexMeshExport& data) {
  if (!data.mesh) return internal_error(fmt::format("{}: no hex mesh to export", path.string()));
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  // Refused before any format runs, so no writer leaves a temporary file beside a folder.
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return input_error(fmt::format("{}: cannot write: it is a folder", path.string()));
  if (ext == ".vtu") return write_hex_vtu(path, *data.mesh, data.scaled_jacobian);
  if (ext == ".msh") return write_hex_msh(path, *data.mesh, data.geometry);
  if (ext == ".mesh") return write_hex_medit(path, *data.mesh);
  if (ext == ".cgns") return write_hex_cgns(path, *data.mesh, data.geometry);
  if (ext == ".exo") return write_hex_exodus(path, *data.mesh, data.geometry, data.scaled_jacobian);
  return input_error(fmt::format("{}: unknown hex mesh format '{}' (known: {})", path.string(), ext,
                                 fmt::join(hex_export_extensions(), " ")));
}

Status check_hex_mesh(const std::filesystem::path& path, const HexMesh& mesh) {
  const std::size_t np = mesh.points.size();
  const std::size_t nh = mesh.hexes.size();
  const auto fail = [&](const std::string& what) { return internal_error(path.string() + ": " + what); };
  if (mesh.hex_block.size() != nh)
    return fail(fmt::format("{} hex_block entries for {} hexes", mesh.hex_block.size(), nh));
  if (!mesh.point_on.empty() && mesh.point_on.size() != np)
    return fail(fmt::format("{} point classifications for {} points", mesh.point_on.size(), np));
  for (std::size_t h = 0; h < nh; ++h) {
    for (std::uint32_t v : mesh.hexes[h])
      if (v >= np) return fail(fmt::format("hex {} uses node {} of {}", h, v, np));
    if (!mesh.blocks.empty() && mesh.hex_block[h] >= mesh.blocks.size())
      return fail(fmt::format("hex {} is in block {} of {}", h, mesh.hex_block[h], mesh.blocks.size()));
  }
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b) {
    const HexBlockGrid& g = mesh.blocks[b];
    if (g.cells[0] == 0 || g.cells[1] == 0 || g.cells[2] == 0)
      return fail(fmt::format("block {} has {}x{}x{} cells", b, g.cells[0], g.cells[1], g.cells[2]));
    const std::size_t expected = std::size_t(g.cells[0] + 1) * (g.cells[1] + 1) * (g.cells[2] + 1);
    if (g.nodes.size() != expected)
      return fail(fmt::format("block {} has {} grid nodes for {}x{}x{} cells", b, g.nodes.size(), g.cells[0],
                              g.cells[1], g.cells[2]));
    for (std::uint32_t v : g.nodes)
      if (v >= np) return fail(fmt::format("block {} uses node {} of {}", b, v, np));
  }
  for (std::size_t q = 0; q < mesh.boundary.size(); ++q) {
    const BoundaryQuad& quad = mesh.boundary[q];
    if (quad.hex >= nh) return fail(fmt::format("boundary quad {} bounds hex {} of {}", q, quad.hex, nh));
    for (std::uint32_t v : quad.nodes)
      if (v >= np) return fail(fmt::format("boundary quad {} uses node {} of {}", q, v, np));
  }
  return Ok{};
}

std::string hex_surface_name(SurfaceId surface, const GeometryModel* geometry) {
  if (!surface.valid()) return "surface_unassigned";
  if (geometry && surface.index() < geometry->surfaces.size() && geometry->surfaces[surface.index()].source_tag >= 0)
    return fmt::format("surface_{}", geometry->surfaces[surface.index()].source_tag);
  return fmt::format("surface_{}", surface.value);
}

}  // namespace dualblock
