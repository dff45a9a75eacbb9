#include "dualblock/io/msh_writer.h"

#include <algorithm>
#include <array>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "dualblock/io/atomic_write.h"
#include "dualblock/io/export_hex_mesh.h"

namespace dualblock {

namespace {

constexpr std::uint32_t kUnassigned = std::numeric_limits<std::uint32_t>::max();

// Items grouped by a key in [0, groups): order[start[g] .. start[g+1]) lists group g's items in
// increasing index (a stable counting sort, so the file does not depend on the input's order).
struct Groups {
  std::vector<std::uint32_t> start, order;
};
template <class KeyOf>
Groups group_by(std::size_t n, std::size_t groups, KeyOf key_of) {
  Groups g;
  g.start.assign(groups + 1, 0);
  for (std::size_t i = 0; i < n; ++i) ++g.start[key_of(i) + 1];
  for (std::size_t k = 0; k < groups; ++k) g.start[k + 1] += g.start[k];
  g.order.resize(n);
  std::vector<std::uint32_t> next(g.start.begin(), g.start.end() - 1);
  for (std::size_t i = 0; i < n; ++i) g.order[next[key_of(i)]++] = static_cast<std::uint32_t>(i);
  return g;
}

struct Box {
  Vec3 lo{std::numeric_limits<double>::max(), std::numeric_limits<double>::max(), std::numeric_limits<double>::max()};
  Vec3 hi{-std::numeric_limits<double>::max(), -std::numeric_limits<double>::max(),
          -std::numeric_limits<double>::max()};
  void add(const Vec3& p) {
    for (int d = 0; d < 3; ++d) lo[d] = std::min(lo[d], p[d]), hi[d] = std::max(hi[d], p[d]);
  }
  bool empty() const { return lo[0] > hi[0]; }
};

}  // namespace

Status write_hex_msh(const std::filesystem::path& path, const HexMesh& mesh, const GeometryModel* geometry) {
  if (Status s = check_hex_mesh(path, mesh); !s) return s;
  const std::size_t np = mesh.points.size();
  const std::size_t nh = mesh.hexes.size();
  const std::size_t nq = mesh.boundary.size();

  std::size_t nb = mesh.blocks.size();
  for (std::uint32_t b : mesh.hex_block) nb = std::max<std::size_t>(nb, b + 1);
  if (np > 0) nb = std::max<std::size_t>(nb, 1);  // points without hexes still need a volume to live on
  const Groups hexes_of = group_by(nh, nb, [&](std::size_t h) { return mesh.hex_block[h]; });

  // A node lives on the lowest block using it (gmsh wants each node on one entity); unused
  // nodes go to the first block so that none is lost.
  std::vector<std::uint32_t> node_block(np, kUnassigned);
  for (std::size_t h = 0; h < nh; ++h)
    for (std::uint32_t v : mesh.hexes[h]) node_block[v] = std::min(node_block[v], mesh.hex_block[h]);
  for (std::uint32_t& b : node_block)
    if (b == kUnassigned) b = 0;
  const Groups nodes_of = group_by(np, nb, [&](std::size_t v) { return node_block[v]; });

  // Surfaces met by the quads, increasing; the unassigned one last.
  std::vector<std::uint32_t> surfaces;
  for (const BoundaryQuad& q : mesh.boundary) surfaces.push_back(q.surface.value);
  std::sort(surfaces.begin(), surfaces.end());
  surfaces.erase(std::unique(surfaces.begin(), surfaces.end()), surfaces.end());
  std::uint32_t unassigned_tag = 1;  // after the largest valid surface's tag
  for (std::uint32_t s : surfaces)
    if (s != kUnassigned) unassigned_tag = s + 2;
  const auto surface_tag = [&](std::uint32_t s) { return s == kUnassigned ? unassigned_tag : s + 1; };
  std::vector<std::uint32_t> quad_group(nq);
  for (std::size_t q = 0; q < nq; ++q)
    quad_group[q] = static_cast<std::uint32_t>(
        std::lower_bound(surfaces.begin(), surfaces.end(), mesh.boundary[q].surface.value) - surfaces.begin());
  const Groups quads_of = group_by(nq, surfaces.size(), [&](std::size_t q) { return quad_group[q]; });

  std::string out;
  out.reserve(np * 80 + nh * 80 + nq * 40 + 4096);
  auto it = std::back_inserter(out);
  out += "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n";

  out += fmt::format("$PhysicalNames\n{}\n", nb + surfaces.size());
  for (std::size_t b = 0; b < nb; ++b) fmt::format_to(it, "3 {} \"block_{}\"\n", b + 1, b);
  for (std::uint32_t s : surfaces)
    fmt::format_to(it, "2 {} \"{}\"\n", surface_tag(s), hex_surface_name(SurfaceId(s), geometry));
  out += "$EndPhysicalNames\n";

  // Entities carry their bounding boxes; their boundaries are left empty (no curves or points).
  out += fmt::format("$Entities\n0 0 {} {}\n", surfaces.size(), nb);
  for (std::size_t g = 0; g < surfaces.size(); ++g) {
    Box box;
    for (std::uint32_t i = quads_of.start[g]; i < quads_of.start[g + 1]; ++i)
      for (std::uint32_t v : mesh.boundary[quads_of.order[i]].nodes) box.add(mesh.points[v]);
    const std::uint32_t tag = surface_tag(surfaces[g]);
    fmt::format_to(it, "{} {} {} {} {} {} {} 1 {} 0\n", tag, box.lo[0], box.lo[1], box.lo[2], box.hi[0], box.hi[1],
                   box.hi[2], tag);
  }
  for (std::size_t b = 0; b < nb; ++b) {
    Box box;
    for (std::uint32_t i = hexes_of.start[b]; i < hexes_of.start[b + 1]; ++i)
      for (std::uint32_t v : mesh.hexes[hexes_of.order[i]]) box.add(mesh.points[v]);
    if (box.empty()) box.lo = box.hi = Vec3{0, 0, 0};
    fmt::format_to(it, "{} {} {} {} {} {} {} 1 {} 0\n", b + 1, box.lo[0], box.lo[1], box.lo[2], box.hi[0], box.hi[1],
                   box.hi[2], b + 1);
  }
  out += "$EndEntities\n";

  std::size_t node_blocks = 0;
  for (std::size_t b = 0; b + 1 < nodes_of.start.size(); ++b) node_blocks += nodes_of.start[b + 1] > nodes_of.start[b];
  out += fmt::format("$Nodes\n{} {} {} {}\n", node_blocks, np, np ? 1 : 0, np);
  for (std::size_t b = 0; b + 1 < nodes_of.start.size(); ++b) {
    const std::uint32_t begin = nodes_of.start[b], end = nodes_of.start[b + 1];
    if (begin == end) continue;
    fmt::format_to(it, "3 {} 0 {}\n", b + 1, end - begin);
    for (std::uint32_t i = begin; i < end; ++i) fmt::format_to(it, "{}\n", nodes_of.order[i] + 1);
    for (std::uint32_t i = begin; i < end; ++i) {
      const Vec3& p = mesh.points[nodes_of.order[i]];
      fmt::format_to(it, "{} {} {}\n", p[0], p[1], p[2]);
    }
  }
  out += "$EndNodes\n";

  std::size_t element_blocks = 0;
  for (std::size_t b = 0; b < nb; ++b) element_blocks += hexes_of.start[b + 1] > hexes_of.start[b];
  element_blocks += surfaces.size();
  out += fmt::format("$Elements\n{} {} {} {}\n", element_blocks, nh + nq, nh + nq ? 1 : 0, nh + nq);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::uint32_t begin = hexes_of.start[b], end = hexes_of.start[b + 1];
    if (begin == end) continue;
    fmt::format_to(it, "3 {} 5 {}\n", b + 1, end - begin);
    for (std::uint32_t i = begin; i < end; ++i) {
      const std::uint32_t h = hexes_of.order[i];
      const auto& n = mesh.hexes[h];
      // gmsh's hexahedron node order is VTK's.
      fmt::format_to(it, "{} {} {} {} {} {} {} {} {}\n", h + 1, n[0] + 1, n[1] + 1, n[2] + 1, n[3] + 1, n[4] + 1,
                     n[5] + 1, n[6] + 1, n[7] + 1);
    }
  }
  for (std::size_t g = 0; g < surfaces.size(); ++g) {
    const std::uint32_t begin = quads_of.start[g], end = quads_of.start[g + 1];
    fmt::format_to(it, "2 {} 3 {}\n", surface_tag(surfaces[g]), end - begin);
    for (std::uint32_t i = begin; i < end; ++i) {
      const std::uint32_t q = quads_of.order[i];
      const auto& n = mesh.boundary[q].nodes;
      fmt::format_to(it, "{} {} {} {} {}\n", nh + q + 1, n[0] + 1, n[1] + 1, n[2] + 1, n[3] + 1);
    }
  }
  out += "$EndElements\n";
  return write_file_atomically(path, out);
}

}  // namespace dualblock
