#include "dualblock/io/medit_hex_writer.h"

#include <iterator>
#include <string>

#include <fmt/format.h>

#include "dualblock/io/atomic_write.h"
#include "dualblock/io/export_hex_mesh.h"

namespace dualblock {

Status write_hex_medit(const std::filesystem::path& path, const HexMesh& mesh) {
  if (Status s = check_hex_mesh(path, mesh); !s) return s;
  const std::size_t np = mesh.points.size();
  std::string out;
  out.reserve(np * 70 + mesh.hexes.size() * 70 + mesh.boundary.size() * 40 + 256);
  auto it = std::back_inserter(out);
  out += "MeshVersionFormatted 2\n\nDimension 3\n\n";
  fmt::format_to(it, "Vertices\n{}\n", np);
  for (std::size_t i = 0; i < np; ++i) {
    const Vec3& p = mesh.points[i];
    fmt::format_to(it, "{} {} {} {}\n", p[0], p[1], p[2], mesh.point_on.empty() ? 0 : int(mesh.point_on[i].dim));
  }
  fmt::format_to(it, "\nQuadrilaterals\n{}\n", mesh.boundary.size());
  for (const BoundaryQuad& q : mesh.boundary)
    fmt::format_to(it, "{} {} {} {} {}\n", q.nodes[0] + 1, q.nodes[1] + 1, q.nodes[2] + 1, q.nodes[3] + 1,
                   q.surface.valid() ? std::uint64_t(q.surface.value) + 1 : 0);
  fmt::format_to(it, "\nHexahedra\n{}\n", mesh.hexes.size());
  for (std::size_t h = 0; h < mesh.hexes.size(); ++h) {
    const auto& n = mesh.hexes[h];
    fmt::format_to(it, "{} {} {} {} {} {} {} {} {}\n", n[0] + 1, n[1] + 1, n[2] + 1, n[3] + 1, n[4] + 1, n[5] + 1,
                   n[6] + 1, n[7] + 1, std::uint64_t(mesh.hex_block[h]) + 1);
  }
  out += "\nEnd\n";
  return write_file_atomically(path, out);
}

}  // namespace dualblock
