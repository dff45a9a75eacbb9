#include "dualblock/hex/block_angles.h"

#include <algorithm>
#include <array>
#include <cmath>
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

namespace {

// The three edges leaving each VTK corner, right-handed (as Verdict takes them).
constexpr std::array<std::array<int, 3>, 8> kCornerEdges = {
    {{1, 3, 4}, {2, 0, 5}, {3, 1, 6}, {0, 2, 7}, {7, 5, 0}, {4, 6, 1}, {5, 7, 2}, {6, 4, 3}}};
constexpr double kDegrees = 180.0 / 3.14159265358979323846;

double angle_between(const Vec3& a, const Vec3& b) { return kDegrees * std::atan2(norm(cross(a, b)), dot(a, b)); }

// The largest face or dihedral angle at corner c of a hex (degrees, dihedrals in [0, 360)).
double worst_corner_angle(const std::array<Vec3, 8>& p, int c) {
  std::array<Vec3, 3> e;
  for (int k = 0; k < 3; ++k) e[k] = p[kCornerEdges[c][k]] - p[c];
  double worst = 0;
  for (int k = 0; k < 3; ++k) {
    const Vec3& a = e[k];
    const Vec3& b = e[(k + 1) % 3];
    const Vec3& d = e[(k + 2) % 3];
    worst = std::max(worst, angle_between(a, b));
    // Dihedral along a, from the face (a, b) to the face (a, d), counter-clockwise about a.
    const double la = dot(a, a);
    if (!(la > 0)) return 360;
    const Vec3 bp = b - (dot(a, b) / la) * a, dp = d - (dot(a, d) / la) * a;
    double dihedral = kDegrees * std::atan2(dot(normalized(a), cross(bp, dp)), dot(bp, dp));
    if (dihedral < 0) dihedral += 360;
    worst = std::max(worst, dihedral);
  }
  return worst;
}

}  // namespace

std::vector<double> block_corner_angles(const HexMesh& mesh) {
  static constexpr std::array<std::array<int, 3>, 8> bits = {
      {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}};
  std::vector<double> out(mesh.blocks.size(), 0.0);
  for (std::size_t b = 0; b < mesh.blocks.size(); ++b) {
    const HexBlockGrid& g = mesh.blocks[b];
    if (g.cells[0] == 0 || g.cells[1] == 0 || g.cells[2] == 0) continue;
    for (int c = 0; c < 8; ++c) {
      const std::size_t h = g.first_hex + bits[c][0] * (g.cells[0] - 1) +
                            std::size_t(g.cells[0]) * (bits[c][1] * (g.cells[1] - 1) + std::size_t(g.cells[1]) * bits[c][2] * (g.cells[2] - 1));
      if (h >= mesh.hexes.size()) continue;
      std::array<Vec3, 8> p;
      for (int k = 0; k < 8; ++k) p[k] = mesh.points[mesh.hexes[h][k]];
      out[b] = std::max(out[b], worst_corner_angle(p, c));
    }
  }
  return out;
}

}  // namespace dualblock
