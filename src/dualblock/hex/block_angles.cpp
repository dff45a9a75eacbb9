#include "dualblock/hex/block_angles.h"

#include <algorithm>
#include <array>
#include <map>

#include <fmt/format.h>

namespace dualblock {

namespace {

// Local faces of a VTK hexahedron (as block_structure orders them) and, per local edge, its two faces.
constexpr std::array<std::array<int, 4>, 6> kFaces = {
    {{0, 3, 7, 4}, {1, 2, 6, 5}, {0, 1, 5, 4}, {3, 2, 6, 7}, {0, 1, 2, 3}, {4, 5, 6, 7}}};
constexpr std::array<std::array<int, 2>, 12> kEdges = {
    {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6}, {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}}};

bool face_has(const std::array<int, 4>& f, int c) { return std::find(f.begin(), f.end(), c) != f.end(); }

const char* entity_name(int dim) {
  static const char* names[] = {"vertex", "curve", "surface", "volume"};
  return names[std::clamp(dim, 0, 3)];
}

}  // namespace

std::vector<BlockAngleProblem> find_flat_block_angles(const BlockStructure& blocks) {
  std::map<std::array<std::uint32_t, 4>, std::uint32_t> face_of;
  for (std::uint32_t f = 0; f < blocks.faces.size(); ++f) {
    auto key = blocks.faces[f].nodes;
    std::sort(key.begin(), key.end());
    face_of.emplace(key, f);
  }
  std::map<std::array<std::uint32_t, 2>, std::uint32_t> edge_of;
  for (std::uint32_t e = 0; e < blocks.edges.size(); ++e)
    edge_of.emplace(std::array<std::uint32_t, 2>{std::min(blocks.edges[e].nodes[0], blocks.edges[e].nodes[1]),
                                                 std::max(blocks.edges[e].nodes[0], blocks.edges[e].nodes[1])},
                    e);
  std::vector<BlockAngleProblem> out;
  for (std::uint32_t b = 0; b < blocks.blocks.size(); ++b) {
    const auto& n = blocks.blocks[b].nodes;
    if (std::any_of(n.begin(), n.end(), [&](std::uint32_t v) { return v >= blocks.nodes.size(); })) continue;
    std::array<bool, 6> on_boundary{};
    for (int f = 0; f < 6; ++f) {
      std::array<std::uint32_t, 4> key{n[kFaces[f][0]], n[kFaces[f][1]], n[kFaces[f][2]], n[kFaces[f][3]]};
      std::sort(key.begin(), key.end());
      const auto it = face_of.find(key);
      on_boundary[f] = it != face_of.end() && blocks.faces[it->second].on.dim == 2;
    }
    for (const auto& e : kEdges) {
      int boundary_faces = 0;
      for (int f = 0; f < 6; ++f) boundary_faces += on_boundary[f] && face_has(kFaces[f], e[0]) && face_has(kFaces[f], e[1]);
      if (boundary_faces < 2) continue;
      const auto it = edge_of.find({std::min(n[e[0]], n[e[1]]), std::max(n[e[0]], n[e[1]])});
      const Classification on = it == edge_of.end() ? Classification{3, 0} : blocks.edges[it->second].on;
      if (on.dim <= 1) continue;
      const Vec3 mid = 0.5 * (blocks.nodes[n[e[0]]].position + blocks.nodes[n[e[1]]].position);
      out.push_back({b, {e[0], e[1]},
                     fmt::format("block {}: its two boundary faces at corners {}-{} (primal nodes {}, {}) meet along an edge "
                                 "at ({:.4g}, {:.4g}, {:.4g}) on {} {}, not on a curve: the block's angle there is 180 degrees "
                                 "or more and no hex mesh of it is valid",
                                 b, e[0], e[1], n[e[0]], n[e[1]], mid[0], mid[1], mid[2], entity_name(on.dim), on.id)});
    }
    for (int c = 0; c < 8; ++c) {
      int boundary_faces = 0;
      for (int f = 0; f < 6; ++f) boundary_faces += on_boundary[f] && face_has(kFaces[f], c);
      const PrimalNode& node = blocks.nodes[n[c]];
      if (boundary_faces < 3 || node.on.dim == 0) continue;
      out.push_back({b, {c},
                     fmt::format("block {}: its three boundary faces meet at corner {} (primal node {}) at ({:.4g}, {:.4g}, "
                                 "{:.4g}) on {} {}, not on a geometric vertex: the block's angle there is 180 degrees or "
                                 "more and no hex mesh of it is valid",
                                 b, c, n[c], node.position[0], node.position[1], node.position[2], entity_name(node.on.dim),
                                 node.on.id)});
    }
  }
  return out;
}

}  // namespace dualblock
